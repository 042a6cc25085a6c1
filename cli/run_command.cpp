#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "cli/checkpoint.hpp"
#include "cli/commands.hpp"
#include "cli/method_setup.hpp"
#include "cli/pipeline.hpp"
#include "cli/run_checks.hpp"
#include "cli/run_log.hpp"
#include "cli/scene.hpp"
#include "cli/time_dispersion_output.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "postproc/json.hpp"
#include "postproc/seismogram_csv.hpp"
#include "postproc/seismogram_sac.hpp"
#include "postproc/seismogram_su.hpp"
#ifdef HPMSEIS_WITH_VTK
#include "postproc/vtk_output.hpp"
#endif

namespace fs = std::filesystem;

namespace hpmseis::app {
namespace {

std::string mb(double bytes) { return strprintf("%.1f MB", bytes / 1e6); }

/// "840 kB", "12.3 MB", "4.56 GB".
std::string size_text(double bytes) {
  if (bytes < 1e6) return strprintf("%.3g kB", bytes / 1e3);
  if (bytes < 1e9) return strprintf("%.3g MB", bytes / 1e6);
  return strprintf("%.3g GB", bytes / 1e9);
}

/// A file that `hpmseis run` writes in DIR/seismograms or DIR/snapshots (`sub`).
bool is_run_output(const std::string& sub, const fs::path& file) {
  const std::string name = file.filename().string();
  const std::string ext = file.extension().string();
  if (sub == "seismograms") return ext == ".csv" || ext == ".su" || ext == ".sac";
  return (name.rfind("particles", 0) == 0 || name.rfind("grid", 0) == 0 ||
          name.rfind("mesh", 0) == 0) &&
         (ext == ".vtp" || ext == ".vti" || ext == ".vtu" || ext == ".pvd" || ext == ".tmp");
}

/// Removes files a previous run left that this run would not overwrite.
void clear_previous_outputs(const fs::path& dir) {
  for (const char* sub : {"seismograms", "snapshots"}) {
    const fs::path d = dir / sub;
    if (!fs::is_directory(d)) continue;
    for (const auto& e : fs::directory_iterator(d))
      if (is_run_output(sub, e.path())) fs::remove(e.path());
  }
}

/// Number of whole steps closest to `interval` seconds, at least 1 and at most n_steps + 1
/// (an interval longer than the run gives only the t = 0 sample), computed without overflow.
int steps_for(double interval, double dt, std::size_t n_steps) {
  const double steps = std::round(interval / dt);
  return static_cast<int>(std::max(1.0, std::min(steps, static_cast<double>(n_steps) + 1.0)));
}

/// Bytes free for `dir` (on the file system of its nearest existing parent, named in
/// `where`); negative if unknown.
double free_bytes(const fs::path& dir, fs::path& where) {
  where = fs::absolute(dir);
  while (!where.empty() && !fs::exists(where) && where != where.parent_path())
    where = where.parent_path();
  std::error_code ec;
  const fs::space_info sp = fs::space(where, ec);
  return ec ? -1.0 : static_cast<double>(sp.available);
}

/// Refuses a run whose outputs would not fit on the disk of `dir`.
void check_output_size(const Scene& scene, const fs::path& dir, double bytes) {
  fs::path probe;
  const double free = free_bytes(dir, probe);
  if (free < 0.0) return;
  if (bytes > 0.9 * free)
    throw InputError(strprintf(
        "%s: the run would write about %.3g GB (seismograms, energies, snapshots) but only %.3g GB "
        "are free under %s; increase output.sample_interval or output.snapshot_interval, "
        "shorten time.duration, or choose another --out",
        scene.path.c_str(), bytes / 1e9, free / 1e9, probe.string().c_str()));
}

/// The outputs' part of a checkpoint: how far each file was written, the SU / SAC samples
/// held in memory and the snapshots listed.
struct OutputState {
  std::vector<std::uint64_t> csv_bytes;
  std::uint64_t energy_bytes = 0;
  std::vector<std::vector<std::vector<double>>> buffered;  ///< component x receiver x sample
  std::vector<std::pair<double, std::string>> snapshots;

  void save(StateWriter& w) const {
    w.array("output.csv_bytes", csv_bytes);
    w.value("output.energy_bytes", energy_bytes);
    w.value("output.buffered", static_cast<std::uint64_t>(buffered.size()));
    for (const auto& comp : buffered)
      for (const auto& trace : comp) w.array("output.samples", trace);
    std::vector<double> times;
    std::string names;
    for (const auto& [t, name] : snapshots) {
      times.push_back(t);
      names += name + '\n';
    }
    w.array("output.snapshot_times", times);
    w.text("output.snapshot_files", names);
  }
  static OutputState load(StateReader& r, std::size_t n_receivers, bool su_sac) {
    OutputState s;
    s.csv_bytes.resize(n_receivers);
    r.array("output.csv_bytes", s.csv_bytes);
    r.value("output.energy_bytes", s.energy_bytes);
    r.same("output.buffered", static_cast<std::uint64_t>(su_sac ? 4 : 0),
           "output.seismogram_formats");
    s.buffered.assign(su_sac ? 4 : 0, std::vector<std::vector<double>>(n_receivers));
    for (auto& comp : s.buffered)
      for (auto& trace : comp) r.array("output.samples", trace, true);
    std::vector<double> times;
    std::string names;
    r.array("output.snapshot_times", times, true);
    r.text("output.snapshot_files", names);
    std::size_t pos = 0;
    for (double t : times) {
      const std::size_t end = names.find('\n', pos);
      if (end == std::string::npos) r.mismatch("damaged snapshot list");
      s.snapshots.emplace_back(t, names.substr(pos, end - pos));
      pos = end + 1;
    }
    return s;
  }
};

/// The seismogram columns after t,vx,vy,ux,uy that a receiver asks for, with their units.
std::vector<std::pair<std::string, std::string>> extra_columns(const solver::Receiver& r) {
  std::vector<std::pair<std::string, std::string>> c;
  if (r.quantities & solver::kReceiverAcceleration) {
    c.emplace_back("ax", "acceleration dvx/dt (m/s^2), the method's own at the sample time");
    c.emplace_back("ay", "acceleration dvy/dt (m/s^2)");
  }
  if (r.quantities & solver::kReceiverStrain) {
    c.emplace_back("exx", "strain dux/dx (1)");
    c.emplace_back("eyy", "strain duy/dy (1)");
    c.emplace_back("exy", "shear strain (dux/dy + duy/dx) / 2 (1, tensor component)");
  }
  if (r.quantities & solver::kReceiverPressure)
    c.emplace_back("pressure", strprintf("pressure -(sxx + syy + szz) / 3 = -K (exx + eyy) (Pa, "
                                         "positive in compression; plane strain, K = lambda + "
                                         "2 mu / 3 = %.10g Pa here)",
                                         r.bulk_modulus));
  return c;
}

/// The header of receiver r's seismogram file.
postproc::SeismogramInfo seismogram_info(const Scene& scene, const Discretisation& disc,
                                         const MethodSetup& method, std::size_t r,
                                         double sample_interval) {
  postproc::SeismogramInfo info;
  info.receiver = scene.receivers[r].name;
  info.requested = scene.receivers[r].position;
  info.used = disc.receivers[r].position;  // interpolated, not snapped (on_surface: moved)
  if (!disc.sources.empty()) info.source = disc.sources.front().position;
  info.method = method.name;
  info.scene = scene.path;
  info.sample_interval = sample_interval;
  info.notes.push_back(method.receiver_notes[r]);
  info.extra_columns = extra_columns(disc.receivers[r]);
  return info;
}

/// When to checkpoint: every N steps and/or every M minutes of wall time, and on a signal.
struct CheckpointPolicy {
  std::size_t every_steps = 0;
  double every_seconds = 0.0;
  bool keep_final = true;  ///< keep the last step's state (checkpoint.keep_final)
};

/// Writes what the time loop hands over: seismograms, energies, snapshots, progress, and
/// checkpoints. `resume` (a resumed run): the files are reopened at their checkpointed sizes.
class RunOutput : public solver::Observer {
 public:
  RunOutput(const fs::path& dir, const Scene& scene, const Discretisation& disc,
            const MethodSetup& method, double sample_interval, RunLog& log,
            const OutputState* resume, CheckpointPolicy policy, std::string identity)
      : log_(log), fields_(scene.snapshot_fields), start_(clock_type::now()), last_print_(start_),
        policy_(policy), identity_(std::move(identity)), last_checkpoint_(start_) {
    for (std::size_t r = 0; r < scene.receivers.size(); ++r) {
      const postproc::SeismogramInfo info = seismogram_info(scene, disc, method, r, sample_interval);
      quantities_.push_back(disc.receivers[r].quantities);
      const std::string path = (dir / "seismograms" / (info.receiver + ".csv")).string();
      if (resume)
        csv_.emplace_back(path, static_cast<std::size_t>(resume->csv_bytes[r]));
      else
        csv_.emplace_back(path, info);
    }
    if (scene.write_su || scene.write_sac) {
      traces_.method = method.name;
      traces_.source = disc.sources.empty() ? Vec2{0.0, 0.0} : disc.sources.front().position;
      traces_.dt = sample_interval;
      for (std::size_t r = 0; r < scene.receivers.size(); ++r) {
        traces_.names.push_back(scene.receivers[r].name);
        traces_.positions.push_back(disc.receivers[r].position);
      }
      buffered_.assign(4, std::vector<std::vector<double>>(scene.receivers.size()));
      if (resume) buffered_ = resume->buffered;
    }
    write_su_ = scene.write_su;
    write_sac_ = scene.write_sac;
    dir_ = dir;
    if (resume) {
      energy_ = std::make_unique<LineFile>((dir / "energy.csv").string(),
                                           static_cast<std::size_t>(resume->energy_bytes));
    } else {
      energy_ = std::make_unique<LineFile>((dir / "energy.csv").string());
      energy_->line("# energies in J per metre of thickness; balance = total - source_work + "
                    "sponge_loss (constant up to the O(dt^2) error of the integrator)");
      energy_->line("t,kinetic,elastic,artificial,total,source_work,sponge_loss,balance");
    }
#ifdef HPMSEIS_WITH_VTK
    if (scene.snapshot_interval > 0.0) {
      series_ = std::make_unique<postproc::SnapshotSeries>((dir / "snapshots").string(),
                                                           method.series);
      if (resume) series_->restore(resume->snapshots);
    }
#endif
  }

