#pragma once
// Verification runs through the scene parser and the set-up of `hpmseis run`: a scene text
// written to a scratch folder, discretised, set up for one method and run, with every
// receiver's velocity trace collected.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/method_setup.hpp"
#include "cli/scene.hpp"
#include "tests/support/temp_files.hpp"

namespace hpmseis::testing {

struct VelocityTrace {
  std::vector<double> t, vx, vy;  ///< s, m/s
};

class CollectTraces : public solver::Observer {
 public:
  void samples(double t, const std::vector<solver::ReceiverSample>& v) override {
    if (traces.empty()) traces.resize(v.size());
    for (std::size_t r = 0; r < v.size(); ++r) {
      traces[r].t.push_back(t);
      traces[r].vx.push_back(v[r].vx);
      traces[r].vy.push_back(v[r].vy);
    }
  }
  std::vector<VelocityTrace> traces;
};

/// Runs `scene_text` (saved as <scratch>/<name>/scene.toml, with --set style `sets`) with
/// method "hpm", "fdm" or "fem"; returns the receivers' traces and, if asked, the parsed scene.
inline std::vector<VelocityTrace> run_scene_text(const std::string& method, const std::string& name,
                                                 const std::string& scene_text,
                                                 app::Scene* parsed = nullptr,
                                                 const std::vector<std::string>& sets = {}) {
  const std::string path = write_temp_file(name + "_" + method, "scene.toml", scene_text);
  const app::Scene scene = app::load_scene(path, sets);
  app::Discretisation disc = app::place_points(scene);
  app::MethodSetup setup = method == "hpm"   ? app::setup_hpm(scene, disc)
                           : method == "fem" ? app::setup_fem(scene, disc)
                                             : app::setup_fdm(scene, disc);
  CollectTraces c;
  setup.sim->run(c);
  std::printf("%s %s: %zu %s, %zu steps\n", method.c_str(), name.c_str(), setup.n_points,
              setup.points.c_str(), setup.sim->time_step().n_steps);
  if (parsed) *parsed = scene;
  return c.traces;
}

}  // namespace hpmseis::testing
