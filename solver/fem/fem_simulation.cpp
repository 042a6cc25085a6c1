#include "solver/fem/fem_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/fpu.hpp"
#include "core/reduce.hpp"

namespace hpmseis::solver::fem {
namespace {

/// Points up to this fraction of the shortest edge outside the mesh are projected onto it
/// (a receiver on a curved free surface lies off the chords of the mesh edges).
constexpr double kOutsideTolerance = 0.5;

}  // namespace

FemSimulation::FemSimulation(const FemModel& model, std::vector<PointSource> sources,
                             std::vector<Receiver> receivers, const TimeSettings& time,
                             Sponge sponge)
    : Simulation(time, std::move(receivers), "mesh"), model_(model), sources_(std::move(sources)),
      sponge_(std::move(sponge)) {
  flush_subnormals_to_zero();  // the calling thread (sources, receivers, serial parts)
  if (sponge_.node.size() != sponge_.gamma.size())
    throw InputError("sponge: node and gamma lists differ in length");
  for (std::size_t k = 0; k < sponge_.node.size(); ++k)
    if (sponge_.node[k] < 0 || static_cast<std::size_t>(sponge_.node[k]) >= model.n_nodes() ||
        !(sponge_.gamma[k] >= 0.0) || !std::isfinite(sponge_.gamma[k]))
      throw InputError("sponge: invalid node index or damping coefficient");
  if (!(time.duration > 0.0) || !std::isfinite(time.duration))
    throw InputError("duration = " + num(time.duration) + " s must be > 0");
  for (std::size_t s = 0; s < sources_.size(); ++s)
    source_coupling_.push_back(couple(sources_[s].position.x, sources_[s].position.y,
                                      strprintf("[[source]] %zu", s)));
  moment_.resize(sources_.size());
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    const NodeCoupling& c = source_coupling_[s];
    if (sources_[s].type != SourceType::moment) {
      source_weights_.push_back({c.nodes, c.weights, 4, c.grad_x, c.grad_y});
      continue;
    }
    moment_[s] = couple_moment(c, sources_[s].position.x, sources_[s].position.y);
    const MomentCoupling& m = moment_[s];
    source_weights_.push_back({m.nodes.data(), m.zero.data(), m.nodes.size(), m.grad_x.data(),
                               m.grad_y.data()});
  }
  for (const Receiver& r : receivers_)
    receiver_coupling_.push_back(couple(r.position.x, r.position.y, "receiver '" + r.name + "'"));

  if (time.scheme != TimeScheme::verlet)
    throw InputError("time.scheme = \"fourth_order\" is implemented for HPM only (this " + what_ +
                     " steps with Stormer-Verlet): remove time.scheme, or run with --method hpm");
  // Central differences with lumped M are stable for dt <= 2 / omega_max, and the element
  // bound omega_max_bound >= omega_max of the assembled M^-1 K.
  StabilityEstimate st;
  st.omega_max = model_.omega_max_bound;
  st.dt_limit = 2.0 / model_.omega_max_bound;
  st.method = "element eigenvalue bound (max over elements of M_e^-1 K_e)";
  info_ = choose_time_step(time, st, model_.vp_max, model_.min_edge, what_);
  sponge_factor_.resize(sponge_.gamma.size());
  for (std::size_t k = 0; k < sponge_.gamma.size(); ++k)
    sponge_factor_[k] = std::exp(-sponge_.gamma[k] * info_.dt);

  const std::size_t n = model_.n_nodes();
  ux_.assign(n, 0.0);
  uy_.assign(n, 0.0);
  vx_.assign(n, 0.0);
  vy_.assign(n, 0.0);
  ax_.assign(n, 0.0);
  ay_.assign(n, 0.0);
  if (!model_.assembled()) fe_.assign(8 * model_.n_elements(), 0.0);
  // At rest and unstrained: a^0 holds f^ext(0) / m.
  element_forces();
  gather_acceleration();
  apply_sources(0.0, false);
}

