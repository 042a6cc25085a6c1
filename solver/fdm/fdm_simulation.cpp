#include "solver/fdm/fdm_simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/fpu.hpp"

namespace hpmseis::solver::fdm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// 1D interpolation weights at the fractional node coordinate s on nodes 0..n-1: 4-point cubic
/// Lagrange (order 4) when nodes floor(s) - 1 .. floor(s) + 2 exist, else linear between the
/// two nearest nodes (which extrapolates linearly for s < 0 or s > n - 1).
int weights_1d(double s, int n, int order, int* k0, double w[4], double dw[4]) {
  // dw: d w / d s (per grid spacing), the derivative of the same Lagrange basis.
  const int k = static_cast<int>(std::floor(s));
  if (order == 4 && k - 1 >= 0 && k + 2 <= n - 1) {
    const double t = s - k;
    *k0 = k - 1;
    w[0] = -t * (t - 1.0) * (t - 2.0) / 6.0;
    w[1] = (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0;
    w[2] = -(t + 1.0) * t * (t - 2.0) / 2.0;
    w[3] = (t + 1.0) * t * (t - 1.0) / 6.0;
    dw[0] = -(3.0 * t * t - 6.0 * t + 2.0) / 6.0;
    dw[1] = (3.0 * t * t - 4.0 * t - 1.0) / 2.0;
    dw[2] = -(3.0 * t * t - 2.0 * t - 2.0) / 2.0;
    dw[3] = (3.0 * t * t - 1.0) / 6.0;
    return 4;
  }
  const int kl = std::clamp(k, 0, n - 2);
  const double t = s - kl;
  *k0 = kl;
  w[0] = 1.0 - t;
  w[1] = t;
  dw[0] = -1.0;
  dw[1] = 1.0;
  return 2;
}

}  // namespace

CpmlProfile CpmlProfile::for_layer(double width, double vp, double f0) {
  constexpr double kReflection = 1e-6;  // R of the quadratic profile at normal incidence
  return {width, 3.0 * vp * std::log(1.0 / kReflection) / (2.0 * width), M_PI * f0};
}

void FdmSimulation::Array2::resize(int nx_, int ny_) {
  nx = nx_;
  ny = ny_;
  stride = static_cast<std::size_t>(nx_ + 4);
  data.assign(stride * static_cast<std::size_t>(ny_ + 4), 0.0);
}

