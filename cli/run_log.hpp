#pragma once
// The run's voice: every line goes to stdout and, once the output directory exists, to run.log.
#include <memory>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"

namespace hpmseis::app {

class RunLog {
 public:
  explicit RunLog(bool quiet = false) : quiet_(quiet) {}
  /// Starts writing to `path`, including the lines logged so far.
  void open(const std::string& path);
  /// Appends to an existing run.log (a resumed run), then the lines logged so far.
  void append_to(const std::string& path);
  void line(const std::string& text);
  void flush();

 private:
  bool quiet_;
  std::vector<std::string> pending_;
  std::unique_ptr<LineFile> file_;
};

}  // namespace hpmseis::app