NodeCoupling FemSimulation::couple(double px, double py, const std::string& what) const {
  const double tolerance = kOutsideTolerance * model_.min_edge;
  ElementPoint p;
  if (!locate(model_, px, py, tolerance, p))
    throw InputError(strprintf(
        "%s at (%s, %s) m lies outside the mesh (nearest element %zu is %s m away; points up to "
        "%s m outside are moved onto the mesh edge): move it inside the domain",
        what.c_str(), num(px).c_str(), num(py).c_str(), p.element, num(p.distance).c_str(),
        num(tolerance).c_str()));
  NodeCoupling c;
  c.element = p.element;
  c.distance = p.distance;
  shape_functions(p.xi, p.eta, c.weights);
  shape_gradients(model_, p.element, p.xi, p.eta, c.grad_x, c.grad_y);
  for (std::size_t a = 0; a < 4; ++a)
    c.nodes[a] = static_cast<std::size_t>(model_.quads[4 * p.element + a]);
  return c;
}

FemSimulation::MomentCoupling FemSimulation::couple_moment(const NodeCoupling& c, double px,
                                                          double py) const {
  // grad N_a at the centre of element e puts the point moment at that centre (its force system's
  // second moments are those of a moment there), not at p. So blend the centre gradients of the
  // elements sharing a node with p's element, with weights phi_e that reproduce linear
  // functions: sum phi_e = 1, sum phi_e c_e = p (least squares with uniform weights, linear
  // basis); then the blended system is centred on p.
  std::set<std::size_t> patch;
  for (std::size_t a = 0; a < 4; ++a)
    for (std::int64_t k = model_.node_begin[c.nodes[a]]; k < model_.node_begin[c.nodes[a] + 1]; ++k)
      patch.insert(static_cast<std::size_t>(model_.node_slot[static_cast<std::size_t>(k)] / 4));
  std::vector<std::size_t> elems(patch.begin(), patch.end());
  std::vector<double> cx(elems.size()), cy(elems.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t q = 0; q < elems.size(); ++q) {
    double sx = 0.0, sy = 0.0;
    for (std::size_t a = 0; a < 4; ++a) {
      const auto k = static_cast<std::size_t>(model_.quads[4 * elems[q] + a]);
      sx += 0.25 * model_.x[k];
      sy += 0.25 * model_.y[k];
    }
    cx[q] = sx;  // the image of (xi, eta) = (0, 0): the mean of the corners
    cy[q] = sy;
    mx += sx / static_cast<double>(elems.size());
    my += sy / static_cast<double>(elems.size());
  }
  double cxx = 0.0, cxy = 0.0, cyy = 0.0;
  for (std::size_t q = 0; q < elems.size(); ++q) {
    cxx += (cx[q] - mx) * (cx[q] - mx);
    cxy += (cx[q] - mx) * (cy[q] - my);
    cyy += (cy[q] - my) * (cy[q] - my);
  }
  const double det = cxx * cyy - cxy * cxy;
  std::vector<double> phi(elems.size(), 0.0);
  if (elems.size() >= 3 && det > 1e-12 * (cxx + cyy) * (cxx + cyy)) {
    const double bx = (cyy * (px - mx) - cxy * (py - my)) / det;
    const double by = (-cxy * (px - mx) + cxx * (py - my)) / det;
    for (std::size_t q = 0; q < elems.size(); ++q)
      phi[q] = 1.0 / static_cast<double>(elems.size()) + (cx[q] - mx) * bx + (cy[q] - my) * by;
  } else {  // a lone element: its own gradients at p
    elems = {c.element};
    phi = {1.0};
  }
  std::map<std::size_t, std::pair<double, double>> grad;
  for (std::size_t q = 0; q < elems.size(); ++q) {
    double gx[4], gy[4];
    if (elems.size() == 1) {
      for (std::size_t a = 0; a < 4; ++a) {
        gx[a] = c.grad_x[a];
        gy[a] = c.grad_y[a];
      }
    } else {
      shape_gradients(model_, elems[q], 0.0, 0.0, gx, gy);
    }
    for (std::size_t a = 0; a < 4; ++a) {
      auto& g = grad[static_cast<std::size_t>(model_.quads[4 * elems[q] + a])];
      g.first += phi[q] * gx[a];
      g.second += phi[q] * gy[a];
    }
  }
  MomentCoupling m;
  for (const auto& [node, g] : grad) {  // by node index: deterministic
    m.nodes.push_back(node);
    m.grad_x.push_back(g.first);
    m.grad_y.push_back(g.second);
  }
  m.zero.assign(m.nodes.size(), 0.0);
  return m;
}