FdmSimulation::FdmSimulation(const FdmModel& model, std::vector<PointSource> sources,
                             std::vector<Receiver> receivers, const TimeSettings& time,
                             AbsorbingSides absorbing, SpongeProfile sponge, CpmlProfile cpml)
    : Simulation(time, std::move(receivers), "grid"), model_(model),
      sources_(std::move(sources)), absorbing_(absorbing), sponge_(sponge), cpml_(cpml) {
  if (!absorbing_.any()) cpml_ = {};
  if (cpml_.enabled() && (!(cpml_.d0 >= 0.0) || !(cpml_.alpha_max >= 0.0) ||
                          !std::isfinite(cpml_.width) || !std::isfinite(cpml_.d0)))
    throw InputError("FDM C-PML: width = " + num(cpml_.width) + " m, d0 = " + num(cpml_.d0) +
                     " 1/s: the layer needs a finite width and non-negative damping");
  flush_subnormals_to_zero();
  validate(model_);
  const Grid& g = model_.grid;
  nx_ = g.nx;
  ny_ = g.ny;
  h_ = g.h;
  if (absorbing_.any() && !cpml_.enabled() && (!(sponge_.width > 0.0) || !(sponge_.gamma_max >= 0.0) ||
                           !std::isfinite(sponge_.width) || !std::isfinite(sponge_.gamma_max)))
    throw InputError("FDM sponge: width = " + num(sponge_.width) + " m and gamma_max = " +
                     num(sponge_.gamma_max) +
                     " 1/s must be finite, the width > 0 and gamma_max >= 0");
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    PointSource& src = sources_[s];
    if (src.type != SourceType::moment) {
      source_coupling_.push_back(couple(src.position, strprintf("source %zu", s)));
      continue;
    }
    // A moment source becomes fixed nodal forces s(t) c_k: the coupling's weights are the
    // c_k (N per unit s), applied like a force of amplitude 1 along (1, 1).
    source_coupling_.push_back(couple_moment(src.position, src.moment, strprintf("source %zu", s)));
    src.type = SourceType::force;
    src.direction = {1.0, 1.0};
    src.amplitude = 1.0;
  }
  for (const Receiver& r : receivers_)
    receiver_coupling_.push_back(couple(r.position, "receiver '" + r.name + "'"));

  // Medium on the staggered grid.
  const int nxn = nx_ + 1;
  // The material at each normal node (x0 + i h, y0 + j h); with a gridded material, the local
  // values at every node (set-up only).
  bool gridded = false;
  for (const Material& m : model_.materials) gridded = gridded || m.grid;
  struct NodeMedium {
    double lambda, mu, rho, vp;  // Pa, Pa, kg/m^3, m/s
  };
  auto medium_of = [](const Material& m) { return NodeMedium{m.lambda(), m.mu(), m.rho, m.vp}; };
  std::vector<NodeMedium> node_medium;  // 32 bytes per node, only with a gridded material
  if (gridded) {
    node_medium.resize(static_cast<std::size_t>(nxn) * static_cast<std::size_t>(ny_ + 1));
    for (int j = 0; j <= ny_; ++j)
      for (int i = 0; i <= nx_; ++i) {
        const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(nxn) * static_cast<std::size_t>(j);
        node_medium[k] = medium_of(model_.materials[static_cast<std::size_t>(model_.material[k])].at(
            g.x0 + i * h_, g.y0 + j * h_));
      }
  }
  auto mat = [&](int i, int j) -> NodeMedium {
    const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(nxn) * static_cast<std::size_t>(j);
    return gridded ? node_medium[k] : medium_of(model_.materials[static_cast<std::size_t>(model_.material[k])]);
  };
  double vp_max = 0.0;
  lam_.resize(nx_ + 1, ny_ + 1);
  l2m_.resize(nx_ + 1, ny_ + 1);
  for (int j = 0; j <= ny_; ++j)
    for (int i = 0; i <= nx_; ++i) {
      const NodeMedium m = mat(i, j);
      lam_(i, j) = m.lambda;
      l2m_(i, j) = m.lambda + 2.0 * m.mu;
      vp_max = std::max(vp_max, m.vp);
    }
  mu_xy_.resize(nx_, ny_);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const double m[4] = {mat(i, j).mu, mat(i + 1, j).mu, mat(i, j + 1).mu,
                           mat(i + 1, j + 1).mu};
      const bool any_zero = m[0] == 0.0 || m[1] == 0.0 || m[2] == 0.0 || m[3] == 0.0;
      mu_xy_(i, j) =
          any_zero ? 0.0 : 4.0 / (1.0 / m[0] + 1.0 / m[1] + 1.0 / m[2] + 1.0 / m[3]);
    }
  bx_.resize(nx_, ny_ + 1);
  for (int j = 0; j <= ny_; ++j)
    for (int i = 0; i < nx_; ++i) bx_(i, j) = 2.0 / (mat(i, j).rho + mat(i + 1, j).rho);
  by_.resize(nx_ + 1, ny_);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i <= nx_; ++i) by_(i, j) = 2.0 / (mat(i, j).rho + mat(i, j + 1).rho);

  // Node masses (half on a boundary line), for sources, energies and the sponge.
  mvx_.resize(nx_, ny_ + 1);
  for (int j = 0; j <= ny_; ++j)
    for (int i = 0; i < nx_; ++i) mvx_(i, j) = mass_vx(i, j);
  mvy_.resize(nx_ + 1, ny_);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i <= nx_; ++i) mvy_(i, j) = mass_vy(i, j);

  if (time.scheme != TimeScheme::verlet)
    throw InputError("time.scheme = \"fourth_order\" is implemented for HPM only (this " + what_ +
                     " steps with Stormer-Verlet): remove time.scheme, or run with --method hpm");
  // Time step from the closed-form Courant limit.
  const double c = courant_limit(model_.order);
  StabilityEstimate est;
  est.dt_limit = c * h_ / vp_max;
  est.method = strprintf("Courant limit of the %s-order staggered grid (%.4f h / vp)",
                         model_.order == Order::fourth ? "4th" : "2nd", c);
  info_ = choose_time_step(time, est, vp_max, h_, what_);
  const double dt = info_.dt;

  // Sponge: gamma(min distance to an absorbing side) = max of an x and a y profile.
  auto factor = [&](double d) { return std::exp(-sponge_.gamma(d) * dt); };
  auto dist_x = [&](double x) {
    return std::min(absorbing_.left ? x - g.x0 : kInf, absorbing_.right ? g.xmax() - x : kInf);
  };
  auto dist_y = [&](double y) {
    return std::min(absorbing_.bottom ? y - g.y0 : kInf, absorbing_.top ? g.ymax() - y : kInf);
  };
  fx_vx_.assign(static_cast<std::size_t>(nx_), 1.0);
  fy_vx_.assign(static_cast<std::size_t>(ny_ + 1), 1.0);
  fx_vy_.assign(static_cast<std::size_t>(nx_ + 1), 1.0);
  fy_vy_.assign(static_cast<std::size_t>(ny_), 1.0);
  if (cpml_.enabled()) {
    // C-PML coefficients at distance `dist` from the nearest absorbing side (depth L - dist).
    auto coefficients = [&](double dist, double& a, double& b) {
      a = 0.0;
      b = 1.0;
      if (!(dist < cpml_.width)) return;
      const double depth = (cpml_.width - std::max(dist, 0.0)) / cpml_.width;
      const double d = cpml_.d0 * depth * depth;
      const double alpha = cpml_.alpha_max * (1.0 - depth);
      b = std::exp(-(d + alpha) * dt);
      a = d + alpha > 0.0 ? d * (b - 1.0) / (d + alpha) : 0.0;
    };
    auto fill = [&](int n, double offset, double origin, bool is_x, std::vector<double>& a,
                    std::vector<double>& b) {
      a.assign(static_cast<std::size_t>(n), 0.0);
      b.assign(static_cast<std::size_t>(n), 1.0);
      for (int k = 0; k < n; ++k) {
        const double pos = origin + (k + offset) * h_;
        coefficients(is_x ? dist_x(pos) : dist_y(pos), a[static_cast<std::size_t>(k)],
                     b[static_cast<std::size_t>(k)]);
      }
    };
    fill(nx_ + 1, 0.0, g.x0, true, pax_i_, pbx_i_);
    fill(nx_, 0.5, g.x0, true, pax_h_, pbx_h_);
    fill(ny_ + 1, 0.0, g.y0, false, pay_i_, pby_i_);
    fill(ny_, 0.5, g.y0, false, pay_h_, pby_h_);
    psi_vx_x_.resize(nx_ + 1, ny_ + 1);
    psi_vy_y_.resize(nx_ + 1, ny_ + 1);
    psi_vx_y_.resize(nx_, ny_);
    psi_vy_x_.resize(nx_, ny_);
    psi_sxx_x_.resize(nx_, ny_ + 1);
    psi_sxy_y_.resize(nx_, ny_ + 1);
    psi_sxy_x_.resize(nx_ + 1, ny_);
    psi_syy_y_.resize(nx_ + 1, ny_);
    for (int j = 0; j <= ny_; ++j)
      for (int i = 0; i < nx_; ++i)
        if (std::min(dist_x(g.x0 + (i + 0.5) * h_), dist_y(g.y0 + j * h_)) < cpml_.width) ++cpml_nodes_;
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i <= nx_; ++i)
        if (std::min(dist_x(g.x0 + i * h_), dist_y(g.y0 + (j + 0.5) * h_)) < cpml_.width) ++cpml_nodes_;
  } else if (absorbing_.any()) {
    for (int i = 0; i < nx_; ++i) fx_vx_[i] = factor(dist_x(g.x0 + (i + 0.5) * h_));
    for (int j = 0; j <= ny_; ++j) fy_vx_[j] = factor(dist_y(g.y0 + j * h_));
    for (int i = 0; i <= nx_; ++i) fx_vy_[i] = factor(dist_x(g.x0 + i * h_));
    for (int j = 0; j < ny_; ++j) fy_vy_[j] = factor(dist_y(g.y0 + (j + 0.5) * h_));
    for (int j = 0; j <= ny_; ++j)
      for (int i = 0; i < nx_; ++i)
        if (sponge_.gamma(std::min(dist_x(g.x0 + (i + 0.5) * h_), dist_y(g.y0 + j * h_))) > 0.0)
          ++sponge_nodes_;
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i <= nx_; ++i)
        if (sponge_.gamma(std::min(dist_x(g.x0 + i * h_), dist_y(g.y0 + (j + 0.5) * h_))) > 0.0)
          ++sponge_nodes_;
  }

  // Source entries per velocity grid, sorted by row.
  for (int comp = 0; comp < 2; ++comp) {
    GridSources& gs = comp == 0 ? src_x_ : src_y_;
    const Array2& b = comp == 0 ? bx_ : by_;
    const int rows = comp == 0 ? ny_ + 1 : ny_;
    for (std::size_t s = 0; s < sources_.size(); ++s) {
      const GridCoupling& gc = comp == 0 ? source_coupling_[s].vx : source_coupling_[s].vy;
      for (int k = 0; k < gc.n; ++k) {
        SourceEntry e;
        const std::size_t idx = gc.nodes[k];
        e.i = static_cast<int>(idx % b.stride) - 2;
        e.j = static_cast<int>(idx / b.stride) - 2;
        e.weight = gc.weights[k];
        e.inv_mass = 1.0 / (comp == 0 ? mass_vx(e.i, e.j) : mass_vy(e.i, e.j));
        e.source = s;
        gs.entries.push_back(e);
      }
    }
    std::stable_sort(gs.entries.begin(), gs.entries.end(),
                     [](const SourceEntry& a, const SourceEntry& b2) { return a.j < b2.j; });
    gs.row_begin.assign(static_cast<std::size_t>(rows + 1), 0);
    std::size_t k = 0;
    for (int j = 0; j <= rows; ++j) {
      while (k < gs.entries.size() && gs.entries[k].j < j) ++k;
      gs.row_begin[static_cast<std::size_t>(j)] = k;
    }
  }

  sxx_.resize(nx_ + 1, ny_ + 1);
  syy_.resize(nx_ + 1, ny_ + 1);
  sxy_.resize(nx_, ny_);
  vx_.resize(nx_, ny_ + 1);
  vy_.resize(nx_ + 1, ny_);
  vsx_.resize(nx_, ny_ + 1);
  vsy_.resize(nx_ + 1, ny_);
  rows_a_.assign(static_cast<std::size_t>(ny_ + 1), 0.0);
  rows_b_.assign(static_cast<std::size_t>(ny_ + 1), 0.0);
  rows_c_.assign(static_cast<std::size_t>(ny_ + 1), 0.0);
  rows_d_.assign(static_cast<std::size_t>(ny_ + 1), 0.0);
  ensure_thread_buffers();
  if (settings_.snapshot_every > 0) output_settings_changed();
  set_initial_velocity([](Vec2) { return Vec2{0.0, 0.0}; });
}

double FdmSimulation::mass_vx(int i, int j) const {
  const double edge = (j == 0 || j == ny_) ? 0.5 : 1.0;
  return edge * h_ * h_ / bx_(i, j);
}

double FdmSimulation::mass_vy(int i, int j) const {
  const double edge = (i == 0 || i == nx_) ? 0.5 : 1.0;
  return edge * h_ * h_ / by_(i, j);
}

FdmSimulation::Array2 FdmSimulation::index_layout(bool vx_grid) const {
  Array2 a;  // no data: only the padded shape, for index()
  a.nx = vx_grid ? nx_ : nx_ + 1;
  a.ny = vx_grid ? ny_ + 1 : ny_;
  a.stride = static_cast<std::size_t>(a.nx + 4);
  return a;
}