  bool stop_requested() override { return stop_signal() != 0; }
  bool checkpoint_due(std::size_t step) override {
    if (policy_.every_steps > 0 && step % policy_.every_steps == 0) return true;
    return policy_.every_seconds > 0.0 &&
           std::chrono::duration<double>(clock_type::now() - last_checkpoint_).count() >=
               policy_.every_seconds;
  }
  /// DIR/checkpoint/state.bin: the run's identity, the outputs' state, the solver's state.
  void checkpoint(const solver::Simulation& sim) override {
    if (save_state(sim, checkpoint_path(dir_.string()), "checkpoint")) ++checkpoints_;
  }
  /// DIR/checkpoint/final.bin (checkpoint.keep_final): the same at the last step, before the
  /// energy check only the end forces, for continuing the run to a longer duration.
  void final_state(const solver::Simulation& sim) override {
    if (policy_.keep_final)
      final_state_saved_ = save_state(sim, final_state_path(dir_.string()), "final state");
  }
  bool final_state_saved() const { return final_state_saved_; }
  /// Checkpoints written by this process, their total wall time (s) and the last one's size.
  postproc::Json checkpoint_summary() const {
    postproc::Json j = postproc::Json::object();
    j["written"] = checkpoints_;
    j["seconds"] = checkpoint_seconds_;
    j["bytes"] = checkpoint_bytes_;
    if (checkpoints_) j["last_step"] = last_checkpoint_step_;
    j["final_state"] = final_state_saved_;
    return j;
  }

  void samples(double t, const std::vector<solver::ReceiverSample>& v) override {
    for (std::size_t r = 0; r < v.size(); ++r) {
      // The receiver's extra columns, in extra_columns' order (only those it asked for).
      double extra[6];
      std::size_t n = 0;
      const unsigned q = quantities_[r];
      if (q & solver::kReceiverAcceleration) {
        extra[n++] = v[r].ax;
        extra[n++] = v[r].ay;
      }
      if (q & solver::kReceiverStrain) {
        extra[n++] = v[r].exx;
        extra[n++] = v[r].eyy;
        extra[n++] = v[r].exy;
      }
      if (q & solver::kReceiverPressure) extra[n++] = v[r].pressure;
      csv_[r].append(t, v[r].vx, v[r].vy, v[r].ux, v[r].uy, extra, n);
    }
    if (buffered_.empty()) return;
    for (std::size_t r = 0; r < v.size(); ++r) {
      buffered_[0][r].push_back(v[r].vx);
      buffered_[1][r].push_back(v[r].vy);
      buffered_[2][r].push_back(v[r].ux);
      buffered_[3][r].push_back(v[r].uy);
    }
  }
  void energy(const solver::EnergyRecord& e) override {
    energy_->line(strprintf("%.12g,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e", e.time, e.kinetic,
                            e.elastic, e.artificial, e.total(), e.source_work, e.sponge_loss,
                            e.balance()));
  }
  void snapshot(std::size_t index, const solver::FieldView& f) override {
#ifdef HPMSEIS_WITH_VTK
    if (!series_) return;
    // Only the fields the scene asked for (output.snapshot_fields); units in the names.
    std::vector<postproc::PointArray> arrays;
    if (fields_.velocity) arrays.push_back({"velocity_m_per_s", 2, f.vx, f.vy});
    if (fields_.displacement) arrays.push_back({"displacement_m", 2, f.ux, f.uy});
    if (fields_.divergence) arrays.push_back({"divergence_velocity_1_per_s", 1, f.div, nullptr});
    if (fields_.curl) arrays.push_back({"curl_velocity_1_per_s", 1, f.curl, nullptr});
    switch (f.layout) {
      case solver::FieldView::Layout::points:
        series_->write(index, f.time, f.n, f.ref_x, f.ref_y, arrays);
        break;
      case solver::FieldView::Layout::grid:
        series_->write_grid(index, f.time, f.nx, f.ny, f.x0, f.y0, f.h, arrays);
        break;
      case solver::FieldView::Layout::quads:
        series_->write_quads(index, f.time, f.n, f.ref_x, f.ref_y, f.cells, f.n_cells, arrays);
        break;
    }
    flush();
#else
    (void)index;
    (void)f;
#endif
  }
  void warning(double t, const std::string& text) override {
    log_.line(strprintf("  warning      t = %s s: %s", num(t).c_str(), text.c_str()));
    postproc::Json w = postproc::Json::object();
    w["time"] = t;
    w["text"] = text;
    w["phase"] = "run";
    warnings_.push_back(w);
  }
  /// A warning of the set-up (banner), already logged: summary.json "run_warnings" too.
  void setup_warning(double t, const std::string& text) {
    postproc::Json w = postproc::Json::object();
    w["time"] = t;
    w["text"] = text;
    w["phase"] = "setup";
    warnings_.push_back(w);
  }
  /// The guards' warnings during the run (summary.json "run_warnings").
  postproc::Json warnings() const {
    postproc::Json a = postproc::Json::array();
    for (const auto& w : warnings_) a.push_back(w);
    return a;
  }
  void progress(const solver::ProgressInfo& p) override {
    flush();
    const auto now = clock_type::now();
    const double elapsed = seconds_since(start_);
    if (std::chrono::duration<double>(now - last_print_).count() < 2.0 && p.step != p.n_steps)
      return;
    if (p.step == p.n_steps && elapsed < 2.0) return;  // short runs: no progress lines
    last_print_ = now;
    const double frac = static_cast<double>(p.step) / static_cast<double>(p.n_steps);
    const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
    log_.line(strprintf("  step %zu/%zu  t = %.4f s  %3.0f %%  elapsed %.1f s  ETA %.1f s", p.step,
                        p.n_steps, p.time, 100.0 * frac, elapsed, eta));
  }
  void flush() {
    for (auto& c : csv_) c.flush();
    energy_->flush();
  }
  /// Closes the CSVs and writes the SU and SAC files of the samples so far (whole files
  /// written atomically, also after a failure).
  void close() {
    for (auto& c : csv_) c.close();
    energy_->close();
    if (buffered_.empty() || buffered_[0].empty() || buffered_[0][0].empty()) return;
    static const char* names[4] = {"vx", "vy", "ux", "uy"};
    for (int c = 0; c < 4; ++c) {
      const std::string comp = names[c];
      if (write_su_) postproc::write_su((dir_ / "seismograms" / (comp + ".su")).string(), traces_, buffered_[c]);
      if (write_sac_)
        for (std::size_t r = 0; r < traces_.names.size(); ++r)
          postproc::write_sac((dir_ / "seismograms" / (traces_.names[r] + "." + comp + ".sac")).string(),
                              traces_, r, comp, buffered_[c][r]);
    }
  }
  std::size_t snapshot_count() const {
#ifdef HPMSEIS_WITH_VTK
    return series_ ? series_->count() : 0;
#else
    return 0;
#endif
  }