std::size_t FemSimulation::memory_bytes() const {
  return sizeof(double) * (6 * ux_.size() + fe_.size() + 2 * sponge_.gamma.size()) +
         sizeof(std::int32_t) * sponge_.node.size();
}

void FemSimulation::set_initial_velocity(const std::vector<double>& vx,
                                         const std::vector<double>& vy) {
  if (vx.size() != ux_.size() || vy.size() != ux_.size())
    throw InputError("initial velocity: one value per mesh node expected");
  std::fill(ux_.begin(), ux_.end(), 0.0);
  std::fill(uy_.begin(), uy_.end(), 0.0);
  vx_ = vx;
  vy_ = vy;
  step_ = 0;
  source_work_ = 0.0;
  sponge_loss_ = 0.0;
  element_forces();
  gather_acceleration();
  apply_sources(0.0, false);
}

namespace {

/// f_e = K_e u_e for element e.
inline void element_force(std::ptrdiff_t e, const std::int32_t* quads, const std::int32_t* which,
                          const double* mats, const double* ux, const double* uy, double* fe) {
  const std::int32_t* q = quads + 4 * e;
  double ue[8];
  for (int a = 0; a < 4; ++a) {
    ue[2 * a] = ux[q[a]];
    ue[2 * a + 1] = uy[q[a]];
  }
  // f = K u as a sum of columns (K_e is exactly symmetric: column j = row j), 8 lanes wide.
  const double* k = mats + 64 * static_cast<std::ptrdiff_t>(which[e]);
  double f[8];
#pragma omp simd
  for (int i = 0; i < 8; ++i) f[i] = k[i] * ue[0];
  for (int j = 1; j < 8; ++j) {
#pragma omp simd
    for (int i = 0; i < 8; ++i) f[i] += k[8 * j + i] * ue[j];
  }
  double* out = fe + 8 * e;
#pragma omp simd
  for (int i = 0; i < 8; ++i) out[i] = f[i];
}

/// The internal force at node i gathered in CSR (element) order, divided by the mass.
inline void node_acceleration(std::ptrdiff_t i, const std::int64_t* begin,
                              const std::int32_t* slot, const double* fe, const double* im,
                              double& a_x, double& a_y) {
  double fx = 0.0, fy = 0.0;
  for (std::int64_t k = begin[i]; k < begin[i + 1]; ++k) {
    const std::int64_t s = 2 * static_cast<std::int64_t>(slot[k]);
    fx += fe[s];
    fy += fe[s + 1];
  }
  a_x = -fx * im[i];
  a_y = -fy * im[i];
}

/// Pointers to the model's assembled K (symmetric block storage, see FemModel).
struct AssembledK {
  const std::int64_t* begin;
  const std::int32_t* col;
  const double* blk;
  const std::int64_t* lo_begin;
  const std::int32_t* lo_col;
  const std::int32_t* lo_ref;
  explicit AssembledK(const FemModel& m)
      : begin(m.k_begin.data()), col(m.k_col.data()), blk(m.k_block.data()),
        lo_begin(m.k_lower_begin.data()), lo_col(m.k_lower_col.data()),
        lo_ref(m.k_lower_ref.data()) {}
};

/// (K u)_i from the assembled row i, summed over j ascending: the blocks j < i as the
/// transposes of K_ji, then the stored blocks j >= i.
inline void node_force_assembled(std::ptrdiff_t i, const AssembledK& k, const double* ux,
                                 const double* uy, double& fx, double& fy) {
  double sx = 0.0, sy = 0.0;
  for (std::int64_t p = k.lo_begin[i]; p < k.lo_begin[i + 1]; ++p) {
    const double* b = k.blk + 4 * static_cast<std::int64_t>(k.lo_ref[p]);
    const double u = ux[k.lo_col[p]], v = uy[k.lo_col[p]];
    sx += b[0] * u + b[2] * v;
    sy += b[1] * u + b[3] * v;
  }
  for (std::int64_t p = k.begin[i]; p < k.begin[i + 1]; ++p) {
    const double* b = k.blk + 4 * p;
    const double u = ux[k.col[p]], v = uy[k.col[p]];
    sx += b[0] * u + b[1] * v;
    sy += b[2] * u + b[3] * v;
  }
  fx = sx;
  fy = sy;
}

}  // namespace