PointGridCoupling FdmSimulation::couple(Vec2 p, const std::string& name) const {
  const Grid& g = model_.grid;
  const double tol = 1e-9 * h_;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || p.x < g.x0 - tol || p.x > g.xmax() + tol ||
      p.y < g.y0 - tol || p.y > g.ymax() + tol)
    throw InputError(strprintf("%s at (%s, %s) lies outside the FDM grid [%s, %s] x [%s, %s]",
                               name.c_str(), num(p.x).c_str(), num(p.y).c_str(),
                               num(g.x0).c_str(), num(g.xmax()).c_str(), num(g.y0).c_str(),
                               num(g.ymax()).c_str()));
  const int order = model_.order == Order::fourth ? 4 : 2;
  auto grid_coupling = [&](double sx, double sy, int nxg, int nyg, const Array2& a) {
    int ix = 0, iy = 0;
    double wx[4], wy[4], dwx[4], dwy[4];
    const int cx = weights_1d(sx, nxg, order, &ix, wx, dwx);
    const int cy = weights_1d(sy, nyg, order, &iy, wy, dwy);
    GridCoupling c;
    for (int b = 0; b < cy; ++b)
      for (int a2 = 0; a2 < cx; ++a2) {
        c.nodes[c.n] = a.index(ix + a2, iy + b);
        c.weights[c.n] = wx[a2] * wy[b];
        c.grad_x[c.n] = dwx[a2] * wy[b] / h_;
        c.grad_y[c.n] = wx[a2] * dwy[b] / h_;
        ++c.n;
      }
    return c;
  };
  PointGridCoupling pc;
  const double sx = (p.x - g.x0) / h_, sy = (p.y - g.y0) / h_;
  // The arrays are not allocated yet; the index only needs the padded stride.
  const Array2 ax = index_layout(true), ay = index_layout(false);
  pc.vx = grid_coupling(sx - 0.5, sy, nx_, ny_ + 1, ax);
  pc.vy = grid_coupling(sx, sy - 0.5, nx_ + 1, ny_, ay);
  return pc;
}

PointGridCoupling FdmSimulation::couple_moment(Vec2 p, const MomentTensor& m,
                                               const std::string& name) const {
  // The stress glut: sigma -> sigma - M s(t) delta_h(x - p), with delta_h the bilinear spread
  // onto the normal-stress nodes (Mxx, Myy) and the shear nodes (Mxy), divided by h^2. The
  // velocity update's divergence (2nd-order differences) turns it into the nodal forces
  //   f_vx(i, j) = -(1/h) [Mxx (w_n(i+1, j) - w_n(i, j)) + Mxy (w_s(i, j) - w_s(i, j-1))],
  //   f_vy(i, j) = -(1/h) [Mxy (w_s(i, j) - w_s(i-1, j)) + Myy (w_n(i, j+1) - w_n(i, j))]:
  // no resultant, first moment M, centred on p (both spreads are centred on it).
  const Grid& g = model_.grid;
  if (!(p.x >= g.x0 + 2.0 * h_ && p.x <= g.xmax() - 2.0 * h_ && p.y >= g.y0 + 2.0 * h_ &&
        p.y <= g.ymax() - 2.0 * h_))
    throw InputError(strprintf("%s: a moment source at (%s, %s) m must lie at least 2 grid "
                               "spacings (%s m) inside the FDM grid; move it inward or use "
                               "--method hpm or fem",
                               name.c_str(), num(p.x).c_str(), num(p.y).c_str(),
                               num(2.0 * h_).c_str()));
  std::map<std::pair<int, int>, double> fx, fy;  // (i, j) of vx / vy nodes -> c (N)
  auto spread = [&](double sx, double sy, auto&& add) {
    const int i0 = static_cast<int>(std::floor(sx)), j0 = static_cast<int>(std::floor(sy));
    const double a = sx - i0, b = sy - j0;
    add(i0, j0, (1 - a) * (1 - b));
    add(i0 + 1, j0, a * (1 - b));
    add(i0, j0 + 1, (1 - a) * b);
    add(i0 + 1, j0 + 1, a * b);
  };
  const double sx = (p.x - g.x0) / h_, sy = (p.y - g.y0) / h_, inv_h = 1.0 / h_;
  spread(sx, sy, [&](int i, int j, double w) {  // normal node (i, j)
    fx[{i - 1, j}] -= inv_h * m.xx * w;
    fx[{i, j}] += inv_h * m.xx * w;
    fy[{i, j - 1}] -= inv_h * m.yy * w;
    fy[{i, j}] += inv_h * m.yy * w;
  });
  spread(sx - 0.5, sy - 0.5, [&](int i, int j, double w) {  // shear node (i + 1/2, j + 1/2)
    fx[{i, j}] -= inv_h * m.xy * w;
    fx[{i, j + 1}] += inv_h * m.xy * w;
    fy[{i, j}] -= inv_h * m.xy * w;
    fy[{i + 1, j}] += inv_h * m.xy * w;
  });
  const Array2 ax = index_layout(true), ay = index_layout(false);
  PointGridCoupling pc;
  for (const auto& [ij, c] : fx) {
    pc.vx.nodes[pc.vx.n] = ax.index(ij.first, ij.second);
    pc.vx.weights[pc.vx.n++] = c;
  }
  for (const auto& [ij, c] : fy) {
    pc.vy.nodes[pc.vy.n] = ay.index(ij.first, ij.second);
    pc.vy.weights[pc.vy.n++] = c;
  }
  return pc;
}

void FdmSimulation::ensure_thread_buffers() {
  const auto n = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
  if (thread_acc_.size() >= n) return;
  thread_acc_.resize(n);
  thread_inject_.resize(n);
  for (std::size_t t = 0; t < n; ++t) {
    thread_acc_[t].assign(static_cast<std::size_t>(nx_ + 1), 0.0);
    thread_inject_[t].assign(static_cast<std::size_t>(nx_ + 1), 0.0);
  }
}

void FdmSimulation::output_settings_changed() {
  track_u_ = settings_.snapshot_every > 0 && settings_.snapshot_displacement;
  if (settings_.snapshot_every == 0) {
    view_vx_ = {};
    view_vy_ = {};
    view_div_ = {};
    view_curl_ = {};
  }
  if (track_u_) {
    if (ux_.data.empty()) {
      ux_.resize(nx_, ny_ + 1);
      uy_.resize(nx_ + 1, ny_);
    }
  } else {
    ux_ = Array2{};
    uy_ = Array2{};
    view_ux_ = {};
    view_uy_ = {};
  }
}

std::size_t FdmSimulation::sponge_nodes() const { return sponge_nodes_; }

void FdmSimulation::set_source_values(double t) {
  for (int comp = 0; comp < 2; ++comp) {
    GridSources& gs = comp == 0 ? src_x_ : src_y_;
    for (SourceEntry& e : gs.entries) {
      const PointSource& src = sources_[e.source];
      const double amp = src.amplitude * src.wavelet.value(t);
      const double d = comp == 0 ? src.direction.x : src.direction.y;
      if (src.type == SourceType::force) {
        e.acc = e.weight * amp * d * e.inv_mass;
        e.inject = 0.0;
      } else {
        e.acc = 0.0;
        e.inject = e.weight * amp * d;
      }
    }
  }
}

double FdmSimulation::source_power(double t, const double* vx, const double* vy) const {
  double p = 0.0;
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    const PointSource& src = sources_[s];
    if (src.type != SourceType::force) continue;
    const PointGridCoupling& c = source_coupling_[s];
    const double amp = src.amplitude * src.wavelet.value(t);
    p += amp * (src.direction.x * c.vx.interpolate(vx) + src.direction.y * c.vy.interpolate(vy));
  }
  return p;
}

