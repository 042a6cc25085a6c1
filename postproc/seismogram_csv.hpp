#pragma once
// Seismogram CSV files of the contract: '#' comment lines (receiver, requested position,
// method, quantities and units), the header "t,vx,vy,ux,uy" (followed by the receiver's extra
// columns, if it asked for any: ax,ay, exx,eyy,exy, pressure), then one row per sample.
// t in s is the exact time of the sample; vx, vy in m/s; ux, uy in m.
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "core/vec2.hpp"
#include "core/atomic_file.hpp"

namespace hpmseis::postproc {

struct SeismogramInfo {
  std::string receiver;        ///< receiver name
  Vec2 requested;              ///< requested position (m)
  Vec2 used;                   ///< position the values refer to (m)
  std::optional<Vec2> source;  ///< position of the (first) source (m), for plots
  std::string method;          ///< "hpm", "exact", ...
  std::string scene;           ///< scene file the run came from
  double sample_interval = 0;  ///< s
  std::vector<std::string> notes;  ///< extra comment lines
  /// Columns after t,vx,vy,ux,uy: (name, meaning with its unit), e.g. ("ax", "acceleration,
  /// m/s^2"); each gets a "# column NAME: MEANING" comment.
  std::vector<std::pair<std::string, std::string>> extra_columns;
};

class SeismogramCsvWriter {
 public:
  /// Creates the file and writes the comments and the header line.
  SeismogramCsvWriter(const std::string& path, const SeismogramInfo& info);
  /// Reopens a file a checkpointed run wrote, keeping its first `keep` bytes (resume).
  SeismogramCsvWriter(const std::string& path, std::size_t keep) : file_(path, keep) {}
  std::size_t size() const { return file_.size(); }
  /// One row; `extra` holds the n_extra values of the extra columns, in their order.
  void append(double t, double vx, double vy, double ux, double uy, const double* extra = nullptr,
              std::size_t n_extra = 0);
  void flush() { file_.flush(); }
  void close() { file_.close(); }

 private:
  LineFile file_;
};

/// A seismogram read back from a CSV file (any method).
struct Seismogram {
  std::string path;
  std::vector<std::string> comments;  ///< comment lines without the leading '#'
  std::vector<double> t, vx, vy, ux, uy;
  std::vector<std::string> extra_names;     ///< columns after uy (ax, ay, exx, ...), if any
  std::vector<std::vector<double>> extra;   ///< their values, one vector per column
  /// The named component: "vx", "vy", "ux", "uy" or an extra column.
  const std::vector<double>& component(const std::string& name) const;
  /// A comment "# key: value" (value without surrounding blanks), if present.
  std::optional<std::string> comment(const std::string& key) const;
  /// A comment "# key: x, y" as a position (m), if present and well formed.
  std::optional<Vec2> comment_position(const std::string& key) const;
};

/// Reads a seismogram CSV; throws InputError naming the file and line on malformed content.
Seismogram read_seismogram_csv(const std::string& path);

}  // namespace hpmseis::postproc