void FemSimulation::element_forces() {
  if (model_.assembled()) return;  // no element force buffer
  const auto ne = static_cast<std::ptrdiff_t>(model_.n_elements());
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for schedule(static)
    for (std::ptrdiff_t e = 0; e < ne; ++e)
      element_force(e, model_.quads.data(), model_.element_matrix.data(), model_.matrices.data(),
                    ux_.data(), uy_.data(), fe_.data());
  }
}

void FemSimulation::gather_acceleration() {
  const auto n = static_cast<std::ptrdiff_t>(model_.n_nodes());
  if (model_.assembled()) {
    const AssembledK kk(model_);
    const double* im = model_.inv_mass.data();
#pragma omp parallel
    {
      flush_subnormals_to_zero();
#pragma omp for schedule(static)
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        double fx, fy;
        node_force_assembled(i, kk, ux_.data(), uy_.data(), fx, fy);
        ax_[static_cast<std::size_t>(i)] = -fx * im[i];
        ay_[static_cast<std::size_t>(i)] = -fy * im[i];
      }
    }
    return;
  }
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      node_acceleration(i, model_.node_begin.data(), model_.node_slot.data(), fe_.data(),
                        model_.inv_mass.data(), ax_[static_cast<std::size_t>(i)],
                        ay_[static_cast<std::size_t>(i)]);
  }
}

void FemSimulation::internal_step(double dt) {
  const double half_dt = 0.5 * dt;
  const std::int32_t* quads = model_.quads.data();
  const std::int32_t* which = model_.element_matrix.data();
  const double* mats = model_.matrices.data();
  const std::int64_t* begin = model_.node_begin.data();
  const std::int32_t* slot = model_.node_slot.data();
  const double* im = model_.inv_mass.data();
  double* fe = fe_.data();
  double* ux = ux_.data();
  double* uy = uy_.data();
  double* vx = vx_.data();
  double* vy = vy_.data();
  double* ax = ax_.data();
  double* ay = ay_.data();
  const auto n = static_cast<std::ptrdiff_t>(model_.n_nodes());
  const auto ne = static_cast<std::ptrdiff_t>(model_.n_elements());
  const bool assembled = model_.assembled();
  // One parallel region of static loops (the implicit barriers order them): the opening half
  // kick and drift, then a^{n+1} = -(K u) / m with the closing half kick, either row by row from
  // the assembled K (meshes of distinct elements; no element force buffer) or element by
  // element into fe and gathered per node. Chunking the element passes so that forces are
  // gathered while still in cache was tried and was slower on 2 cores (barrier cost): at 1e6
  // elements 5.4e7 element-steps/s with 16384-element chunks, 1.1e8 with 131072, 1.3e8
  // unchunked (OMP_WAIT_POLICY=passive).
  const AssembledK kk(model_);
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for simd schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      vx[i] += half_dt * ax[i];
      vy[i] += half_dt * ay[i];
      ux[i] += dt * vx[i];
      uy[i] += dt * vy[i];
    }
    if (assembled) {
#pragma omp for schedule(static)
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        double fx, fy;
        node_force_assembled(i, kk, ux, uy, fx, fy);
        const double a_x = -fx * im[i], a_y = -fy * im[i];
        ax[i] = a_x;
        ay[i] = a_y;
        vx[i] += half_dt * a_x;
        vy[i] += half_dt * a_y;
      }
    } else {
#pragma omp for schedule(static)
      for (std::ptrdiff_t e = 0; e < ne; ++e) element_force(e, quads, which, mats, ux, uy, fe);
#pragma omp for schedule(static)
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        double a_x, a_y;
        node_acceleration(i, begin, slot, fe, im, a_x, a_y);
        ax[i] = a_x;
        ay[i] = a_y;
        vx[i] += half_dt * a_x;
        vy[i] += half_dt * a_y;
      }
    }
  }
}