void FdmSimulation::set_initial_velocity(const std::function<Vec2(Vec2)>& v) {
  const Grid& g = model_.grid;
  for (Array2* a : {&sxx_, &syy_, &sxy_, &vx_, &vy_, &vsx_, &vsy_, &ux_, &uy_, &psi_vx_x_,
                    &psi_vy_y_, &psi_vx_y_, &psi_vy_x_, &psi_sxx_x_, &psi_sxy_y_, &psi_sxy_x_,
                    &psi_syy_y_})
    std::fill(a->data.begin(), a->data.end(), 0.0);
  for (int j = 0; j <= ny_; ++j)
    for (int i = 0; i < nx_; ++i) vx_(i, j) = v({g.x0 + (i + 0.5) * h_, g.y0 + j * h_}).x;
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i <= nx_; ++i) vy_(i, j) = v({g.x0 + i * h_, g.y0 + (j + 0.5) * h_}).y;
  step_ = 0;
  source_work_ = 0.0;
  sponge_loss_ = 0.0;
  rec_ux_.assign(receiver_coupling_.size(), {});
  rec_uy_.assign(receiver_coupling_.size(), {});
  for (std::size_t r = 0; r < receiver_coupling_.size(); ++r) {
    rec_ux_[r].assign(static_cast<std::size_t>(receiver_coupling_[r].vx.n), 0.0);
    rec_uy_[r].assign(static_cast<std::size_t>(receiver_coupling_[r].vy.n), 0.0);
  }
  // Opening half kick v^{1/2} = v^0 + (dt/2) a^0: at rest the stresses vanish, a^0 = f(0) / m.
  const double half_dt = 0.5 * info_.dt;
  set_source_values(0.0);
  for (const SourceEntry& e : src_x_.entries) vx_(e.i, e.j) += half_dt * e.acc;
  for (const SourceEntry& e : src_y_.entries) vy_(e.i, e.j) += half_dt * e.acc;
  fill_velocity_ghosts();
  sync_step_ = static_cast<std::size_t>(-1);
  double p0 = 0.0;
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    const PointSource& src = sources_[s];
    if (src.type != SourceType::force) continue;
    p0 += src.amplitude * src.wavelet.value(0.0) *
          (src.direction.x * interpolate_synchronised(true, source_coupling_[s].vx) +
           src.direction.y * interpolate_synchronised(false, source_coupling_[s].vy));
  }
  pending_open_work_ = 0.5 * half_dt * (p0 + source_power(0.0, vx_.data.data(), vy_.data.data()));
}

void FdmSimulation::fill_velocity_ghosts() {
  // Quadratic extrapolation: with these ghosts the O4 stencil next to a boundary equals O2.
  Array2& vx = vx_;
  Array2& vy = vy_;
  const int nx = nx_, ny = ny_;
  for (int j = 0; j <= ny; ++j) {
    vx(-1, j) = 3.0 * vx(0, j) - 3.0 * vx(1, j) + vx(2, j);
    vx(nx, j) = 3.0 * vx(nx - 1, j) - 3.0 * vx(nx - 2, j) + vx(nx - 3, j);
  }
  for (int i = 0; i < nx; ++i) {
    vx(i, -1) = 3.0 * vx(i, 0) - 3.0 * vx(i, 1) + vx(i, 2);
    vx(i, ny + 1) = 3.0 * vx(i, ny) - 3.0 * vx(i, ny - 1) + vx(i, ny - 2);
  }
  for (int j = 0; j < ny; ++j) {
    vy(-1, j) = 3.0 * vy(0, j) - 3.0 * vy(1, j) + vy(2, j);
    vy(nx + 1, j) = 3.0 * vy(nx, j) - 3.0 * vy(nx - 1, j) + vy(nx - 2, j);
  }
  for (int i = 0; i <= nx; ++i) {
    vy(i, -1) = 3.0 * vy(i, 0) - 3.0 * vy(i, 1) + vy(i, 2);
    vy(i, ny) = 3.0 * vy(i, ny - 1) - 3.0 * vy(i, ny - 2) + vy(i, ny - 3);
  }
}

void FdmSimulation::fill_stress_images() {
  // Stresses are odd across the boundary lines (the normal stress on them is zero).
  const int nx = nx_, ny = ny_;
  for (int j = 0; j <= ny; ++j) {
    sxx_(-1, j) = -sxx_(1, j);
    sxx_(nx + 1, j) = -sxx_(nx - 1, j);
  }
  for (int i = 0; i <= nx; ++i) {
    syy_(i, -1) = -syy_(i, 1);
    syy_(i, ny + 1) = -syy_(i, ny - 1);
  }
  for (int i = 0; i < nx; ++i) {
    sxy_(i, -1) = -sxy_(i, 0);
    sxy_(i, -2) = -sxy_(i, 1);
    sxy_(i, ny) = -sxy_(i, ny - 1);
    sxy_(i, ny + 1) = -sxy_(i, ny - 2);
  }
  for (int j = 0; j < ny; ++j) {
    sxy_(-1, j) = -sxy_(0, j);
    sxy_(-2, j) = -sxy_(1, j);
    sxy_(nx, j) = -sxy_(nx - 1, j);
    sxy_(nx + 1, j) = -sxy_(nx - 2, j);
  }
}

template <int O, bool kPml>
void FdmSimulation::update_stress() {
  constexpr double c1 = O == 4 ? 9.0 / 8.0 : 1.0;
  constexpr double c2 = O == 4 ? -1.0 / 24.0 : 0.0;
  const double k = info_.dt / h_;
  const int nx = nx_, ny = ny_;
  // C-PML: a derivative D becomes D + psi with psi <- b psi + a D (a = 0, b = 1 outside).
  auto pml = [](double& psi, double a, double b, double d) {
    psi = b * psi + a * d;
    return d + psi;
  };
#pragma omp for schedule(static) nowait
  for (int j = 0; j <= ny; ++j) {
    double* sxx = sxx_.row(j);
    double* syy = syy_.row(j);
    const double* lam = lam_.row(j);
    const double* l2m = l2m_.row(j);
    const double* vx = vx_.row(j);
    double* px = kPml ? psi_vx_x_.row(j) : nullptr;
    double* py = kPml ? psi_vy_y_.row(j) : nullptr;
    const double ay = kPml ? pay_i_[static_cast<std::size_t>(j)] : 0.0;
    const double by = kPml ? pby_i_[static_cast<std::size_t>(j)] : 1.0;
    if (j == 0 || j == ny) {
      // Boundary line: syy = 0, sxx' = (lambda + 2 mu - lambda^2 / (lambda + 2 mu)) dvx/dx.
      for (int i = 1; i < nx; ++i) {
        double dvx = c1 * (vx[i] - vx[i - 1]) + c2 * (vx[i + 1] - vx[i - 2]);
        if constexpr (kPml) dvx = pml(px[i], pax_i_[static_cast<std::size_t>(i)], pbx_i_[static_cast<std::size_t>(i)], dvx);
        sxx[i] += k * (l2m[i] - lam[i] * lam[i] / l2m[i]) * dvx;
      }
      continue;
    }
    const double* vy0 = vy_.row(j);
    const double* vym1 = vy_.row(j - 1);
    const double* vyp1 = vy_.row(j + 1);
    const double* vym2 = vy_.row(j - 2);
    for (int i : {0, nx}) {
      double dvy = c1 * (vy0[i] - vym1[i]) + c2 * (vyp1[i] - vym2[i]);
      if constexpr (kPml) dvy = pml(py[i], ay, by, dvy);
      syy[i] += k * (l2m[i] - lam[i] * lam[i] / l2m[i]) * dvy;
    }
    if constexpr (kPml) {
      const double* ax = pax_i_.data();
      const double* bx = pbx_i_.data();
      for (int i = 1; i < nx; ++i) {
        const double dvx = pml(px[i], ax[i], bx[i], c1 * (vx[i] - vx[i - 1]) + c2 * (vx[i + 1] - vx[i - 2]));
        const double dvy = pml(py[i], ay, by, c1 * (vy0[i] - vym1[i]) + c2 * (vyp1[i] - vym2[i]));
        sxx[i] += k * (l2m[i] * dvx + lam[i] * dvy);
        syy[i] += k * (lam[i] * dvx + l2m[i] * dvy);
      }
    } else {
#pragma omp simd
      for (int i = 1; i < nx; ++i) {
        const double dvx = c1 * (vx[i] - vx[i - 1]) + c2 * (vx[i + 1] - vx[i - 2]);
        const double dvy = c1 * (vy0[i] - vym1[i]) + c2 * (vyp1[i] - vym2[i]);
        sxx[i] += k * (l2m[i] * dvx + lam[i] * dvy);
        syy[i] += k * (lam[i] * dvx + l2m[i] * dvy);
      }
    }
  }
#pragma omp for schedule(static)
  for (int j = 0; j < ny; ++j) {
    double* sxy = sxy_.row(j);
    const double* mu = mu_xy_.row(j);
    const double* vx0 = vx_.row(j);
    const double* vxp1 = vx_.row(j + 1);
    const double* vxp2 = vx_.row(j + 2);
    const double* vxm1 = vx_.row(j - 1);
    const double* vy = vy_.row(j);
    if constexpr (kPml) {
      double* py = psi_vx_y_.row(j);
      double* px = psi_vy_x_.row(j);
      const double ay = pay_h_[static_cast<std::size_t>(j)], by = pby_h_[static_cast<std::size_t>(j)];
      const double* ax = pax_h_.data();
      const double* bx = pbx_h_.data();
      for (int i = 0; i < nx; ++i) {
        const double dvx = pml(py[i], ay, by, c1 * (vxp1[i] - vx0[i]) + c2 * (vxp2[i] - vxm1[i]));
        const double dvy = pml(px[i], ax[i], bx[i], c1 * (vy[i + 1] - vy[i]) + c2 * (vy[i + 2] - vy[i - 1]));
        sxy[i] += k * mu[i] * (dvx + dvy);
      }
    } else {
#pragma omp simd
      for (int i = 0; i < nx; ++i) {
        const double dvx = c1 * (vxp1[i] - vx0[i]) + c2 * (vxp2[i] - vxm1[i]);
        const double dvy = c1 * (vy[i + 1] - vy[i]) + c2 * (vy[i + 2] - vy[i - 1]);
        sxy[i] += k * mu[i] * (dvx + dvy);
      }
    }
  }
}