 private:
  /// Writes the run's identity, the outputs' state and the solver's state to `path`; false
  /// (with a warning in run.log) if it cannot be written.
  bool save_state(const solver::Simulation& sim, const std::string& path, const char* what) {
    const auto t0 = clock_type::now();
    flush();
    OutputState s;
    for (const auto& c : csv_) s.csv_bytes.push_back(c.size());
    s.energy_bytes = energy_->size();
    s.buffered = buffered_;
#ifdef HPMSEIS_WITH_VTK
    if (series_) s.snapshots = series_->entries();
#endif
    StateWriter w(identity_);
    s.save(w);
    sim.save_state(w);
    const double bytes = static_cast<double>(w.bytes().size());
    const bool periodic = std::string(what) == "checkpoint";
    try {
      write_checkpoint(path, w.take());
    } catch (const RuntimeFailure& e) {
      // A periodic checkpoint that cannot be written (disk full, say) must not end a healthy
      // run: the previous checkpoint stays valid. A stop's checkpoint failing is an error.
      if (periodic && stop_signal() != 0) throw;
      std::error_code ec;
      fs::remove(path + ".tmp", ec);
      log_.line(strprintf("  warning      %s at step %zu not written (%s); %s", what,
                          sim.steps_done(), e.what(),
                          periodic ? "the run goes on, the previous checkpoint stays"
                                   : "the run cannot be continued to a longer duration"));
      last_checkpoint_ = clock_type::now();
      return false;
    }
    last_checkpoint_ = clock_type::now();
    checkpoint_seconds_ += seconds_since(t0);
    checkpoint_bytes_ = bytes;
    if (periodic) last_checkpoint_step_ = sim.steps_done();
    if (stop_signal() != 0 || seconds_since(t0) > 1.0)
      log_.line(strprintf("  %-12s step %zu, t = %s s: %s (%.1f MB, %.2f s)", what,
                          sim.steps_done(), num(sim.time()).c_str(), path.c_str(), bytes / 1e6,
                          seconds_since(t0)));
    return true;
  }

  RunLog& log_;
  std::vector<postproc::Json> warnings_;
  Scene::SnapshotFields fields_;
  std::vector<postproc::SeismogramCsvWriter> csv_;
  std::vector<unsigned> quantities_;  ///< per receiver: solver::ReceiverQuantity flags
  // SU / SAC: every sample kept until close(), per component (vx, vy, ux, uy) and receiver.
  bool write_su_ = false, write_sac_ = false;
  fs::path dir_;
  postproc::TraceSet traces_;
  std::vector<std::vector<std::vector<double>>> buffered_;
  std::unique_ptr<LineFile> energy_;
#ifdef HPMSEIS_WITH_VTK
  std::unique_ptr<postproc::SnapshotSeries> series_;
#endif
  clock_type::time_point start_, last_print_;
  CheckpointPolicy policy_;
  std::string identity_;  ///< the header records (write_identity) every checkpoint starts with
  clock_type::time_point last_checkpoint_;
  std::size_t checkpoints_ = 0, last_checkpoint_step_ = 0;
  bool final_state_saved_ = false;
  double checkpoint_seconds_ = 0.0, checkpoint_bytes_ = 0.0;
};

/// The sources as the scene gives them (kind, place, amplitude, wavelet and its samples).
std::uint64_t sources_fingerprint(const Scene& scene) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&h](const auto& v) { h = fnv1a(&v, sizeof v, h); };
  for (const solver::PointSource& s : scene.sources) {
    add(s.position);
    add(s.type);
    add(s.direction);
    add(s.amplitude);
    add(s.moment);
    add(s.wavelet.type);
    add(s.wavelet.f0);
    add(s.wavelet.t0);
    if (s.wavelet.samples) {
      h = fnv1a(s.wavelet.samples->t.data(), sizeof(double) * s.wavelet.samples->t.size(), h);
      h = fnv1a(s.wavelet.samples->s.data(), sizeof(double) * s.wavelet.samples->s.size(), h);
    }
  }
  return h;
}

