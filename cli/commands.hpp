#pragma once
// The hpmseis subcommands. Each returns the process exit status and throws InputError for
// bad input (the caller prints it and exits with status 2).
#include <optional>
#include <string>
#include <vector>

namespace hpmseis::app {

struct CommonOptions {
  std::string scene;
  std::optional<std::string> out;  ///< --out
  std::vector<std::string> sets;   ///< --set KEY=VALUE
  bool quiet = false;
};

struct RunOptions : CommonOptions {
  std::string method = "hpm";
  bool method_given = false;  ///< --method on the command line
  std::optional<int> threads;
  std::optional<std::string> resume;  ///< --resume DIR: continue the checkpointed run in DIR
  bool overwrite = false;  ///< --overwrite: replace an earlier run in the output directory
  bool dry_run = false;    ///< --dry-run: set up, print the banner and the plan, write nothing
};

/// hpmseis run: simulate and write run.log, summary.json, seismograms, snapshots. Refuses an
/// output directory that holds an earlier run unless options.overwrite.
int run_command(const RunOptions& options);

/// hpmseis particlize: write the particle set (particles.vtu) and its diagnostics.
int particlize_command(const CommonOptions& options);

struct ExactOptions : CommonOptions {
  std::optional<double> sample_interval;  ///< s
  bool half_space = false;  ///< Lamb's problem: the box's top is the free surface
};
/// hpmseis exact: exact full-space (or, with half_space, Lamb's problem) seismograms for the
/// scene's receivers.
int exact_command(const ExactOptions& options);

struct CompareOptions {
  std::string trace, reference;
  std::optional<std::string> window;  ///< "t1,t2" (s)
  std::string components = "vx,vy";
  double max_shift = 0.01;  ///< s
  bool json = false;
  /// Compare even when the headers name different receivers or sources, or the times overlap
  /// over less than half of the shorter trace.
  bool force = false;
};
/// hpmseis compare: misfit of a seismogram against a reference.
int compare_command(const CompareOptions& options);

struct PlotOptions {
  std::string kind;                  ///< hodogram, overlay, section, snapshot
  std::vector<std::string> inputs;   ///< run directories, seismogram CSVs or a snapshot file
  std::string output;                ///< --output FILE.png
  std::string title;
  std::string size;                  ///< WIDTHxHEIGHT pixels; empty = the plot's default
  std::optional<std::string> window; ///< "t1,t2" (s)
  std::vector<std::string> receivers, labels;
  std::string quantity = "displacement";  ///< hodogram: displacement or velocity
  std::string component = "vy";           ///< overlay, section: vx, vy, ux, uy
  std::string along = "x";                ///< section: offset axis
  double overlap = 0.8;                   ///< section: largest peak in offset steps
  std::string speeds;                     ///< section: arrival lines (m/s), comma-separated
  double t0 = 0.0;                        ///< section: time shift of the arrival lines (s)
  std::string field = "velocity_m_per_s"; ///< snapshot: point array
  std::string field_component;            ///< snapshot: x, y, magnitude; "" = y (vector) or the value (scalar)
  std::string normalize = "section";      ///< section: one scale (section) or per trace (trace)
  std::optional<double> range;            ///< snapshot: colour scale +-range
  std::optional<double> time;             ///< snapshot of a .pvd: nearest this time (s)
  double spacing = 0.0;                   ///< snapshot: pixel size (m); 0 = the run's spacing
};
/// hpmseis plot: PNG figures (headless: a private Xvfb when there is no display).
int plot_command(const PlotOptions& options);

/// Output directory of a scene: --out, else output.directory, else out/<scene stem>.
std::string output_directory(const CommonOptions& options, const std::string& scene_default);
/// Where that directory came from, for messages: "--out" or "output.directory".
std::string output_option(const CommonOptions& options);

}  // namespace hpmseis::app