namespace {

/// The closing half kick, sponge and opening half kick of one row of velocity nodes:
/// pre = v + (dt/2) a (+ injected), v_sync = f pre, v = v_sync + (dt/2) a.
/// Returns the sponge loss; adds the injection work to *work.
template <bool kSponge, bool kInject>
double finish_row(int n, double half_dt, const double* acc, const double* inject,
                  const double* fx, double fy, const double* mass, double* v, double* work) {
  double loss = 0.0;
  for (int i = 0; i < n; ++i) {
    double pre = v[i] + half_dt * acc[i];
    if constexpr (kInject) {
      const double dv = inject[i];
      if (dv != 0.0) {
        *work += mass[i] * (pre * dv + 0.5 * dv * dv);
        pre += dv;
      }
    }
    if constexpr (kSponge) {
      const double f = std::min(fx[i], fy);
      if (f < 1.0) {
        loss += 0.5 * mass[i] * pre * pre * (1.0 - f * f);
        pre *= f;
      }
    }
    v[i] = pre + half_dt * acc[i];
  }
  return loss;
}

}  // namespace

template <int O>
void FdmSimulation::update_velocity(double* loss_x, double* loss_y, double* work_x,
                                    double* work_y) {
  const double half_dt = 0.5 * info_.dt;
  const int nx = nx_, ny = ny_;
  const int tid = omp_get_thread_num();
  double* acc = thread_acc_[static_cast<std::size_t>(tid)].data();
  double* inj = thread_inject_[static_cast<std::size_t>(tid)].data();
  const bool x_sponge = (absorbing_.left || absorbing_.right) && !cpml_.enabled();

  auto finish = [&](int n, const GridSources& gs, int j, const double* fx, double fy,
                    const double* m, double* v, double* loss, double* work) {
    bool inject = false;
    const std::size_t e0 = gs.row_begin[static_cast<std::size_t>(j)];
    const std::size_t e1 = gs.row_begin[static_cast<std::size_t>(j) + 1];
    for (std::size_t e = e0; e < e1; ++e) {
      acc[gs.entries[e].i] += gs.entries[e].acc;
      if (gs.entries[e].inject != 0.0) inject = true;
    }
    double w = 0.0;
    const bool sponge = x_sponge || fy < 1.0;
    if (inject) {
      std::fill(inj, inj + n, 0.0);
      for (std::size_t e = e0; e < e1; ++e) inj[gs.entries[e].i] += gs.entries[e].inject;
      *loss = finish_row<true, true>(n, half_dt, acc, inj, fx, fy, m, v, &w);
    } else if (sponge) {
      *loss = finish_row<true, false>(n, half_dt, acc, inj, fx, fy, m, v, &w);
    } else {
      *loss = finish_row<false, false>(n, half_dt, acc, inj, fx, fy, m, v, &w);
    }
    *work = w;
  };

#pragma omp for schedule(static) nowait
  for (int j = 0; j <= ny; ++j) {
    accel_rows<O>(true, j, acc, true);
    finish(nx, src_x_, j, fx_vx_.data(), fy_vx_[static_cast<std::size_t>(j)], mvx_.row(j),
           vx_.row(j), &loss_x[j], &work_x[j]);
  }
#pragma omp for schedule(static)
  for (int j = 0; j < ny; ++j) {
    accel_rows<O>(false, j, acc, true);
    finish(nx + 1, src_y_, j, fx_vy_.data(), fy_vy_[static_cast<std::size_t>(j)], mvy_.row(j),
           vy_.row(j), &loss_y[j], &work_y[j]);
  }
}

template <int O, FdmSimulation::Pml P>
void FdmSimulation::accel_row_vx(int j, double* acc) const {
  constexpr double c1 = O == 4 ? 9.0 / 8.0 : 1.0;
  constexpr double c2 = O == 4 ? -1.0 / 24.0 : 0.0;
  const double inv_h = 1.0 / h_;
  const double* sxx = sxx_.row(j);
  const double* s0 = sxy_.row(j);
  const double* sm1 = sxy_.row(j - 1);
  const double* sp1 = sxy_.row(j + 1);
  const double* sm2 = sxy_.row(j - 2);
  const double* b = bx_.row(j);
  const int nx = nx_;
  if constexpr (P == Pml::none) {
#pragma omp simd
    for (int i = 0; i < nx; ++i) {
      const double div = c1 * (sxx[i + 1] - sxx[i]) + c2 * (sxx[i + 2] - sxx[i - 1]) +
                         c1 * (s0[i] - sm1[i]) + c2 * (sp1[i] - sm2[i]);
      acc[i] = b[i] * inv_h * div;
    }
  } else {
    // vx nodes: x half-integer, y integer.
    double* px = psi_sxx_x_.row(j);
    double* py = psi_sxy_y_.row(j);
    const double ay = pay_i_[static_cast<std::size_t>(j)], by = pby_i_[static_cast<std::size_t>(j)];
    for (int i = 0; i < nx; ++i) {
      const double dx = c1 * (sxx[i + 1] - sxx[i]) + c2 * (sxx[i + 2] - sxx[i - 1]);
      const double dy = c1 * (s0[i] - sm1[i]) + c2 * (sp1[i] - sm2[i]);
      if constexpr (P == Pml::update) {
        px[i] = pbx_h_[static_cast<std::size_t>(i)] * px[i] + pax_h_[static_cast<std::size_t>(i)] * dx;
        py[i] = by * py[i] + ay * dy;
      }
      acc[i] = b[i] * inv_h * (dx + px[i] + dy + py[i]);
    }
  }
}