std::string snapshot_field_list(const Scene::SnapshotFields& f) {
  std::string out;
  for (const auto& [on, name] : {std::pair{f.velocity, "velocity"}, {f.displacement, "displacement"},
                                 {f.divergence, "divergence"}, {f.curl, "curl"}})
    if (on) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

postproc::Json vec_json(Vec2 v) {
  postproc::Json a = postproc::Json::array();
  a.push_back(v.x);
  a.push_back(v.y);
  return a;
}

/// The time-step records of a checkpoint (Simulation::save_state's first records), read before
/// the run is set up: a run continued to a longer duration keeps the dt it had.
struct CheckpointSteps {
  double dt = 0.0;
  std::uint64_t n_steps = 0, step = 0;
  int sample_every = 0, snapshot_every = 0, energy_every = 0;
};

CheckpointSteps peek_steps(const std::string& payload, const std::string& path, const Scene& scene) {
  StateReader r(payload, path);
  (void)read_identity(r);
  (void)OutputState::load(r, scene.receivers.size(), scene.write_su || scene.write_sac);
  CheckpointSteps c;
  std::string what;
  std::uint64_t receivers = 0;
  r.text("discretisation", what);
  r.value("dt", c.dt);
  r.value("n_steps", c.n_steps);
  r.value("sample_every", c.sample_every);
  r.value("snapshot_every", c.snapshot_every);
  r.value("energy_every", c.energy_every);
  r.value("receivers", receivers);
  r.value("step", c.step);
  return c;
}

/// The key of a --set override ("time.duration" of "time.duration = 2").
std::string set_key(const std::string& set) {
  std::string key = set.substr(0, set.find('='));
  while (!key.empty() && key.back() == ' ') key.pop_back();
  while (!key.empty() && key.front() == ' ') key.erase(key.begin());
  return key;
}

/// What an earlier `hpmseis run` left in `dir`, described for the refusal to write over it;
/// empty if nothing. A run directory is one that holds a checkpoint (checkpoint/state.bin), a
/// summary.json of a run (with a "status"), a run.log, an energy.csv or a run's seismograms or
/// snapshot series: what `hpmseis run` writes. `advice` gets what to do instead.
std::string earlier_run(const fs::path& dir, std::string& advice) {
  std::error_code ec;
  const std::string abs = fs::absolute(dir).lexically_normal().string();
  std::string status;
  {
    std::ifstream in(dir / "summary.json");
    std::stringstream text;
    text << in.rdbuf();
    const std::string j = text.str();
    const std::string tag = "\"status\": \"";
    const std::size_t at = j.find(tag);
    if (at != std::string::npos)
      status = j.substr(at + tag.size(), j.find('"', at + tag.size()) - at - tag.size());
  }
  const std::string replace = "give --overwrite to delete it and start again, or choose another "
                              "output directory";
  if (fs::exists(checkpoint_path(dir.string()), ec)) {
    advice = "continue it with hpmseis run --resume " + abs + ", " + replace;
    return "holds a run that stopped before its end, with a checkpoint (" +
           checkpoint_path(dir.string()) + ")";
  }
  if (status == "completed") {
    advice = fs::exists(final_state_path(dir.string()), ec)
                 ? "give --overwrite to replace it, choose another output directory, or continue "
                   "it to a longer time with hpmseis run --resume " + abs +
                       " --set time.duration=T"
                 : "give --overwrite to replace it, or choose another output directory";
    return "holds a completed run (summary.json)";
  }
  advice = "give --overwrite to replace it, or choose another output directory";
  if (status == "failed") return "holds a run that failed (summary.json: \"failed\")";
  if (!status.empty())
    return "holds a run that did not finish and has no checkpoint to resume from (summary.json: "
           "\"" + status + "\")";
  if (fs::exists(dir / "run.log", ec)) return "holds the run.log of an earlier run";
  // Outputs without a log (a run of an older version, or files put there): never removed
  // unasked either.
  if (fs::exists(dir / "energy.csv", ec)) return "holds the energy.csv of an earlier run";
  for (const char* sub : {"seismograms", "snapshots"})
    if (fs::is_directory(dir / sub, ec))
      for (const auto& e : fs::directory_iterator(dir / sub, ec))
        if (is_run_output(sub, e.path()))
          return "holds outputs of an earlier run (" + (fs::path(sub) / e.path().filename()).string() + ")";
  return {};
}

/// Removes what an earlier run wrote that this run would not overwrite: seismograms,
/// snapshots and checkpoints (run.log, summary.json and energy.csv are rewritten).
void remove_earlier_run(const fs::path& dir) {
  clear_previous_outputs(dir);
  for (const char* f : {"state.bin", "state.bin.tmp", "final.bin", "final.bin.tmp", "scene.toml"})
    fs::remove(fs::path(checkpoint_directory(dir.string())) / f);
}

/// --dry-run: runs a few steps to measure the time per point-step on this machine now.
class ProbeObserver : public solver::Observer {
 public:
  ProbeObserver(std::size_t max_steps, double max_seconds)
      : max_steps_(max_steps), max_seconds_(max_seconds), start_(clock_type::now()) {}
  void samples(double, const std::vector<solver::ReceiverSample>&) override {}
  bool stop_requested() override {
    ++steps_;
    return steps_ >= max_steps_ || (steps_ >= 2 && seconds_since(start_) >= max_seconds_);
  }

 private:
  std::size_t max_steps_, steps_ = 0;
  double max_seconds_;
  clock_type::time_point start_;
};

/// "42 s", "12.5 min", "3.2 h".
std::string wall_time_text(double seconds) {
  if (seconds < 120.0) return strprintf("%.3g s", seconds);
  if (seconds < 7200.0) return strprintf("%.3g min", seconds / 60.0);
  return strprintf("%.3g h", seconds / 3600.0);
}

/// --dry-run, after the banner: the disk the run would take and its time, estimated from a
/// probe of a few steps on this machine now (the state they leave is discarded). Writes nothing.
int dry_run_plan(RunLog& log, solver::Simulation& sim, const MethodSetup& method,
                 const fs::path& dir, double output_bytes, double checkpoint_bytes,
                 bool replaces, clock_type::time_point t_start) {
  const double setup_seconds = seconds_since(t_start);
  const solver::TimeStepInfo& ts = sim.time_step();
  const std::string point = method.points.substr(0, method.points.size() - 1);
  const double n_points = static_cast<double>(method.n_points);
  std::error_code ec;
  log.line("  dry run      nothing is written: " +
           (fs::exists(dir, ec) ? dir.string() + (replaces ? " holds an earlier run, which "
                                                             "--overwrite would replace"
                                                           : " exists")
                                : dir.string() + " would be created"));
  fs::path where;
  const double free = free_bytes(dir, where);
  log.line(strprintf("  disk         about %s of outputs (seismograms, energy.csv, snapshots) and "
                     "up to %s of checkpoints; %s",
                     size_text(output_bytes).c_str(), size_text(checkpoint_bytes).c_str(),
                     free < 0 ? "free space unknown"
                              : strprintf("%.3g GB free under %s", free / 1e9,
                                          where.string().c_str()).c_str()));
  // Probe: up to 200 steps or 1 s of stepping. HPM's active region skips particles at rest,
  // so the rate is per point actually updated and the estimate counts every point every step
  // (an upper bound when the waves never fill the domain).
  ProbeObserver probe(200, 1.0);
  const solver::RunResult r = sim.run(probe);
  const double steps = static_cast<double>(r.steps_done);
  const double updated = sim.updated_fraction().value_or(1.0);
  const double rate = r.seconds_compute > 0.0 ? steps * n_points * updated / r.seconds_compute : 0.0;
  const double loop = rate > 0.0 ? static_cast<double>(ts.n_steps) * n_points / rate : 0.0;
  log.line(strprintf("  time         about %s: set-up %s (measured) + time loop %s (%zu steps x "
                     "%zu %s at %.3g %s-steps/s, measured over %zu steps on %d threads now%s); "
                     "snapshot and checkpoint writing not included",
                     wall_time_text(setup_seconds + loop).c_str(),
                     wall_time_text(setup_seconds).c_str(), wall_time_text(loop).c_str(),
                     ts.n_steps, method.n_points, method.points.c_str(), rate, point.c_str(),
                     r.steps_done, omp_get_max_threads(),
                     updated < 1.0 ? strprintf(", %.0f %% of them updated by the active region: "
                                               "the estimate counts all",
                                               100.0 * updated).c_str()
                                   : ""));
  return 0;
}

}  // namespace

std::string output_directory(const CommonOptions& options, const std::string& scene_default) {
  return options.out ? *options.out : scene_default;
}

std::string output_option(const CommonOptions& options) {
  return options.out ? "--out" : "output.directory";
}