void FemSimulation::apply_sources(double t, bool kick) {
  apply_point_sources(sources_, source_weights_, t, 0.5 * info_.dt, kick,
                      {vx_.data(), vy_.data(), ax_.data(), ay_.data(), model_.inv_mass.data()},
                      source_work_);
}

double FemSimulation::source_power(double t) const {
  return point_source_power(sources_, source_weights_, t, vx_.data(), vy_.data());
}

double FemSimulation::source_power_half(double t, double half_dt) const {
  double p = 0.0;
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    const PointSource& src = sources_[s];
    const NodeCoupling& c = source_coupling_[s];
    if (src.type == SourceType::moment) {
      for (std::size_t q = 0; q < source_weights_[s].n; ++q) {
        const std::size_t k = source_weights_[s].nodes[q];
        const Vec2 f = moment_nodal_force(src, source_weights_[s], q, t);
        p += f.x * (vx_[k] + half_dt * ax_[k]) + f.y * (vy_[k] + half_dt * ay_[k]);
      }
      continue;
    }
    if (src.type != SourceType::force) continue;
    double v_x = 0.0, v_y = 0.0;
    for (std::size_t q = 0; q < 4; ++q) {
      const std::size_t k = c.nodes[q];
      v_x += c.weights[q] * (vx_[k] + half_dt * ax_[k]);
      v_y += c.weights[q] * (vy_[k] + half_dt * ay_[k]);
    }
    p += src.amplitude * src.wavelet.value(t) * (src.direction.x * v_x + src.direction.y * v_y);
  }
  return p;
}

namespace {
/// The mesh's fingerprint: node positions, masses, connectivity and element matrices.
std::uint64_t mesh_fingerprint(const FemModel& m) {
  std::uint64_t h = fnv1a(m.x.data(), sizeof(double) * m.x.size());
  h = fnv1a(m.y.data(), sizeof(double) * m.y.size(), h);
  h = fnv1a(m.inv_mass.data(), sizeof(double) * m.inv_mass.size(), h);
  h = fnv1a(m.quads.data(), sizeof(std::int32_t) * m.quads.size(), h);
  h = fnv1a(m.element_matrix.data(), sizeof(std::int32_t) * m.element_matrix.size(), h);
  return fnv1a(m.matrices.data(), sizeof(double) * m.matrices.size(), h);  // the moduli
}
}  // namespace

void FemSimulation::save_solver_state(StateWriter& w) const {
  w.value("fem.mesh", mesh_fingerprint(model_));
  w.array("fem.ux", ux_);
  w.array("fem.uy", uy_);
  w.array("fem.vx", vx_);
  w.array("fem.vy", vy_);
  w.array("fem.ax", ax_);
  w.array("fem.ay", ay_);
  w.array("fem.element_forces", fe_);
  w.value("fem.source_work", source_work_);
  w.value("fem.sponge_loss", sponge_loss_);
}

void FemSimulation::load_solver_state(StateReader& r) {
  r.same("fem.mesh", mesh_fingerprint(model_), "the mesh (nodes, masses, elements or their moduli)");
  r.array("fem.ux", ux_);
  r.array("fem.uy", uy_);
  r.array("fem.vx", vx_);
  r.array("fem.vy", vy_);
  r.array("fem.ax", ax_);
  r.array("fem.ay", ay_);
  r.array("fem.element_forces", fe_);
  r.value("fem.source_work", source_work_);
  r.value("fem.sponge_loss", sponge_loss_);
}