template <int O, FdmSimulation::Pml P>
void FdmSimulation::accel_row_vy(int j, double* acc) const {
  constexpr double c1 = O == 4 ? 9.0 / 8.0 : 1.0;
  constexpr double c2 = O == 4 ? -1.0 / 24.0 : 0.0;
  const double inv_h = 1.0 / h_;
  const double* sxy = sxy_.row(j);
  const double* s0 = syy_.row(j);
  const double* sp1 = syy_.row(j + 1);
  const double* sp2 = syy_.row(j + 2);
  const double* sm1 = syy_.row(j - 1);
  const double* b = by_.row(j);
  const int nx = nx_;
  if constexpr (P == Pml::none) {
#pragma omp simd
    for (int i = 0; i <= nx; ++i) {
      const double div = c1 * (sxy[i] - sxy[i - 1]) + c2 * (sxy[i + 1] - sxy[i - 2]) +
                         c1 * (sp1[i] - s0[i]) + c2 * (sp2[i] - sm1[i]);
      acc[i] = b[i] * inv_h * div;
    }
  } else {
    // vy nodes: x integer, y half-integer.
    double* px = psi_sxy_x_.row(j);
    double* py = psi_syy_y_.row(j);
    const double ay = pay_h_[static_cast<std::size_t>(j)], by = pby_h_[static_cast<std::size_t>(j)];
    for (int i = 0; i <= nx; ++i) {
      const double dx = c1 * (sxy[i] - sxy[i - 1]) + c2 * (sxy[i + 1] - sxy[i - 2]);
      const double dy = c1 * (sp1[i] - s0[i]) + c2 * (sp2[i] - sm1[i]);
      if constexpr (P == Pml::update) {
        px[i] = pbx_i_[static_cast<std::size_t>(i)] * px[i] + pax_i_[static_cast<std::size_t>(i)] * dx;
        py[i] = by * py[i] + ay * dy;
      }
      acc[i] = b[i] * inv_h * (dx + px[i] + dy + py[i]);
    }
  }
}

template <int O>
void FdmSimulation::accel_rows(bool vx_grid, int j, double* acc, bool update_psi) const {
  if (!cpml_.enabled()) {
    if (vx_grid) accel_row_vx<O, Pml::none>(j, acc);
    else accel_row_vy<O, Pml::none>(j, acc);
  } else if (update_psi) {
    if (vx_grid) accel_row_vx<O, Pml::update>(j, acc);
    else accel_row_vy<O, Pml::update>(j, acc);
  } else {
    if (vx_grid) accel_row_vx<O, Pml::read>(j, acc);
    else accel_row_vy<O, Pml::read>(j, acc);
  }
}

double FdmSimulation::source_acc(const GridSources& gs, int i, int j) const {
  double a = 0.0;
  for (std::size_t e = gs.row_begin[static_cast<std::size_t>(j)];
       e < gs.row_begin[static_cast<std::size_t>(j) + 1]; ++e)
    if (gs.entries[e].i == i) a += gs.entries[e].acc;
  return a;
}

template <int O>
std::pair<double, double> FdmSimulation::node_acceleration(bool x, int i, int j) const {
  constexpr double c1 = O == 4 ? 9.0 / 8.0 : 1.0;
  constexpr double c2 = O == 4 ? -1.0 / 24.0 : 0.0;
  const double inv_h = 1.0 / h_;
  if (x) {
    const double div = c1 * (sxx_(i + 1, j) - sxx_(i, j)) + c2 * (sxx_(i + 2, j) - sxx_(i - 1, j)) +
                       c1 * (sxy_(i, j) - sxy_(i, j - 1)) + c2 * (sxy_(i, j + 1) - sxy_(i, j - 2));
    const double psi = cpml_.enabled() ? psi_sxx_x_(i, j) + psi_sxy_y_(i, j) : 0.0;
    return {bx_(i, j) * inv_h * (div + psi), source_acc(src_x_, i, j)};
  }
  const double div = c1 * (sxy_(i, j) - sxy_(i - 1, j)) + c2 * (sxy_(i + 1, j) - sxy_(i - 2, j)) +
                     c1 * (syy_(i, j + 1) - syy_(i, j)) + c2 * (syy_(i, j + 2) - syy_(i, j - 1));
  const double psi = cpml_.enabled() ? psi_sxy_x_(i, j) + psi_syy_y_(i, j) : 0.0;
  return {by_(i, j) * inv_h * (div + psi), source_acc(src_y_, i, j)};
}

template <int O>
double FdmSimulation::sync_node(bool x, int i, int j) const {
  const double half_dt = 0.5 * info_.dt;
  const auto [a, src] = node_acceleration<O>(x, i, j);
  return (x ? vx_(i, j) : vy_(i, j)) - half_dt * a - half_dt * src;
}

double FdmSimulation::interpolate_acceleration(bool x, const GridCoupling& c) const {
  const std::size_t stride = x ? vx_.stride : vy_.stride;
  const bool fourth = model_.order == Order::fourth;
  double s = 0.0;
  for (int k = 0; k < c.n; ++k) {
    const int i = static_cast<int>(c.nodes[k] % stride) - 2, j = static_cast<int>(c.nodes[k] / stride) - 2;
    const auto [a, src] = fourth ? node_acceleration<4>(x, i, j) : node_acceleration<2>(x, i, j);
    s += c.weights[k] * (a + src);
  }
  return s;
}

double FdmSimulation::synchronised(bool x, std::size_t idx) const {
  const std::size_t stride = x ? vx_.stride : vy_.stride;
  const int i = static_cast<int>(idx % stride) - 2, j = static_cast<int>(idx / stride) - 2;
  return model_.order == Order::fourth ? sync_node<4>(x, i, j) : sync_node<2>(x, i, j);
}

double FdmSimulation::interpolate_synchronised(bool x, const GridCoupling& c) const {
  double s = 0.0;
  for (int k = 0; k < c.n; ++k) s += c.weights[k] * synchronised(x, c.nodes[k]);
  return s;
}

void FdmSimulation::update_synchronised() const {
  // v^n = v^{n+1/2} - (dt/2) a^n (also in the sponge and at velocity sources, since the
  // opening half kick is the last operation of a velocity update).
  if (sync_step_ == step_) return;
  const bool fourth = model_.order == Order::fourth;
  const double half_dt = 0.5 * info_.dt;
  const int nx = nx_, ny = ny_;
  ensure_sync_buffers();
#pragma omp parallel
  {
    flush_subnormals_to_zero();
    double* acc = sync_acc_[static_cast<std::size_t>(omp_get_thread_num())].data();
#pragma omp for schedule(static) nowait
    for (int j = 0; j <= ny; ++j) {
      if (fourth)
        accel_rows<4>(true, j, acc, false);
      else
        accel_rows<2>(true, j, acc, false);
      for (std::size_t e = src_x_.row_begin[static_cast<std::size_t>(j)];
           e < src_x_.row_begin[static_cast<std::size_t>(j) + 1]; ++e)
        acc[src_x_.entries[e].i] += src_x_.entries[e].acc;
      const double* v = vx_.row(j);
      double* vs = vsx_.row(j);
      for (int i = 0; i < nx; ++i) vs[i] = v[i] - half_dt * acc[i];
    }
#pragma omp for schedule(static)
    for (int j = 0; j < ny; ++j) {
      if (fourth)
        accel_rows<4>(false, j, acc, false);
      else
        accel_rows<2>(false, j, acc, false);
      for (std::size_t e = src_y_.row_begin[static_cast<std::size_t>(j)];
           e < src_y_.row_begin[static_cast<std::size_t>(j) + 1]; ++e)
        acc[src_y_.entries[e].i] += src_y_.entries[e].acc;
      const double* v = vy_.row(j);
      double* vs = vsy_.row(j);
      for (int i = 0; i <= nx; ++i) vs[i] = v[i] - half_dt * acc[i];
    }
  }
  sync_step_ = step_;
}

void FdmSimulation::ensure_sync_buffers() const {
  const auto n = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
  if (sync_acc_.size() >= n) return;
  sync_acc_.resize(n);
  for (auto& b : sync_acc_) b.assign(static_cast<std::size_t>(nx_ + 1), 0.0);
}

std::uint64_t FdmSimulation::grid_fingerprint() const {
  const Grid& g = model_.grid;
  return fnv1a(model_.material.data(), sizeof(std::int32_t) * model_.material.size(),
               fnv1a(&g, sizeof g));
}

std::uint64_t FdmSimulation::medium_fingerprint() const {
  std::uint64_t h = 1469598103934665603ull;
  for (const Array2* a : {&lam_, &l2m_, &mu_xy_, &bx_, &by_})
    h = fnv1a(a->data.data(), sizeof(double) * a->data.size(), h);
  return h;
}