int run_command(const RunOptions& given) {
  const auto t_total = clock_type::now();
  RunOptions options = given;
  // --resume DIR: the scene, the overrides and the method come from DIR's checkpoint.
  std::string checkpoint_payload, checkpoint_file;
  RunIdentity identity;
  int lock_fd = -1;  // DIR/checkpoint/lock, held until the process ends
  auto busy = [](const std::string& dir, const std::string& owner) {
    return InputError(dir + " is in use by " + owner + " (another hpmseis run or resume writes "
                      "there); wait for it to end, or choose another --out");
  };
  // --resume DIR --set time.duration=T: continue the run (completed or stopped) to t = T.
  std::optional<std::string> extension;  // the --set that extends the run
  if (options.resume) {
    const std::string& rdir = *options.resume;
    if (!options.scene.empty() || options.out || options.method_given || options.overwrite ||
        options.dry_run)
      throw InputError("--resume " + rdir + ": give no SCENE, --out, --method, --overwrite or "
                       "--dry-run with --resume; the run continues with the scene, overrides and "
                       "method it started with (only --threads, --quiet and --set "
                       "time.duration=T, to continue it to a longer time, may be given)");
    for (const std::string& set : options.sets) {
      if (set_key(set) != "time.duration")
        throw InputError("--resume " + rdir + ": --set " + set + ": only time.duration can be "
                         "set with --resume (to continue the run to a longer time); any other "
                         "key would change the run the checkpoint holds. Start a new run with "
                         "hpmseis run SCENE --set ... for that");
      extension = set;
    }
    // Locked before the checkpoint is read: the run that owns DIR may be writing it.
    if (std::filesystem::is_directory(checkpoint_directory(rdir)))
      if (const auto owner = lock_output_directory(rdir, lock_fd))
        throw busy(rdir, *owner);
    // A run that stopped continues from state.bin; a completed one (extended only) from the
    // state its last step left (final.bin).
    checkpoint_file = checkpoint_path(rdir);
    if (!fs::exists(checkpoint_file) && fs::exists(final_state_path(rdir))) {
      if (!extension)
        throw InputError("--resume " + rdir + ": the run completed (see summary.json), there is "
                         "nothing to resume; to continue it to a longer time give --set "
                         "time.duration=T with T beyond its end");
      checkpoint_file = final_state_path(rdir);
      checkpoint_payload = read_checkpoint_file(checkpoint_file);
    } else if (!fs::exists(checkpoint_file) && extension && fs::is_directory(rdir)) {
      throw InputError("--resume " + rdir + ": there is no checkpoint (" + checkpoint_file +
                       ") nor the final state of a completed run (" + final_state_path(rdir) +
                       ", kept unless checkpoint.keep_final = false), so the run cannot be "
                       "continued; run the scene again with the longer time.duration");
    } else {
      checkpoint_payload = read_checkpoint(rdir);
    }
    StateReader header(checkpoint_payload, checkpoint_file);
    identity = read_identity(header);
    options.method = identity.method;
    if (extension) identity.sets.push_back(*extension);  // a later resume keeps the new end
    options.sets = identity.sets;
    options.out = rdir;
  } else if (options.scene.empty()) {
    throw InputError("run: give a SCENE file (or --resume DIR to continue a checkpointed run)");
  }
  MethodSetup (*setup)(const Scene&, Discretisation&) = nullptr;
  if (options.method == "hpm") setup = setup_hpm;
  else if (options.method == "fdm") setup = setup_fdm;
  else if (options.method == "fem") setup = setup_fem;
  else
    throw InputError("--method " + options.method +
                     ": unknown method; use hpm (the particle method), fdm (staggered-grid "
                     "finite differences, box domains) or fem (Q4 finite elements)");
  if (options.threads) {
    const int max_threads = 4 * omp_get_num_procs();
    if (*options.threads < 1 || *options.threads > max_threads)
      throw InputError(strprintf("--threads %d: use 1 to %d (this machine has %d cores)",
                                 *options.threads, max_threads, omp_get_num_procs()));
    omp_set_num_threads(*options.threads);
  }
  const int threads = omp_get_max_threads();
  RunLog log(options.quiet);

  // Everything that can fail on input happens before the output directory is touched.
  Scene scene;
  std::optional<CheckpointSteps> extended;  // the run being continued to a longer time
  bool scene_dt = false;  // time.dt given by the scene (an extension fixes dt to the run's)
  if (options.resume) {
    // The scene as it was when the run started (kept in the checkpoint), read as if it were
    // still at its original place (its relative file paths, its name in the outputs).
    const std::string copy = (fs::path(checkpoint_directory(*options.resume)) / "scene.toml").string();
    write_file_atomically(copy, identity.scene_text);
    scene = load_scene(identity.scene_absolute, identity.sets, copy);
    scene.path = identity.scene;
    if (sources_fingerprint(scene) != identity.sources)
      throw InputError("--resume " + *options.resume + ": the sources differ from the run's "
                       "(a wavelet_file changed since the checkpoint was written), so the run "
                       "cannot be resumed; restore the file or start the run again");
    scene_dt = scene.time.dt.has_value();
    // A resumed run keeps the time step of the run so far. The default dt depends on the
    // duration (safety x limit shortened to end exactly at it), so a run continued to another
    // end (now or before a stop) would otherwise get another one; n_steps = ceil(T / dt).
    const CheckpointSteps steps = peek_steps(checkpoint_payload, checkpoint_file, scene);
    scene.time.dt = steps.dt;
    if (extension) {
      // The new end must lie beyond the state continued from: the end of a completed run, the
      // checkpoint of a stopped one (whose planned end it replaces, later or earlier).
      extended = steps;
      const double from = static_cast<double>(steps.step) * steps.dt;
      if (!(scene.time.duration > from * (1.0 + 1e-9)))
        throw InputError(strprintf(
            "--set %s: the %s at t = %s s (step %llu, dt = %s s); give a time.duration beyond it",
            extension->c_str(), steps.step == steps.n_steps ? "run ended" : "checkpoint is",
            num(from).c_str(), static_cast<unsigned long long>(steps.step), num(steps.dt).c_str()));
    }
  } else {
    scene = load_scene(options.scene, options.sets);
    scene_dt = scene.time.dt.has_value();
    std::ifstream in(options.scene, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    identity = {options.method, options.scene, fs::absolute(options.scene).lexically_normal().string(),
                options.sets, text.str(), sources_fingerprint(scene)};
  }
  if (scene.snapshot_interval > 0.0) {
#ifndef HPMSEIS_WITH_VTK
    throw InputError(scene.where("output.snapshot_interval") +
                     ": output.snapshot_interval: this build has no VTK; rebuild with VTK");
#endif
  }
  Discretisation disc = place_points(scene);
  MethodSetup method = setup(scene, disc);
  solver::Simulation& sim = *method.sim;
  const solver::TimeStepInfo& ts = sim.time_step();

  // Receiver sampling and snapshot intervals in whole steps.
  int sample_every = 1;
  if (scene.sample_interval) {
    sample_every = steps_for(*scene.sample_interval, ts.dt, ts.n_steps);
    double f0_max = 0.0;
    for (const auto& s : scene.sources) f0_max = std::max(f0_max, s.wavelet.f0);
    if (scene.initial_wave) f0_max = std::max(f0_max, scene.initial_wave->f0);
    if (1.0 / (2.0 * sample_every * ts.dt) < 5.0 * f0_max)
      throw InputError(strprintf(
          "%s: output.sample_interval: %s s (%d steps of %s s) puts the Nyquist frequency "
          "below 5 f0 = %s Hz; use at most %s s (a whole number of steps)",
          scene.where("output.sample_interval").c_str(), num(*scene.sample_interval).c_str(),
          sample_every, num(ts.dt).c_str(), num(5 * f0_max).c_str(),
          num(std::max(1.0, std::floor(1.0 / (10.0 * f0_max * ts.dt))) * ts.dt).c_str()));
  }
  if (scene.write_su && !scene.receivers.empty()) {
    try {  // SU's whole-microsecond interval and 65535-sample limit, checked before the run
      (void)postproc::su_sampling(sample_every * ts.dt, ts.n_steps / static_cast<std::size_t>(sample_every) + 1);
    } catch (const InputError& e) {
      throw InputError(scene.where("output.seismogram_formats") + ": output.seismogram_formats: " + e.what());
    }
  }
  const int snapshot_every =
      scene.snapshot_interval > 0
          ? steps_for(scene.snapshot_interval, ts.dt, ts.n_steps)
          : 0;
  const int energy_every = scene.energy_interval
                               ? steps_for(*scene.energy_interval, ts.dt, ts.n_steps)
                               : scene.time.energy_every;
  sim.set_output_intervals(sample_every, snapshot_every, scene.snapshot_fields.displacement,
                           scene.snapshot_fields.divergence || scene.snapshot_fields.curl);
  sim.set_energy_interval(energy_every);
  if (extended) {
    // An interval longer than the run so far was cut to its length: the longer run would
    // sample differently, so its outputs cannot continue those written.
    const std::pair<const char*, std::pair<int, int>> cadences[] = {
        {"output.sample_interval (seismograms)", {extended->sample_every, sample_every}},
        {"output.snapshot_interval", {extended->snapshot_every, snapshot_every}},
        {"output.energy_interval", {extended->energy_every, energy_every}}};
    for (const auto& [key, every] : cadences)
      if (every.first != every.second)
        throw InputError(strprintf(
            "--set %s: %s gives every %d steps in the longer run but gave every %d in the run "
            "so far (an interval longer than a run is cut to the run), so its outputs cannot be "
            "continued; run the scene again with the longer time.duration",
            extension->c_str(), key, every.second, every.first));
  }

  // A resumed run takes the solver's and the outputs' state from the checkpoint, which must
  // match this set-up record by record (checked before anything is written).
  std::optional<OutputState> resumed;
  if (options.resume) {
    StateReader r(checkpoint_payload, checkpoint_file);
    (void)read_identity(r);
    resumed = OutputState::load(r, scene.receivers.size(), scene.write_su || scene.write_sac);
    sim.load_state(r, extended.has_value());
    if (!r.at_end()) r.mismatch("it holds more records than this run has");
  }
  StateWriter identity_records;
  write_identity(identity_records, identity);
  CheckpointPolicy policy{scene.checkpoint_every_steps, 60.0 * scene.checkpoint_every_minutes,
                          scene.checkpoint_keep_final};

  // Output size: CSV rows of ~80 bytes, snapshots of at most ~80 bytes per point.
  const fs::path dir = output_directory(options, scene.output_directory);
  double output_bytes = 0.0, checkpoint_bytes = 0.0;
  {
    const double steps = static_cast<double>(ts.n_steps);
    const double rows = steps / sample_every + 1.0;
    output_bytes = 80.0 * rows * static_cast<double>(scene.receivers.size()) + 110.0 * steps / 10.0;
    if (snapshot_every)
      output_bytes += 80.0 * (steps / snapshot_every + 1.0) * static_cast<double>(method.n_points);
    // A resumed run writes only the rest; a checkpoint needs up to twice the solver's arrays
    // (the new one is written before the old one goes).
    if (resumed) output_bytes *= 1.0 - static_cast<double>(sim.steps_done()) / std::max(steps, 1.0);
    checkpoint_bytes = 2.0 * static_cast<double>(sim.memory_bytes());
    check_output_size(scene, dir, output_bytes + checkpoint_bytes);
  }

  // The output directory must be writable, and must not hold an earlier run unless asked to
  // replace it (--overwrite), nor be in use by a run (then not even with --overwrite). Only
  // read here: a refusal leaves DIR exactly as it was.
  const std::string out_option = output_option(options);
  std::string earlier;  // what an earlier run left in DIR
  if (!resumed) {
    check_output_directory(dir.string(), out_option);
    if (const auto owner = output_directory_owner(dir.string())) throw busy(dir.string(), *owner);
    std::string advice;
    earlier = earlier_run(dir, advice);
    if (!earlier.empty() && !options.overwrite)
      throw InputError(out_option + " " + dir.string() + ": the directory " + earlier + "; " +
                       advice);
  } else {
    // Every output the checkpoint counts on must still be there, at least as long as then.
    auto require = [&](const fs::path& f, std::uint64_t bytes) {
      std::error_code ec;
      const auto size = fs::file_size(f, ec);
      if (ec || size < bytes)
        throw InputError(strprintf(
            "--resume %s: %s is %s since the checkpoint; the outputs were changed, so the run "
            "cannot be resumed (start it again with hpmseis run SCENE)",
            dir.string().c_str(), f.string().c_str(), ec ? "missing" : "shorter"));
    };
    for (std::size_t r = 0; r < scene.receivers.size(); ++r)
      require(dir / "seismograms" / (scene.receivers[r].name + ".csv"), resumed->csv_bytes[r]);
    require(dir / "energy.csv", resumed->energy_bytes);
    for (const auto& entry : resumed->snapshots) require(dir / "snapshots" / entry.second, 1);
  }

  // Banner.
  double f_max = 0.0;
  for (const auto& s : scene.sources) f_max = std::max(f_max, s.wavelet.max_frequency());
  if (scene.initial_wave) f_max = std::max(f_max, 2.5 * scene.initial_wave->f0);
  // Slowest waves of the materials present (the first material fills what nothing claims).
  double vs_min = INFINITY, vp_min = INFINITY, vs_max = 0, vp_max = 0, rho_min = INFINITY, rho_max = 0;
  std::size_t n_present = 0;
  std::vector<char> present(scene.materials.size(), 0);
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    if (options.method == "hpm" && m < disc.fill.per_material.size() &&
        disc.fill.per_material[m] == 0)
      continue;
    present[m] = 1;
    const auto& mt = scene.materials[m];
    ++n_present;
    const solver::MaterialGrid* g = mt.grid.get();  // gridded: the ranges over its nodes
    vs_min = std::min(vs_min, mt.vs > 0 ? mt.vs : (g ? g->vp_min : mt.vp));
    vp_min = std::min(vp_min, g ? g->vp_min : mt.vp);
    vs_max = std::max(vs_max, g ? g->vs_max : mt.vs);
    vp_max = std::max(vp_max, mt.vp);
    rho_min = std::min(rho_min, g ? g->rho_min : mt.rho);
    rho_max = std::max(rho_max, mt.rho);
  }
  const double h = method.spacing;
  const double ppw_s = vs_min / f_max / h, ppw_p = vp_min / f_max / h;
  // After set_output_intervals: snapshot-only arrays count.
  const double memory = method.model_memory + static_cast<double>(sim.memory_bytes());
  const double n_points = static_cast<double>(method.n_points);
  log.line("hpmseis " HPMSEIS_VERSION ": " + method.title + " run of \"" + scene.title + "\" (" +
           scene.path + ")");
  log.line("  domain       " + disc.domain.description);
  log.line(strprintf("  boundary     %s m free surface, %s m absorbing; area %.6g m^2",
                     num(disc.domain.boundary_length(geometry::BoundaryKind::free)).c_str(),
                     num(disc.domain.boundary_length(geometry::BoundaryKind::absorbing)).c_str(),
                     disc.domain.area()));
  for (const auto& line : method.banner) log.line(line);
  if (n_present > 1)
    log.line(strprintf("  materials    %zu present: vp %s-%s m/s, vs %s-%s m/s, rho %s-%s kg/m^3 "
                       "(resolution below is for the slowest)",
                       n_present, num(vp_min).c_str(), num(vp_max).c_str(), num(vs_min).c_str(),
                       num(vs_max).c_str(), num(rho_min).c_str(), num(rho_max).c_str()));
  log.line(strprintf("  receivers    %zu%s", scene.receivers.size(),
                     scene.receivers.empty() ? " (none: no seismograms will be written)" : ""));
  const std::string time_scheme_reason =
      !scene.time_scheme_auto ? "given"
      : method.name == "hpm"  ? scene.time_scheme_reason
                              : "auto: the only scheme of --method " + method.name;
  const std::string time_scheme_line =
      (ts.scheme == solver::TimeScheme::fourth_order
           ? std::string("fourth-order scheme, two force evaluations per step")
           : std::string("Stormer-Verlet, second order")) +
      " (" + time_scheme_reason + ")";
  log.line(strprintf("  stability    %s: dt limit %s s, Courant %.3f", ts.stability.method.c_str(),
                     num(ts.stability.dt_limit).c_str(), ts.courant_limit()));
  log.line(strprintf("  time step    dt = %s s (%s; %.2f of the limit), Courant vp dt/h = %.3f; "
                     "%zu steps to t = %s s; %s",
                     num(ts.dt).c_str(),
                     resumed ? "kept from the run so far" : ts.user_dt ? "from the scene" : "default",
                     ts.dt / ts.stability.dt_limit, ts.courant, ts.n_steps,
                     num(static_cast<double>(ts.n_steps) * ts.dt).c_str(),
                     time_scheme_line.c_str()));
  log.line(strprintf("  resolution   %.1f points per minimum S wavelength, %.1f per P (vs %s, vp %s "
                     "m/s at the wavelet band edge %s Hz; h = %s m)",
                     ppw_s, ppw_p, num(vs_min).c_str(), num(vp_min).c_str(), num(f_max).c_str(),
                     num(h).c_str()));
  // Banner warnings: run.log, and summary.json "run_warnings" with phase "setup".
  std::vector<std::string> setup_warnings;
  auto warn = [&](const std::string& w) {
    log.line("  warning      " + w);
    setup_warnings.push_back(w);
  };
  const SurfaceCheck surface =
      check_free_surface(scene, disc, method.name, h, f_max, present, method.spacing_key);
  if (!surface.banner.empty()) log.line(surface.banner);
  if (surface.warning) warn(*surface.warning);
  for (const auto& w : method.warnings) warn(w);
  for (const auto& w : scene.warnings) warn(w);
  for (std::size_t k = 0; k < scene.sources.size(); ++k)
    if (scene.sources[k].wavelet.t0 > scene.time.duration)
      warn(strprintf("source %zu peaks at t0 = %s s, after the end of the run", k,
                     num(scene.sources[k].wavelet.t0).c_str()));
  if (scene.sample_interval)
    if (const auto w = interval_warning(scene, "output.sample_interval", *scene.sample_interval,
                                        sample_every, ts.dt, ts.n_steps))
      warn(*w);
  if (snapshot_every)
    if (const auto w = interval_warning(scene, "output.snapshot_interval", scene.snapshot_interval,
                                        snapshot_every, ts.dt, ts.n_steps))
      warn(*w);
  if (!ts.stability.converged)
    log.line("  note         the stability iteration did not settle; the dt limit keeps a 5 % margin");
  if (ts.dt > ts.stability.dt_limit)
    warn("dt is ABOVE the stability limit (time.allow_unstable = true): "
         "expect a blow-up; this is for stability studies only");
  if (ppw_s < 15.0)
    warn(strprintf("fewer than 15 points per S wavelength: expect dispersion "
                   "of the S wave (docs/method.md); use %s <= %s m",
                   method.spacing_key.c_str(), num(vs_min / f_max / 15.0).c_str()));
  log.line(strprintf("  memory       %s (%.0f bytes per %s)", mb(memory).c_str(),
                     memory / n_points,
                     method.points.substr(0, method.points.size() - 1).c_str()));
  const char* wait_policy = std::getenv("OMP_WAIT_POLICY");  // main() makes passive the default
  log.line(strprintf("  threads      %d (OpenMP, OMP_WAIT_POLICY=%s; results are identical for "
                     "any count)", threads, wait_policy ? wait_policy : "unset"));
  if (extended)
    log.line(strprintf("  continued    from step %zu (t = %s s) of the run so far (%s at step %llu) "
                       "to step %zu (t = %s s), dt unchanged",
                       sim.steps_done(), num(sim.time()).c_str(),
                       extended->step == extended->n_steps ? "ended" : "planned to end",
                       static_cast<unsigned long long>(extended->n_steps), ts.n_steps,
                       num(static_cast<double>(ts.n_steps) * ts.dt).c_str()));
  else if (resumed)
    log.line(strprintf("  resumed      from the checkpoint at step %zu of %zu (t = %s s)",
                       sim.steps_done(), ts.n_steps, num(sim.time()).c_str()));
  {
    std::string when;
    if (policy.every_steps) when = strprintf("every %zu steps, ", policy.every_steps);
    if (policy.every_seconds > 0) when += "every " + num(scene.checkpoint_every_minutes) + " min, ";
    log.line("  checkpoints  " + when + "and on SIGINT / SIGTERM: " +
             checkpoint_path(dir.string()) + " (continue with hpmseis run --resume " +
             fs::absolute(dir).lexically_normal().string() + ")");
  }
  log.line(strprintf("  output       %s: seismograms every %d step(s) = %s s%s%s", dir.string().c_str(),
                     sample_every, num(sample_every * ts.dt).c_str(),
                     snapshot_every ? strprintf(", snapshots every %s s (%s)",
                                                num(snapshot_every * ts.dt).c_str(),
                                                snapshot_field_list(scene.snapshot_fields).c_str()).c_str()
                                    : "",
                     scene.remove_time_dispersion && !scene.receivers.empty()
                         ? "; at the end also NAME.tdc.csv, without Verlet's time dispersion"
                         : ""));
  if (options.dry_run)
    return dry_run_plan(log, sim, method, dir, output_bytes, checkpoint_bytes, !earlier.empty(),
                        t_total);

  // Output directory (created only now that the input is known to be good).
  try {
    fs::create_directories(dir / "seismograms");
    if (snapshot_every) fs::create_directories(dir / "snapshots");
    fs::create_directories(checkpoint_directory(dir.string()));
  } catch (const fs::filesystem_error& e) {
    throw InputError(out_option + " " + dir.string() + ": cannot create the output directory: " +
                     e.code().message() + "; choose another " + out_option);
  }
  // One run per directory: a second run or a resume while the first still writes would
  // interleave their outputs.
  if (lock_fd < 0)
    if (const auto owner = lock_output_directory(dir.string(), lock_fd))
      throw busy(dir.string(), *owner);
  if (resumed) {
    // SU / SAC files are whole-run files written at the end (or at a stop): those of an
    // earlier stop would look complete.
    for (const auto& e : fs::directory_iterator(dir / "seismograms"))
      if (e.path().extension() == ".su" || e.path().extension() == ".sac") fs::remove(e.path());
    log.append_to((dir / "run.log").string());
  } else {
    remove_earlier_run(dir);  // --overwrite (or the leftovers of a run that never got going)
    log.open((dir / "run.log").string());
  }

  // Summary: written now as "running", rewritten atomically at the end.
  postproc::Json summary = postproc::Json::object();
  summary["hpmseis_version"] = HPMSEIS_VERSION;
  summary["scene"] = scene.path;
  summary["title"] = scene.title;
  summary["method"] = method.name;
  summary["status"] = "running";
  summary["n_points"] = method.n_points;
  summary["points"] = method.points;
  summary["spacing"] = h;
  summary["dt"] = ts.dt;
  summary["time_scheme"] = ts.scheme == solver::TimeScheme::fourth_order ? "fourth_order" : "verlet";
  summary["time_scheme_choice"] = time_scheme_reason;
  summary["dt_limit"] = ts.stability.dt_limit;
  summary["dt_user"] = scene_dt;
  summary["courant"] = ts.courant;
  summary["courant_limit"] = ts.courant_limit();
  summary["omega_max"] = ts.stability.omega_max;
  summary["stability_method"] = ts.stability.method;
  summary["n_steps"] = ts.n_steps;
  summary["duration"] = static_cast<double>(ts.n_steps) * ts.dt;
  summary["threads"] = threads;
  summary["omp_wait_policy"] = wait_policy ? wait_policy : "";
  summary["memory_bytes"] = memory;
  summary["points_per_s_wavelength"] = ppw_s;
  if (surface.has_free_surface) {  // null without a free surface (or with fluids only)
    summary["points_per_rayleigh_wavelength"] = surface.points_per_rayleigh;
    summary["rayleigh_speed_min"] = surface.rayleigh_speed_min;
  } else {
    summary["points_per_rayleigh_wavelength"] = postproc::Json();
  }
  summary["seismogram_sample_interval"] = sample_every * ts.dt;
  if (const auto* members = method.summary.members())
    for (const auto& [key, value] : *members) summary[key] = value;
  summary["receivers"] = postproc::Json::array();
  for (std::size_t r = 0; r < scene.receivers.size(); ++r) {
    postproc::Json rj = method.receiver_fields[r];
    rj["name"] = scene.receivers[r].name;
    rj["requested_position"] = vec_json(scene.receivers[r].position);
    rj["used_position"] = vec_json(disc.receivers[r].position);
    rj["file"] = "seismograms/" + scene.receivers[r].name + ".csv";
    summary["receivers"].push_back(rj);
  }
  summary["sources"] = postproc::Json::array();
  for (std::size_t k = 0; k < scene.sources.size(); ++k) {
    postproc::Json sj = method.source_fields[k];
    sj["requested_position"] = vec_json(scene.sources[k].position);
    sj["used_position"] = vec_json(disc.sources[k].position);
    summary["sources"].push_back(sj);
  }
  // Output files first: if one cannot be created, no "running" summary is left behind.
  if (resumed) summary["resumed_from_step"] = sim.steps_done();
  if (extended) summary["continued_from_n_steps"] = extended->n_steps;
  const std::size_t first_step = sim.steps_done();
  RunOutput output(dir, scene, disc, method, sample_every * ts.dt, log,
                   resumed ? &*resumed : nullptr, policy, identity_records.bytes());
  for (const std::string& w : setup_warnings) output.setup_warning(sim.time(), w);
  const std::string summary_path = (dir / "summary.json").string();
  write_file_atomically(summary_path, summary.dump());

  // Time loop; SIGINT / SIGTERM stop it with a checkpoint.
  solver::RunResult result;
  std::string failure;
  install_stop_handlers();
  const auto t_loop = clock_type::now();
  try {
    result = sim.run(output);
  } catch (const RuntimeFailure& e) {
    failure = e.what();
  }
  const double seconds_loop = seconds_since(t_loop);
  try {
    output.close();
  } catch (const std::runtime_error& e) {  // SU/SAC cannot be written: the run still reports
    if (failure.empty()) failure = e.what();
  }

  // output.remove_time_dispersion: NAME.tdc.csv from the complete seismograms (also at the
  // end of a resumed run, whose CSVs hold the whole run).
  std::optional<TimeDispersionOutput> undispersed;
  double seconds_undisperse = 0.0;
  if (failure.empty() && !result.interrupted && scene.remove_time_dispersion &&
      !scene.receivers.empty()) {
    const auto t_tdc = clock_type::now();
    std::vector<postproc::SeismogramInfo> infos;
    for (std::size_t r = 0; r < scene.receivers.size(); ++r)
      infos.push_back(seismogram_info(scene, disc, method, r, sample_every * ts.dt));
    try {
      undispersed = write_time_dispersion_removed((dir / "seismograms").string(), infos,
                                                  disc.sources, ts.dt, sample_every);
    } catch (const std::runtime_error& e) {
      failure = e.what();
    }
    seconds_undisperse = seconds_since(t_tdc);
  }

  const double total = seconds_since(t_total);
  const double steps = static_cast<double>(sim.steps_done() - first_step);
  const double rate = seconds_loop > 0 ? steps * n_points / seconds_loop : 0.0;
  postproc::Json wall = postproc::Json::object();
  wall["domain"] = disc.seconds_domain;
  std::string phases = strprintf("domain %.2f", disc.seconds_domain);
  for (const auto& [phase, seconds] : method.wall) {
    wall[phase] = seconds;
    std::string label = phase;
    for (char& c : label)
      if (c == '_') c = ' ';
    phases += strprintf(", %s %.2f", label.c_str(), seconds);
  }
  wall["time_loop"] = seconds_loop;
  wall["time_loop_output"] = result.seconds_observer;
  if (undispersed) wall["time_dispersion_removal"] = seconds_undisperse;
  wall["total"] = total;
  summary["wall_seconds"] = wall;
  summary["steps_done"] = sim.steps_done();
  summary["end_time"] = sim.time();
  summary["point_steps_per_second"] = rate;
  if (method.name == "hpm") summary["particle_steps_per_second"] = rate;
  const std::optional<double> updated = sim.updated_fraction();
  if (updated) {
    summary["active_region"] = postproc::Json::object();
    summary["active_region"]["updated_fraction"] = *updated;
  }
  summary["energy_drift"] = result.energy_balance_error;
  summary["max_energy"] = result.max_energy;
  summary["snapshots"] = output.snapshot_count();
  summary["run_warnings"] = output.warnings();
  if (undispersed) {
    postproc::Json tdc = postproc::Json::object();
    tdc["files"] = undispersed->files;
    tdc["band_hz"] = undispersed->band_hz;
    tdc["taper_start_hz"] = undispersed->taper_start_hz;
    tdc["clipped"] = undispersed->clipped;
    tdc["description"] = undispersed->description;
    tdc["file_pattern"] = "seismograms/NAME.tdc.csv";
    summary["time_dispersion_removed"] = tdc;
  }
  std::vector<std::string> finish_lines;
  if (method.finish) finish_lines = method.finish(summary);
  summary["checkpoints"] = output.checkpoint_summary();
  summary["status"] = !failure.empty() ? "failed" : result.interrupted ? "interrupted" : "completed";
  if (!failure.empty()) summary["error"] = failure;
  if (result.interrupted) {
    summary["signal"] = stop_signal() == SIGINT ? "SIGINT" : "SIGTERM";
    summary["checkpoint"] = "checkpoint/state.bin";
  }
  write_file_atomically(summary_path, summary.dump());
  // A completed run has nothing to resume; it keeps only its final state (final.bin, unless
  // checkpoint.keep_final = false) to be continued to a longer time. A failed run must not be
  // continued: its final state (if the end's energy check failed) goes.
  if (failure.empty() && !result.interrupted) {
    std::error_code ec;
    if (output.final_state_saved()) {
      for (const char* f : {"state.bin", "state.bin.tmp", "scene.toml"})
        fs::remove(fs::path(checkpoint_directory(dir.string())) / f, ec);
    } else {
      fs::remove_all(checkpoint_directory(dir.string()), ec);
    }
  } else if (!failure.empty()) {
    std::error_code ec;
    fs::remove(final_state_path(dir.string()), ec);
  }

  log.line(strprintf("timings (s)    %s, time loop %.2f (output %.2f), total %.2f", phases.c_str(),
                     seconds_loop, result.seconds_observer, total));
  log.line(strprintf("throughput     %.3g %s-steps/s (%zu steps x %zu %s)", rate,
                     method.points.substr(0, method.points.size() - 1).c_str(),
                     sim.steps_done() - first_step,
                     method.n_points, method.points.c_str()));
  if (updated)
    log.line(strprintf("active region  %.1f %% of the %s-steps computed (%s)", 100.0 * *updated,
                       method.points.substr(0, method.points.size() - 1).c_str(),
                       method.skip_note.c_str()));
  for (const auto& line : finish_lines) log.line(line);
  if (undispersed)
    log.line(strprintf("time dispersion removed from %zu seismograms (NAME.tdc.csv, %.2f s): %s",
                       undispersed->files, seconds_undisperse, undispersed->description.c_str()));
  if (result.interrupted) {
    const int sig = stop_signal();
    log.line(strprintf("INTERRUPTED    by %s at step %zu of %zu (t = %s s); outputs so far are in "
                       "%s; continue with: hpmseis run --resume %s",
                       sig == SIGINT ? "SIGINT" : "SIGTERM", sim.steps_done(), ts.n_steps,
                       num(sim.time()).c_str(), dir.string().c_str(),
                       fs::absolute(dir).lexically_normal().string().c_str()));
    return 128 + sig;
  }
  if (!failure.empty()) {
    log.line("FAILED         " + failure);
    log.line("outputs up to t = " + num(sim.time()) + " s are in " + dir.string());
    std::fprintf(stderr, "hpmseis: error: %s\n", failure.c_str());
    return 3;
  }
  if (std::isnan(result.energy_balance_error))
    log.line("energy         balance not checked: the C-PML's absorption is not counted (the "
             "blow-up guard checks H <= 2 (H0 + W_sources)); summary energy_drift = null");
  else
    log.line(strprintf("energy         balance error %.3g (max |H - H0 - W_sources + D_sponge| / max H)",
                       result.energy_balance_error));
  log.line("done           outputs in " + dir.string() + " (run.log, summary.json, energy.csv" +
           (scene.receivers.empty() ? std::string() : ", seismograms/") +
           (snapshot_every ? ", snapshots/" + method.series + ".pvd" : std::string()) + ")");
  return 0;
}

}  // namespace hpmseis::app