void FemSimulation::step() {
  const double dt = info_.dt, half_dt = 0.5 * dt;
  // Work of the force sources, exactly as the kicks do it (as HPM): a kick changes v from v_b
  // to v_a with the share (dt/2) f_ext / m, which adds (dt/2) F . (v_src,b + v_src,a) / 2.
  // The fused pass applies both half kicks of the internal force, so v^{n+1/2} at the source
  // nodes is predicted beforehand.
  const double t_open = time();
  const double t = static_cast<double>(step_ + 1) * dt;  // time() after this step
  const double p_before = source_power(t_open);
  const double p_open = source_power_half(t_open, half_dt);
  const double p_half = source_power_half(t, half_dt);
  source_work_ += 0.5 * half_dt * (p_before + p_open);
  // Opening half kick, drift, a^{n+1} from the internal force and its closing half kick.
  internal_step(dt);
  ++step_;
  apply_sources(t, true);
  source_work_ += 0.5 * half_dt * (p_half + source_power(t));
  if (!sponge_.node.empty()) apply_sponge();
}

void FemSimulation::apply_sponge() {
  // v <- v exp(-gamma dt); the kinetic energy removed is m |v|^2 (1 - f^2) / 2 (as HPM).
  double* vx = vx_.data();
  double* vy = vy_.data();
  const double* im = model_.inv_mass.data();
  const std::int32_t* idx = sponge_.node.data();
  const double* f = sponge_factor_.data();
  sponge_loss_ += deterministic_sum(sponge_.node.size(), [&](std::size_t k) {
    const auto i = static_cast<std::size_t>(idx[k]);
    const double v2 = vx[i] * vx[i] + vy[i] * vy[i];
    vx[i] *= f[k];
    vy[i] *= f[k];
    return 0.5 * v2 * (1.0 - f[k] * f[k]) / im[i];
  });
}

EnergyRecord FemSimulation::energy() {
  EnergyRecord e;
  e.time = time();
  const double* vx = vx_.data();
  const double* vy = vy_.data();
  const double* im = model_.inv_mass.data();
  e.kinetic = deterministic_sum(ux_.size(), [&](std::size_t i) {
    return 0.5 * (vx[i] * vx[i] + vy[i] * vy[i]) / im[i];
  });
  const double* ux = ux_.data();
  const double* uy = uy_.data();
  if (model_.assembled()) {
    // 1/2 u^T K u = 1/2 sum_i u_i . (K u)_i with the assembled rows.
    const AssembledK kk(model_);
    e.elastic = 0.5 * deterministic_sum(ux_.size(), [&](std::size_t i) {
      double fx, fy;
      node_force_assembled(static_cast<std::ptrdiff_t>(i), kk, ux, uy, fx, fy);
      return ux[i] * fx + uy[i] * fy;
    });
    e.source_work = source_work_;
    e.sponge_loss = sponge_loss_;
    return e;
  }
  // 1/2 u^T K u = 1/2 sum_e u_e . f_e with the element forces of the current u.
  const double* fe = fe_.data();
  const std::int32_t* quads = model_.quads.data();
  e.elastic = 0.5 * deterministic_sum(model_.n_elements(), [&](std::size_t el) {
    double s = 0.0;
    for (std::size_t a = 0; a < 4; ++a) {
      const auto i = static_cast<std::size_t>(quads[4 * el + a]);
      s += ux[i] * fe[8 * el + 2 * a] + uy[i] * fe[8 * el + 2 * a + 1];
    }
    return s;
  });
  e.source_work = source_work_;
  e.sponge_loss = sponge_loss_;
  return e;
}

std::vector<ReceiverSample> FemSimulation::sample_receivers() const {
  std::vector<ReceiverSample> out;
  out.reserve(receiver_coupling_.size());
  for (std::size_t r = 0; r < receiver_coupling_.size(); ++r) {
    const NodeCoupling& c = receiver_coupling_[r];
    ReceiverSample s{c.interpolate(vx_.data()), c.interpolate(vy_.data()),
                     c.interpolate(ux_.data()), c.interpolate(uy_.data())};
    const unsigned q = receivers_[r].quantities;
    if (q & kReceiverAcceleration) {  // a^n = M^-1 f^n (internal and source forces)
      s.ax = c.interpolate(ax_.data());
      s.ay = c.interpolate(ay_.data());
    }
    if (q & (kReceiverStrain | kReceiverPressure)) {  // grad N_a of the containing element
      double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
      for (std::size_t a = 0; a < 4; ++a) {
        xx += c.grad_x[a] * ux_[c.nodes[a]];
        xy += c.grad_y[a] * ux_[c.nodes[a]];
        yx += c.grad_x[a] * uy_[c.nodes[a]];
        yy += c.grad_y[a] * uy_[c.nodes[a]];
      }
      set_strain(s, receivers_[r], xx, xy, yx, yy);
    }
    out.push_back(s);
  }
  return out;
}

