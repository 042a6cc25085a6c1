#pragma once
// What `hpmseis run` needs from each method (hpm, fdm, fem): the set-up simulation, the
// banner lines and summary fields that describe its discretisation, and how its snapshots are
// named. run_command.cpp does the rest (outputs, time loop, timings) the same way for all.
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cli/pipeline.hpp"
#include "cli/scene.hpp"
#include "core/error.hpp"
#include "postproc/json.hpp"
#include "solver/common/simulation.hpp"

namespace hpmseis::app {

using clock_type = std::chrono::steady_clock;
inline double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

struct MethodSetup {
  std::string name;                ///< "hpm", "fdm", "fem" (seismogram headers, summary.json)
  std::string title;               ///< "HPM", "FDM", "FEM" (banner)
  std::shared_ptr<const void> model;  ///< the model the simulation refers to
  std::unique_ptr<solver::Simulation> sim;
  std::size_t n_points = 0;        ///< carriers of the wavefield: particles / grid or mesh nodes
  std::string points;              ///< "particles", "grid nodes", "mesh nodes"
  double spacing = 0.0;            ///< h of the method (m): points per wavelength, Courant number
  std::string spacing_key;         ///< scene key of h: "particles.spacing", "fdm.spacing", ...
  std::string series;              ///< snapshot series: snapshots/<series>.pvd
  std::vector<std::string> banner;    ///< method lines of run.log (after domain and boundary)
  std::vector<std::string> warnings;  ///< banner warnings (without the "warning" column)
  std::vector<std::string> receiver_notes;  ///< per receiver: how it is interpolated
  postproc::Json summary = postproc::Json::object();  ///< merged into summary.json
  std::vector<postproc::Json> receiver_fields, source_fields;  ///< per receiver / source
  std::vector<std::pair<std::string, double>> wall;  ///< set-up phases (s), in order
  double model_memory = 0.0;       ///< bytes held outside the simulation (model, particles)
  std::string skip_note;           ///< how the solver skips points at rest (run.log), if it does
  /// After the time loop (also after a failure): adds the method's run diagnostics to
  /// summary.json and returns lines for run.log (e.g. HPM's non-affine guard).
  std::function<std::vector<std::string>(postproc::Json& summary)> finish;
};

/// Builds the method's discretisation and simulation for the placed sources and receivers.
/// InputErrors for dt and duration name the scene keys time.dt / time.duration.
MethodSetup setup_hpm(const Scene& scene, Discretisation& disc);
MethodSetup setup_fdm(const Scene& scene, Discretisation& disc);
MethodSetup setup_fem(const Scene& scene, Discretisation& disc);

/// Runs make() and relocates its time-step errors ("dt = ...", "duration = ...") to the scene
/// keys time.dt and time.duration.
template <typename Make>
auto with_time_keys(const Scene& scene, Make&& make) -> decltype(make()) {
  try {
    return make();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    if (msg.rfind("dt = ", 0) == 0) throw InputError(scene.where("time.dt") + ": time.dt: " + msg);
    if (msg.rfind("duration = ", 0) == 0)
      throw InputError(scene.where("time.duration") + ": time.duration: " + msg);
    throw;
  }
}

/// The scene's time settings for a reference solver (FDM, FEM): Verlet where time.scheme is
/// "auto" (their only scheme); an explicit "fourth_order" is passed on for the solver to refuse.
inline solver::TimeSettings verlet_if_auto(const Scene& scene) {
  solver::TimeSettings t = scene.time;
  if (scene.time_scheme_auto) t.scheme = solver::TimeScheme::verlet;
  return t;
}

/// Banner text for source k at `position` (m): kind, size, position and wavelet; the solver's
/// coupling ("spread over 9 particles") is appended by the caller.
std::string describe_source(std::size_t k, const solver::PointSource& src, Vec2 position);

/// Banner line "  sponge ..." and warnings for a sponge on `n_total` points.
void describe_sponge(const solver::Sponge& sponge, std::size_t n_total, const std::string& points,
                     MethodSetup& setup);

}  // namespace hpmseis::app
