// `hpmseis run --method fem`: a gmsh quadrilateral mesh of the domain and the Q4 reference.
#include <cmath>
#include <memory>

#include "cli/method_setup.hpp"
#include "core/format.hpp"
#include "mesher/quad_mesh.hpp"
#include "solver/fem/fem_model.hpp"
#include "solver/fem/fem_simulation.hpp"

namespace hpmseis::app {
namespace {

// Mesh + model + fields: about 40 doubles per element on a structured mesh (measured ~300 B).
constexpr double kBytesPerElement = 400.0;

}  // namespace

MethodSetup setup_fem(const Scene& scene, Discretisation& disc) {
  if (scene.initial_wave)
    throw InputError(scene.where("initial_wave") + ": [initial_wave] is implemented for HPM; run "
                     "the scene with --method hpm");
  MethodSetup s;
  s.name = "fem";
  s.title = "FEM";
  s.points = "mesh nodes";
  s.spacing = scene.fem_element_size;
  s.spacing_key = "fem.element_size";
  s.series = "mesh";
  const geometry::Domain& d = disc.domain;
  check_source_resolution(scene, s.spacing, s.spacing_key, "elements");
  const double n_est = d.area() / (s.spacing * s.spacing);
  const double avail = available_memory_bytes();
  if (avail > 0.0 && n_est * kBytesPerElement > 0.9 * avail)
    throw InputError(strprintf(
        "%s: fem.element_size: %s m gives about %.3g elements, which need about %.1f GB of "
        "memory, but only %.1f GB are available; use a larger fem.element_size",
        scene.where("fem.element_size").c_str(), num(s.spacing).c_str(), n_est,
        n_est * kBytesPerElement / 1e9, avail / 1e9));

  auto t0 = clock_type::now();
  mesher::MeshOptions options;
  options.element_size = s.spacing;
  for (const auto& m : scene.materials) options.materials.push_back(m.name);
  options.gmsh_file = scene.gmsh_file;
  const mesher::QuadMesh mesh = mesher::mesh_domain(d, options);
  const mesher::MeshQuality quality = mesher::mesh_quality(mesh);
  // Points per wavelength from the longest edge (an unstructured mesh has edges up to ~1.7 h).
  s.spacing = std::max(s.spacing, quality.max_edge);
  s.wall.emplace_back("meshing", seconds_since(t0));

  t0 = clock_type::now();
  auto model = std::make_shared<const solver::fem::FemModel>(mesh, scene.materials);
  s.model = model;
  s.wall.emplace_back("element_matrices", seconds_since(t0));

  // Sources and receivers lie in the domain (place_points), but where the mesh edges are
  // chords of a curved surface a point on the surface can lie above the mesh: record it on the
  // nearest mesh edge, and say so when that is more than half an element away.
  auto onto_mesh = [&](Vec2& p, const std::string& what) {
    solver::fem::ElementPoint ep;
    solver::fem::locate(*model, p.x, p.y, INFINITY, ep);
    if (!(ep.distance > 0.0)) return;
    double n[4];
    solver::fem::shape_functions(ep.xi, ep.eta, n);
    Vec2 q{0.0, 0.0};
    for (int a = 0; a < 4; ++a) {
      const auto node = static_cast<std::size_t>(model->quads[4 * ep.element + static_cast<std::size_t>(a)]);
      q.x += n[a] * model->x[node];
      q.y += n[a] * model->y[node];
    }
    if (ep.distance > 0.5 * model->min_edge)
      s.warnings.push_back(strprintf(
          "%s at (%s, %s) m lies %s m outside the mesh (its edges are chords of the curved "
          "boundary); it is moved onto the mesh edge at (%s, %s) m. A smaller fem.element_size "
          "follows the boundary more closely",
          what.c_str(), num(p.x).c_str(), num(p.y).c_str(), num(ep.distance).c_str(),
          num(q.x).c_str(), num(q.y).c_str()));
    p = q;
  };
  for (std::size_t k = 0; k < disc.sources.size(); ++k)
    onto_mesh(disc.sources[k].position, strprintf("source %zu", k));
  for (auto& r : disc.receivers) onto_mesh(r.position, "receiver '" + r.name + "'");

  t0 = clock_type::now();
  const solver::SpongeProfile profile = sponge_profile(scene, d, s.spacing, s.spacing_key);
  const solver::Sponge sponge = sponge_on_points(profile, d, model->x, model->y);
  auto sim = with_time_keys(scene, [&] {
    return std::make_unique<solver::fem::FemSimulation>(*model, disc.sources, disc.receivers,
                                                        verlet_if_auto(scene), sponge);
  });
  s.wall.emplace_back("set_up", seconds_since(t0));
  s.n_points = model->n_nodes();
  s.model_memory = static_cast<double>(model->memory_bytes());

  std::vector<std::size_t> per_material(scene.materials.size(), 0);
  for (std::int32_t m : mesh.material) ++per_material[static_cast<std::size_t>(m)];
  s.banner.push_back(
      "  method       finite elements: bilinear Q4, 2 x 2 Gauss points, row-sum lumped mass, "
      "explicit central differences (kick-drift-kick), 2D plane strain");
  s.banner.push_back(strprintf(
      "  mesh         %zu elements, %zu nodes, %s; element size %s m (edges %s..%s m, angles "
      "%.1f..%.1f deg, max aspect %.2f); %zu distinct element matrices",
      mesh.n_elements(), mesh.n_nodes(), mesh.description.c_str(), num(s.spacing).c_str(),
      num(quality.min_edge).c_str(), num(quality.max_edge).c_str(), quality.min_angle,
      quality.max_angle, quality.max_aspect, model->matrices.size() / 64));
  if (std::fabs(quality.area - d.area()) > 1e-6 * d.area())
    s.banner.push_back(strprintf("  note         the mesh covers %.8g m^2 of the domain's %.8g m^2 "
                                 "(its edges are chords of the curved boundary)",
                                 quality.area, d.area()));
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    const auto& mt = scene.materials[m];
    s.banner.push_back(strprintf(
        "  material %zu   %s: %s, %zu elements", m, mt.name.c_str(), mt.describe().c_str(),
        per_material[m]));
  }
  for (std::size_t k = 0; k < scene.sources.size(); ++k) {
    const auto& src = scene.sources[k];
    s.banner.push_back(describe_source(k, src, disc.sources[k].position) +
                       strprintf("; on the 4 nodes of element %zu (%s)",
                                 sim->source_couplings()[k].element,
                                 src.type == solver::SourceType::moment
                                     ? "nodal forces M grad N_a"
                                     : "shape functions"));
  }
  describe_sponge(sim->sponge(), model->n_nodes(), "mesh nodes", s);
  if (!sim->sponge().node.empty()) {
    // The sponge damps whatever it covers: say so when that is a source or a receiver.
    std::vector<char> in(model->n_nodes(), 0);
    for (std::int32_t i : sim->sponge().node) in[static_cast<std::size_t>(i)] = 1;
    auto covered = [&](const solver::fem::NodeCoupling& c) {
      for (int a = 0; a < 4; ++a)
        if (c.weights[a] != 0.0 && in[c.nodes[a]]) return true;
      return false;
    };
    for (std::size_t k = 0; k < sim->source_couplings().size(); ++k)
      if (covered(sim->source_couplings()[k]))
        s.warnings.push_back(strprintf("source %zu lies inside the sponge: its waves are damped "
                                       "at birth; narrow boundary.width or move the source", k));
    for (std::size_t r = 0; r < sim->receiver_couplings().size(); ++r)
      if (covered(sim->receiver_couplings()[r]))
        s.warnings.push_back(strprintf("receiver '%s' lies inside the sponge: its seismogram is "
                                       "damped", disc.receivers[r].name.c_str()));
  }
  s.summary["n_mesh_nodes"] = model->n_nodes();
  s.summary["n_elements"] = model->n_elements();
  s.summary["fem"] = postproc::Json::object();
  s.summary["fem"]["element_size"] = s.spacing;
  s.summary["fem"]["mesh"] = mesh.description;
  s.summary["fem"]["min_edge"] = quality.min_edge;
  s.summary["fem"]["max_edge"] = quality.max_edge;
  s.summary["fem"]["min_angle_deg"] = quality.min_angle;
  s.summary["fem"]["distinct_element_matrices"] = model->matrices.size() / 64;
  for (std::size_t r = 0; r < scene.receivers.size(); ++r) {
    const auto& c = sim->receiver_couplings()[r];
    s.receiver_notes.push_back(strprintf(
        "interpolation: Q4 shape functions of element %zu%s", c.element,
        c.distance > 0 ? strprintf(" (receiver %s m outside the mesh, projected onto its edge)",
                                   num(c.distance).c_str()).c_str()
                       : ""));
    postproc::Json rj = postproc::Json::object();
    rj["element"] = c.element;
    s.receiver_fields.push_back(rj);
  }
  for (std::size_t k = 0; k < scene.sources.size(); ++k) {
    postproc::Json sj = postproc::Json::object();
    sj["element"] = sim->source_couplings()[k].element;
    s.source_fields.push_back(sj);
  }
  s.sim = std::move(sim);
  return s;
}

}  // namespace hpmseis::app