FieldView FemSimulation::fields() const {
  FieldView f;
  f.layout = FieldView::Layout::quads;
  f.n = ux_.size();
  f.time = time();
  f.ref_x = model_.x.data();
  f.ref_y = model_.y.data();
  f.ux = ux_.data();
  f.uy = uy_.data();
  f.vx = vx_.data();
  f.vy = vy_.data();
  f.cells = model_.quads.data();
  f.n_cells = model_.n_elements();
  if (settings_.snapshot_div_curl) {
    velocity_div_curl();
    f.div = div_.data();
    f.curl = curl_.data();
  }
  return f;
}

void FemSimulation::velocity_div_curl() const {
  // Velocity gradient of each Q4 at its centre (xi = eta = 0, where dN_a/dxi = xi_a / 4 and
  // dN_a/deta = eta_a / 4), averaged at the nodes with the element areas as weights. Serial:
  // the same sums in the same order for any thread count.
  static constexpr double xi[4] = {-1, 1, 1, -1}, eta[4] = {-1, -1, 1, 1};
  const std::size_t n = vx_.size();
  div_.assign(n, 0.0);
  curl_.assign(n, 0.0);
  node_area_.assign(n, 0.0);
  for (std::size_t e = 0; e < model_.n_elements(); ++e) {
    const std::int32_t* nodes = &model_.quads[4 * e];
    double j11 = 0, j12 = 0, j21 = 0, j22 = 0, vx_xi = 0, vx_eta = 0, vy_xi = 0, vy_eta = 0;
    for (int a = 0; a < 4; ++a) {
      const auto k = static_cast<std::size_t>(nodes[a]);
      j11 += 0.25 * xi[a] * model_.x[k];
      j12 += 0.25 * xi[a] * model_.y[k];
      j21 += 0.25 * eta[a] * model_.x[k];
      j22 += 0.25 * eta[a] * model_.y[k];
      vx_xi += 0.25 * xi[a] * vx_[k];
      vx_eta += 0.25 * eta[a] * vx_[k];
      vy_xi += 0.25 * xi[a] * vy_[k];
      vy_eta += 0.25 * eta[a] * vy_[k];
    }
    // [d/dxi; d/deta] = J [d/dx; d/dy] with J = [j11 j12; j21 j22].
    const double det = j11 * j22 - j12 * j21, area = 4.0 * det;
    const double vx_x = (j22 * vx_xi - j12 * vx_eta) / det, vx_y = (j11 * vx_eta - j21 * vx_xi) / det;
    const double vy_x = (j22 * vy_xi - j12 * vy_eta) / det, vy_y = (j11 * vy_eta - j21 * vy_xi) / det;
    for (int a = 0; a < 4; ++a) {
      const auto k = static_cast<std::size_t>(nodes[a]);
      div_[k] += area * (vx_x + vy_y);
      curl_[k] += area * (vy_x - vx_y);
      node_area_[k] += area;
    }
  }
  for (std::size_t k = 0; k < n; ++k)
    if (node_area_[k] > 0) {
      div_[k] /= node_area_[k];
      curl_[k] /= node_area_[k];
    }
}

InstabilityLocation FemSimulation::locate_instability() const {
  InstabilityLocation loc = Simulation::locate_instability();
  if (loc.point >= 0 &&
      std::find(sponge_.node.begin(), sponge_.node.end(), static_cast<std::int32_t>(loc.point)) !=
          sponge_.node.end()) {
    loc.absorber = true;
    loc.where += ", inside the sponge";
    loc.advice = "It started inside the sponge: widen boundary.width (a gentler ramp)";
  }
  return loc;
}

}  // namespace hpmseis::solver::fem