void FdmSimulation::save_solver_state(StateWriter& w) const {
  w.value("fdm.grid", grid_fingerprint());
  w.value("fdm.medium", medium_fingerprint());
  for (const auto& [name, a] : state_fields(*this)) w.array(name, a->data);
  for (std::size_t r = 0; r < rec_ux_.size(); ++r) {
    w.array("fdm.receiver_ux", rec_ux_[r]);
    w.array("fdm.receiver_uy", rec_uy_[r]);
  }
  w.value("fdm.source_work", source_work_);
  w.value("fdm.pending_open_work", pending_open_work_);
  w.value("fdm.sponge_loss", sponge_loss_);
}

void FdmSimulation::load_solver_state(StateReader& r) {
  r.same("fdm.grid", grid_fingerprint(), "the grid");
  r.same("fdm.medium", medium_fingerprint(), "the medium on the grid");
  for (const auto& [name, a] : state_fields(*this)) r.array(name, a->data);
  for (std::size_t k = 0; k < rec_ux_.size(); ++k) {
    r.array("fdm.receiver_ux", rec_ux_[k]);
    r.array("fdm.receiver_uy", rec_uy_[k]);
  }
  r.value("fdm.source_work", source_work_);
  r.value("fdm.pending_open_work", pending_open_work_);
  r.value("fdm.sponge_loss", sponge_loss_);
  sync_step_ = static_cast<std::size_t>(-1);  // the synchronised velocities are recomputed
}

void FdmSimulation::step() {
  ensure_thread_buffers();
  const double dt = info_.dt, half_dt = 0.5 * dt;
  const double t = static_cast<double>(step_ + 1) * dt;
  source_work_ += pending_open_work_;
  pending_open_work_ = 0.0;
  // u^{n+1} = u^n + dt v^{n+1/2}: at the receivers' nodes, and everywhere for snapshots.
  for (std::size_t r = 0; r < receiver_coupling_.size(); ++r) {
    const PointGridCoupling& c = receiver_coupling_[r];
    for (int k = 0; k < c.vx.n; ++k) rec_ux_[r][static_cast<std::size_t>(k)] += dt * vx_.data[c.vx.nodes[k]];
    for (int k = 0; k < c.vy.n; ++k) rec_uy_[r][static_cast<std::size_t>(k)] += dt * vy_.data[c.vy.nodes[k]];
  }
  const double p_before = source_power(t, vx_.data.data(), vy_.data.data());
  set_source_values(t);
  const bool fourth = model_.order == Order::fourth;
  double* lx = rows_a_.data();
  double* ly = rows_b_.data();
  double* wx = rows_c_.data();
  double* wy = rows_d_.data();
#pragma omp parallel
  {
    flush_subnormals_to_zero();
    if (track_u_) {
#pragma omp for schedule(static) nowait
      for (std::size_t k = 0; k < ux_.data.size(); ++k) ux_.data[k] += dt * vx_.data[k];
#pragma omp for schedule(static) nowait
      for (std::size_t k = 0; k < uy_.data.size(); ++k) uy_.data[k] += dt * vy_.data[k];
    }
    if (cpml_.enabled()) {
      if (fourth)
        update_stress<4, true>();
      else
        update_stress<2, true>();
    } else if (fourth) {
      update_stress<4, false>();
    } else {
      update_stress<2, false>();
    }
#pragma omp single
    fill_stress_images();
    if (fourth)
      update_velocity<4>(lx, ly, wx, wy);
    else
      update_velocity<2>(lx, ly, wx, wy);
  }
  // The C-PML's outer edge: the velocity nodes on the boundary lines of its sides (the
  // tangential component; the normal stress stays imaged to 0) are held at 0. With the fully
  // free (stress-imaged) edge a slowly growing mode appeared (energy from 1e-12 of its peak
  // back to blow-up within 1.2 s); Komatitsch & Martin (2007) use a rigid edge.
  if (cpml_.enabled()) {
    if (absorbing_.bottom) for (int i = 0; i < nx_; ++i) vx_(i, 0) = 0.0;
    if (absorbing_.top) for (int i = 0; i < nx_; ++i) vx_(i, ny_) = 0.0;
    if (absorbing_.left) for (int j = 0; j < ny_; ++j) vy_(0, j) = 0.0;
    if (absorbing_.right) for (int j = 0; j < ny_; ++j) vy_(nx_, j) = 0.0;
  }
  fill_velocity_ghosts();
  double loss = 0.0, work = 0.0;
  for (int j = 0; j <= ny_; ++j) {
    loss += lx[j];
    work += wx[j];
  }
  for (int j = 0; j < ny_; ++j) {
    loss += ly[j];
    work += wy[j];
  }
  sponge_loss_ += loss;
  // Work of the force sources as the two half kicks do it (as HPM counts it): the closing kick
  // from v^{n+1/2} to the synchronised v before the sponge, the opening one from the
  // synchronised v after the sponge to v^{n+3/2}.
  ++step_;
  double p_pre = 0.0, p_post = 0.0;
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    const PointSource& src = sources_[s];
    if (src.type != SourceType::force) continue;
    const PointGridCoupling& c = source_coupling_[s];
    double vx_pre = 0.0, vy_pre = 0.0, vx_post = 0.0, vy_post = 0.0;
    for (int k = 0; k < c.vx.n; ++k) {
      const std::size_t idx = c.vx.nodes[k];
      const int i = static_cast<int>(idx % vx_.stride) - 2, j = static_cast<int>(idx / vx_.stride) - 2;
      const double vs = synchronised(true, idx);
      vx_post += c.vx.weights[k] * vs;
      vx_pre += c.vx.weights[k] * vs / sponge_factor_vx(i, j);
    }
    for (int k = 0; k < c.vy.n; ++k) {
      const std::size_t idx = c.vy.nodes[k];
      const int i = static_cast<int>(idx % vy_.stride) - 2, j = static_cast<int>(idx / vy_.stride) - 2;
      const double vs = synchronised(false, idx);
      vy_post += c.vy.weights[k] * vs;
      vy_pre += c.vy.weights[k] * vs / sponge_factor_vy(i, j);
    }
    const double amp = src.amplitude * src.wavelet.value(t);
    p_pre += amp * (src.direction.x * vx_pre + src.direction.y * vy_pre);
    p_post += amp * (src.direction.x * vx_post + src.direction.y * vy_post);
  }
  source_work_ += 0.5 * half_dt * (p_before + p_pre) + work;
  pending_open_work_ =
      0.5 * half_dt * (p_post + source_power(t, vx_.data.data(), vy_.data.data()));
}

EnergyRecord FdmSimulation::energy() {
  update_synchronised();
  EnergyRecord e;
  e.time = time();
  e.source_work = source_work_;
  e.sponge_loss = sponge_loss_;
  e.balance_exact = !cpml_.enabled();
  const int nx = nx_, ny = ny_;
  const double h2 = h_ * h_;
  double* kin_x = rows_a_.data();
  double* kin_y = rows_b_.data();
  double* el_n = rows_c_.data();
  double* el_s = rows_d_.data();
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for schedule(static) nowait
    for (int j = 0; j <= ny; ++j) {
      const double* v = vsx_.row(j);
      const double* m = mvx_.row(j);
      double s = 0.0;
      for (int i = 0; i < nx; ++i) s += m[i] * v[i] * v[i];
      kin_x[j] = 0.5 * s;
    }
#pragma omp for schedule(static) nowait
    for (int j = 0; j < ny; ++j) {
      const double* v = vsy_.row(j);
      const double* m = mvy_.row(j);
      double s = 0.0;
      for (int i = 0; i <= nx; ++i) s += m[i] * v[i] * v[i];
      kin_y[j] = 0.5 * s;
    }
    // Elastic energy 1/2 sigma : S : sigma (plane strain) =
    //   (sxx + syy)^2 / (8 (lambda + mu)) + (sxx - syy)^2 / (8 mu) + sxy^2 / (2 mu),
    // with the cell weights h^2 (h^2 / 2 on a boundary line, h^2 / 4 at a corner).
#pragma omp for schedule(static) nowait
    for (int j = 0; j <= ny; ++j) {
      const double* sxx = sxx_.row(j);
      const double* syy = syy_.row(j);
      const double* lam = lam_.row(j);
      const double* l2m = l2m_.row(j);
      const double wy = (j == 0 || j == ny) ? 0.5 : 1.0;
      double s = 0.0;
      for (int i = 0; i <= nx; ++i) {
        const double w = (i == 0 || i == nx) ? 0.5 * wy : wy;
        const double mu = 0.5 * (l2m[i] - lam[i]);
        const double p = sxx[i] + syy[i], q = sxx[i] - syy[i];
        double d = p * p / (8.0 * (lam[i] + mu));
        if (mu > 0.0) d += q * q / (8.0 * mu);
        s += w * d;
      }
      el_n[j] = h2 * s;
    }
#pragma omp for schedule(static)
    for (int j = 0; j < ny; ++j) {
      const double* sxy = sxy_.row(j);
      const double* mu = mu_xy_.row(j);
      double s = 0.0;
      for (int i = 0; i < nx; ++i)
        if (mu[i] > 0.0) s += sxy[i] * sxy[i] / (2.0 * mu[i]);
      el_s[j] = h2 * s;
    }
  }
  double kin = 0.0, el = 0.0;
  for (int j = 0; j <= ny; ++j) {
    kin += kin_x[j];
    el += el_n[j];
  }
  for (int j = 0; j < ny; ++j) {
    kin += kin_y[j];
    el += el_s[j];
  }
  e.kinetic = kin;
  e.elastic = el;
  return e;
}

std::vector<ReceiverSample> FdmSimulation::sample_receivers() const {
  std::vector<ReceiverSample> out;
  out.reserve(receiver_coupling_.size());
  for (std::size_t r = 0; r < receiver_coupling_.size(); ++r) {
    const PointGridCoupling& c = receiver_coupling_[r];
    double ux = 0.0, uy = 0.0;
    for (int k = 0; k < c.vx.n; ++k) ux += c.vx.weights[k] * rec_ux_[r][static_cast<std::size_t>(k)];
    for (int k = 0; k < c.vy.n; ++k) uy += c.vy.weights[k] * rec_uy_[r][static_cast<std::size_t>(k)];
    ReceiverSample s{interpolate_synchronised(true, c.vx), interpolate_synchronised(false, c.vy),
                     ux, uy};
    const unsigned q = receivers_[r].quantities;
    if (q & kReceiverAcceleration) {  // the leapfrog's a^n: v^{n+1/2} = v^n + (dt/2) a^n
      s.ax = interpolate_acceleration(true, c.vx);
      s.ay = interpolate_acceleration(false, c.vy);
    }
    if (q & (kReceiverStrain | kReceiverPressure)) {
      // The gradient of the same interpolants of u on the vx and vy grids.
      double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
      for (int k = 0; k < c.vx.n; ++k) {
        xx += c.vx.grad_x[k] * rec_ux_[r][static_cast<std::size_t>(k)];
        xy += c.vx.grad_y[k] * rec_ux_[r][static_cast<std::size_t>(k)];
      }
      for (int k = 0; k < c.vy.n; ++k) {
        yx += c.vy.grad_x[k] * rec_uy_[r][static_cast<std::size_t>(k)];
        yy += c.vy.grad_y[k] * rec_uy_[r][static_cast<std::size_t>(k)];
      }
      set_strain(s, receivers_[r], xx, xy, yx, yy);
    }
    out.push_back(s);
  }
  return out;
}

FieldView FdmSimulation::fields() const {
  const int nx = nx_, ny = ny_;
  const std::size_t n = static_cast<std::size_t>(nx + 1) * static_cast<std::size_t>(ny + 1);
  auto node = [nx](int i, int j) {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx + 1) * static_cast<std::size_t>(j);
  };
  // Averages of the neighbouring velocity nodes (the nearest one on a boundary line).
  auto onto_normal = [&](const Array2& ax, const Array2& ay, std::vector<double>& ox,
                         std::vector<double>& oy) {
    ox.resize(n);
    oy.resize(n);
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        ox[node(i, j)] = i == 0 ? ax(0, j) : i == nx ? ax(nx - 1, j) : 0.5 * (ax(i - 1, j) + ax(i, j));
        oy[node(i, j)] = j == 0 ? ay(i, 0) : j == ny ? ay(i, ny - 1) : 0.5 * (ay(i, j - 1) + ay(i, j));
      }
  };
  update_synchronised();
  onto_normal(vsx_, vsy_, view_vx_, view_vy_);
  FieldView f;
  f.layout = FieldView::Layout::grid;
  f.n = n;
  f.time = time();
  f.vx = view_vx_.data();
  f.vy = view_vy_.data();
  if (track_u_) {
    onto_normal(ux_, uy_, view_ux_, view_uy_);
    f.ux = view_ux_.data();
    f.uy = view_uy_.data();
  }
  if (settings_.snapshot_div_curl) {
    // Differences on the node grid: dvx/dx and dvy/dy from the staggered nodes on either side
    // of the node (compact, second order; the nearest pair on the box sides, first order),
    // dvy/dx and dvx/dy central from the averaged node values (one-sided on the box sides).
    view_div_.resize(n);
    view_curl_.resize(n);
    const double inv_h = 1.0 / h_;
    auto diff = [&](const std::vector<double>& a, int i, int j, bool along_x) {
      const int k = along_x ? i : j;
      const int lo = std::max(0, k - 1), hi = std::min(along_x ? nx : ny, k + 1);
      const double d = along_x ? a[node(hi, j)] - a[node(lo, j)] : a[node(i, hi)] - a[node(i, lo)];
      return d * inv_h / (hi - lo);
    };
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const int ic = std::clamp(i, 1, nx - 1), jc = std::clamp(j, 1, ny - 1);
        const double dvx_dx = (vsx_(ic, j) - vsx_(ic - 1, j)) * inv_h;
        const double dvy_dy = (vsy_(i, jc) - vsy_(i, jc - 1)) * inv_h;
        view_div_[node(i, j)] = dvx_dx + dvy_dy;
        view_curl_[node(i, j)] = diff(view_vy_, i, j, true) - diff(view_vx_, i, j, false);
      }
    f.div = view_div_.data();
    f.curl = view_curl_.data();
  }
  f.nx = nx + 1;
  f.ny = ny + 1;
  f.x0 = model_.grid.x0;
  f.y0 = model_.grid.y0;
  f.h = h_;
  return f;
}

std::size_t FdmSimulation::memory_bytes() const {
  std::size_t b = 0;
  for (const Array2* a : std::initializer_list<const Array2*>{&sxx_, &syy_, &sxy_, &vx_, &vy_, &vsx_, &vsy_, &lam_, &l2m_, &mu_xy_,
                          &bx_, &by_, &mvx_, &mvy_, &ux_, &uy_, &psi_vx_x_, &psi_vy_y_, &psi_vx_y_, &psi_vy_x_,
                          &psi_sxx_x_, &psi_sxy_y_, &psi_sxy_x_, &psi_syy_y_})
    b += a->data.capacity() * sizeof(double);
  for (const auto* v : {&view_vx_, &view_vy_, &view_ux_, &view_uy_, &view_div_, &view_curl_})
    b += v->capacity() * sizeof(double);
  return b;
}

InstabilityLocation FdmSimulation::locate_instability() const {
  InstabilityLocation loc = Simulation::locate_instability();
  if (loc.point < 0 || fx_vx_.empty() || fy_vx_.empty() || nx_ < 1) return loc;
  // fields() reports the normal-stress nodes, nx_ + 1 per row: the v_x damping next to the
  // node tells whether the sponge covers it.
  const auto per_row = static_cast<std::ptrdiff_t>(nx_) + 1;
  const auto i = static_cast<std::size_t>(std::min<std::ptrdiff_t>(loc.point % per_row, nx_ - 1));
  const auto j = static_cast<std::size_t>(std::min<std::ptrdiff_t>(loc.point / per_row, ny_));
  if (fx_vx_[i] < 1.0 || fy_vx_[j] < 1.0) {
    loc.absorber = true;
    loc.where += ", inside the sponge";
    loc.advice = "It started inside the sponge: widen boundary.width (a gentler ramp)";
  }
  return loc;
}

}  // namespace hpmseis::solver::fdm
