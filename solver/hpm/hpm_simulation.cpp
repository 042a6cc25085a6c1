#include "solver/hpm/hpm_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/fpu.hpp"
#include "core/reduce.hpp"

namespace hpmseis::solver {
namespace {

/// Runs f(i) for the particles of `active` (its contiguous ranges), or for all n when null;
/// OpenMP with a static schedule, each i written by one thread (bitwise for any thread count).
template <class F>
void for_active_ranges(const ActiveWork* active, std::ptrdiff_t n, F&& f) {
  if (active) {
    const std::int32_t* begin = active->range_begin.data();
    const std::int32_t* end = active->range_end.data();
    const auto n_ranges = static_cast<std::ptrdiff_t>(active->range_begin.size());
#pragma omp parallel
    {
      flush_subnormals_to_zero();
#pragma omp for schedule(static)
      for (std::ptrdiff_t r = 0; r < n_ranges; ++r) {
#pragma omp simd
        for (std::ptrdiff_t i = begin[r]; i < end[r]; ++i) f(i);
      }
    }
  } else {
#pragma omp parallel
    {
      flush_subnormals_to_zero();
#pragma omp for simd schedule(static)
      for (std::ptrdiff_t i = 0; i < n; ++i) f(i);
    }
  }
}

}  // namespace

HpmSimulation::HpmSimulation(const HpmModel& model, std::vector<PointSource> sources,
                             std::vector<Receiver> receivers, const TimeSettings& time,
                             Sponge sponge, HpmPmlProfile pml)
    : Simulation(time, std::move(receivers), "particle set"), model_(model),
      sources_(std::move(sources)), sponge_(std::move(sponge)), scheme_(time.scheme) {
  flush_subnormals_to_zero();  // the calling thread (sources, receivers, serial parts)
  if (scheme_ == TimeScheme::fourth_order && pml.enabled())
    throw InputError("time.scheme = \"fourth_order\" does not work with the C-PML yet (its memory "
                     "variables are integrated for Verlet): use the sponge (remove hpm.absorber) "
                     "or remove time.scheme");
  if (sponge_.node.size() != sponge_.gamma.size())
    throw InputError("sponge: particle and gamma lists differ in length");
  for (std::size_t k = 0; k < sponge_.node.size(); ++k)
    if (sponge_.node[k] < 0 || static_cast<std::size_t>(sponge_.node[k]) >= model.size() ||
        !(sponge_.gamma[k] >= 0.0) || !std::isfinite(sponge_.gamma[k]))
      throw InputError("sponge: invalid particle index or damping coefficient");
  if (!(time.duration > 0.0) || !std::isfinite(time.duration))
    throw InputError("duration = " + num(time.duration) + " s must be > 0");
  for (std::size_t s = 0; s < sources_.size(); ++s)
    source_coupling_.push_back(
        couple_point(model_, sources_[s].position, strprintf("[[source]] %zu", s),
                     sources_[s].type == SourceType::moment));
  for (const PointCoupling& c : source_coupling_)
    source_weights_.push_back({c.particles.data(), c.weights.data(), c.particles.size(),
                               c.grad_x.empty() ? nullptr : c.grad_x.data(),
                               c.grad_y.empty() ? nullptr : c.grad_y.data()});
  for (const Receiver& r : receivers_) {
    receiver_coupling_.push_back(couple_point(model_, r.position, "receiver '" + r.name + "'"));
    // Strain and pressure: the gradient of the interpolant (the particles' own MLS gradient
    // operators), built only for the receivers that ask.
    receiver_gradient_.push_back(r.quantities & (kReceiverStrain | kReceiverPressure)
                                     ? couple_point(model_, r.position, "receiver '" + r.name + "'", true)
                                     : PointCoupling{});
  }

  // Time step from the stability limit of this particle set; where its fastest mode lives.
  std::vector<double> mode;
  StabilityEstimate stability = estimate_stability(model_, 400, 1e-5, &mode);
  const double omega_dt_limit = stable_omega_dt(scheme_);  // 2 or sqrt(12)
  if (scheme_ == TimeScheme::fourth_order) {
    stability.dt_limit *= 0.5 * omega_dt_limit;
    stability.method += "; fourth-order time scheme: dt <= sqrt(12) / omega_max";
  }
  info_ = choose_time_step(time, stability, max_p_velocity(model_), model_.spacing(), what_);
  limiting_mode_.particles = top_particles(mode, 5);
  {
    const double all = deterministic_sum(mode.size(), [&](std::size_t i) { return mode[i]; });
    double top = 0.0;
    for (std::size_t i : limiting_mode_.particles) top += mode[i];
    limiting_mode_.share = all > 0.0 ? top / all : 0.0;
    const bool any = !limiting_mode_.particles.empty();
    const std::size_t i = any ? limiting_mode_.particles.front() : 0;
    limiting_mode_.lattice_dt_limit = any ? omega_dt_limit / lattice_omega_max(model_, i) : NAN;
    limiting_mode_.block_dt_limit = any ? omega_dt_limit / block_omega_max(model_, i) : NAN;
  }
  // The non-affine guard's weights g_i = V_i (lambda + 2 mu)_i / (2 tr A_i).
  nonaffine_weight_.resize(model_.size());
  for (std::size_t i = 0; i < model_.size(); ++i) {
    double tr_a = 0.0;
    model_.for_each_neighbour(i, [&](std::size_t, double, double, double wrx, double wry,
                                     double w) {
      if (w > 0.0) tr_a += (wrx * wrx + wry * wry) / w;
    });
    nonaffine_weight_[i] =
        tr_a > 0.0 ? 0.5 * (model_.vol_lambda[i] + 2.0 * model_.vol_mu[i]) / tr_a : 0.0;
  }
  // A point source's near field is particle-scale by nature: the guard leaves it out.
  const double r_mask = kNonaffineSourceMask * model_.spacing();
  for (const PointSource& src : sources_)
    for (std::size_t i = 0; i < model_.size(); ++i)
      if (std::hypot(model_.ref_x[i] - src.position.x, model_.ref_y[i] - src.position.y) < r_mask)
        nonaffine_weight_[i] = 0.0;
  in_absorber_.assign(model_.size(), 0);
  for (std::int32_t i : sponge_.node) in_absorber_[static_cast<std::size_t>(i)] = 1;
  if (pml.enabled())
    for (std::size_t i = 0; i < model_.size(); ++i) {
      const double x = model_.ref_x[i], y = model_.ref_y[i], w = pml.width;
      if ((pml.left && x < pml.xmin + w) || (pml.right && x > pml.xmax - w) ||
          (pml.bottom && y < pml.ymin + w) || (pml.top && y > pml.ymax - w))
        in_absorber_[i] = 1;
    }
  if (pml.enabled()) pml_.emplace(model_, pml, info_.dt);
  sponge_factor_.resize(sponge_.gamma.size());
  for (std::size_t k = 0; k < sponge_.gamma.size(); ++k)
    sponge_factor_[k] = std::exp(-sponge_.gamma[k] * info_.dt);

  const std::size_t n = model_.size();
  ux_.assign(n, 0.0);
  uy_.assign(n, 0.0);
  vx_.assign(n, 0.0);
  vy_.assign(n, 0.0);
  ax_.assign(n, 0.0);
  ay_.assign(n, 0.0);
  if (scheme_ == TimeScheme::fourth_order) {
    lax_.assign(n, 0.0);
    lay_.assign(n, 0.0);
    receiver_accel_.assign(kAccelHistory * receivers_.size(), 0.0);
  }
  scratch_.resize(n);
  compute_acceleration(0.0);
  // At rest and unstrained the initial kick is empty; a^0 holds f^ext(0)/m.
  reset_active_region();
}

void HpmSimulation::reset_active_region() {
  active_.reset();
  updated_particle_steps_ = 0.0;
  all_active_from_.reset();
  if (!model_.parameters().active_region || pml_) return;  // the C-PML updates every particle
  std::vector<std::size_t> seeds;
  for (const PointCoupling& c : source_coupling_)
    seeds.insert(seeds.end(), c.particles.begin(), c.particles.end());
  bool initial_motion = false;
  for (std::size_t i = 0; i < ux_.size(); ++i)
    if (ux_[i] != 0.0 || uy_[i] != 0.0 || vx_[i] != 0.0 || vy_[i] != 0.0 || ax_[i] != 0.0 ||
        ay_[i] != 0.0) {
      seeds.push_back(i);
      initial_motion = initial_motion || ux_[i] != 0.0 || uy_[i] != 0.0 || vx_[i] != 0.0 ||
                       vy_[i] != 0.0;
    }
  // The distance rule needs every disturbance to start at a source; an initial wavefield uses
  // the exact rule.
  const double margin = model_.parameters().active_region_margin;
  const int rings = scheme_ == TimeScheme::fourth_order ? 4 : 2;
  if (margin > 0.0 && !initial_motion) {
    Wavefront wf;
    for (const PointSource& s : sources_) wf.sources.push_back(s.position);
    wf.vp_max = max_p_velocity(model_);
    wf.margin = margin * model_.spacing();
    active_.emplace(model_, seeds, &wf, rings);
  } else {
    active_.emplace(model_, seeds, nullptr, rings);
  }
  if (active_->everything()) all_active_from_ = time();
}

std::optional<double> HpmSimulation::updated_fraction() const {
  if (!model_.parameters().active_region || pml_) return std::nullopt;
  const double all = static_cast<double>(step_) * static_cast<double>(ux_.size());
  return all > 0.0 ? updated_particle_steps_ / all : 1.0;
}

std::size_t HpmSimulation::memory_bytes() const {
  return sizeof(double) * (7 * ux_.size() + lax_.size() + lay_.size()) + in_absorber_.size() +
         scratch_.memory_bytes() +
         (sizeof(std::int32_t) + 2 * sizeof(double)) * sponge_.node.size() +
         (pml_ ? pml_->memory_bytes() : 0);
}

void HpmSimulation::set_initial_velocity(const std::vector<double>& vx,
                                         const std::vector<double>& vy) {
  const std::vector<double> zero(ux_.size(), 0.0);
  set_initial_state(zero, zero, vx, vy);
}

void HpmSimulation::set_initial_state(const std::vector<double>& ux, const std::vector<double>& uy,
                                      const std::vector<double>& vx, const std::vector<double>& vy) {
  const std::size_t n = ux_.size();
  if (ux.size() != n || uy.size() != n || vx.size() != n || vy.size() != n)
    throw InputError("initial state: one value per particle expected");
  ux_ = ux;
  uy_ = uy;
  vx_ = vx;
  vy_ = vy;
  step_ = 0;
  source_work_ = 0.0;
  sponge_loss_ = 0.0;
  last_nonaffine_ = last_fraction_ = max_fraction_ = max_fraction_time_ = max_energy_ = 0.0;
  warned_ = false;
  growing_checks_ = 0;
  if (pml_) pml_->reset();
  compute_acceleration(0.0);
  reset_active_region();
}

std::uint64_t HpmSimulation::particles_fingerprint() const {
  const std::size_t bytes = sizeof(double) * model_.size();
  std::uint64_t h = fnv1a(model_.ref_x.data(), bytes);
  h = fnv1a(model_.ref_y.data(), bytes, h);
  return fnv1a(model_.inv_mass.data(), bytes, h);
}

std::uint64_t HpmSimulation::medium_fingerprint() const {
  const std::size_t bytes = sizeof(double) * model_.size();
  std::uint64_t h = fnv1a(model_.vol_lambda.data(), bytes);
  h = fnv1a(model_.vol_mu.data(), bytes, h);
  for (const std::vector<double>* a : {&model_.st_axis_l, &model_.st_axis_t, &model_.st_diag_l,
                                       &model_.st_diag_t})
    h = fnv1a(a->data(), sizeof(double) * a->size(), h);
  return fnv1a(model_.art_coeff.data(), sizeof(double) * model_.art_coeff.size(), h);
}

void HpmSimulation::save_solver_state(StateWriter& w) const {
  w.value("hpm.particles", particles_fingerprint());
  w.value("hpm.medium", medium_fingerprint());
  w.array("hpm.ux", ux_);
  w.array("hpm.uy", uy_);
  w.array("hpm.vx", vx_);
  w.array("hpm.vy", vy_);
  w.array("hpm.ax", ax_);
  w.array("hpm.ay", ay_);
  w.value("hpm.fourth_order", scheme_ == TimeScheme::fourth_order);
  if (scheme_ == TimeScheme::fourth_order) w.array("hpm.receiver_accel", receiver_accel_);
  w.value("hpm.source_work", source_work_);
  w.value("hpm.sponge_loss", sponge_loss_);
  w.value("hpm.updated_particle_steps", updated_particle_steps_);
  w.value("hpm.all_active", all_active_from_.has_value());
  w.value("hpm.all_active_from", all_active_from_.value_or(0.0));
  w.value("hpm.pml", pml_.has_value());
  if (pml_) pml_->save(w);
  w.value("hpm.active_region", active_.has_value());
  if (active_) active_->save(w);
  guard_records(w, *this);
}

void HpmSimulation::load_solver_state(StateReader& r) {
  r.same("hpm.particles", particles_fingerprint(), "the particle set (positions or masses)");
  r.same("hpm.medium", medium_fingerprint(), "the medium (the particles' moduli or artificial force)");
  r.array("hpm.ux", ux_);
  r.array("hpm.uy", uy_);
  r.array("hpm.vx", vx_);
  r.array("hpm.vy", vy_);
  r.array("hpm.ax", ax_);
  r.array("hpm.ay", ay_);
  r.same("hpm.fourth_order", scheme_ == TimeScheme::fourth_order, "time.scheme");
  if (scheme_ == TimeScheme::fourth_order) r.array("hpm.receiver_accel", receiver_accel_);
  r.value("hpm.source_work", source_work_);
  r.value("hpm.sponge_loss", sponge_loss_);
  r.value("hpm.updated_particle_steps", updated_particle_steps_);
  bool all_active = false;
  double from = 0.0;
  r.value("hpm.all_active", all_active);
  r.value("hpm.all_active_from", from);
  all_active_from_.reset();
  if (all_active) all_active_from_ = from;
  r.same("hpm.pml", pml_.has_value(), "the absorber (C-PML or not)");
  if (pml_) pml_->load(r);
  r.same("hpm.active_region", active_.has_value(), "hpm.active_region");
  if (active_) active_->load(r);
  guard_records(r, *this);
}

void HpmSimulation::compute_acceleration(double t) {
  // Every particle (set-up only): the active region starts from the result.
  internal_acceleration(model_, ux_.data(), uy_.data(), ax_.data(), ay_.data(), nullptr, nullptr,
                        0.0, scratch_);
  if (pml_) pml_->correct(ux_.data(), uy_.data(), ax_.data(), ay_.data(), nullptr, nullptr, 0.0);
  apply_sources(t, false);
  if (scheme_ != TimeScheme::fourth_order) return;
  add_fourth_order_term(t, nullptr);
  // da/dt = L v + g'. The kick's velocity is v^n = u' + (dt^2 / 6) u''' + O(dt^4) (docs/
  // method.md): started from v^0 = u'(0) as it is, an initial wavefield would carry an O(dt^3)
  // error, so v^0 gets (dt^2 / 6) L v^0 (sources start from rest: their g'(0) is left out).
  std::vector<double> jx(ux_.size()), jy(ux_.size());
  internal_acceleration(model_, vx_.data(), vy_.data(), jx.data(), jy.data(), nullptr, nullptr,
                        0.0, scratch_, Strain::linearised);
  const double dt = info_.dt, c = dt * dt / 6.0;
  for (std::size_t i = 0; i < vx_.size(); ++i) {
    vx_[i] += c * jx[i];
    vy_[i] += c * jy[i];
  }
  // The receivers' history as if a had changed at the rate da/dt before t, so that the first
  // samples' da/dt is right too.
  add_source_accelerations(sources_, source_weights_, t + dt, 0.5 / dt, jx.data(), jy.data(),
                           model_.inv_mass.data());
  add_source_accelerations(sources_, source_weights_, t - dt, -0.5 / dt, jx.data(), jy.data(),
                           model_.inv_mass.data());
  record_receiver_accelerations();
  for (std::size_t r = 0; r < receiver_coupling_.size(); ++r) {
    double* h = &receiver_accel_[kAccelHistory * r];
    const double jrx = receiver_coupling_[r].interpolate(jx.data());
    const double jry = receiver_coupling_[r].interpolate(jy.data());
    for (std::size_t k = 1; 2 * k < kAccelHistory; ++k) {
      h[2 * k] = h[0] - static_cast<double>(k) * dt * jrx;
      h[2 * k + 1] = h[1] - static_cast<double>(k) * dt * jry;
    }
  }
}

void HpmSimulation::add_fourth_order_term(double t, const ActiveWork* active) {
  // L a: the linearised force of the displacement field a, per mass (for small strain exactly
  // the operator of the step); g'' by the second difference over +-dt (its O(dt^2) error is
  // O(dt^4) in the step).
  double* lx = lax_.data();
  double* ly = lay_.data();
  internal_acceleration(model_, ax_.data(), ay_.data(), lx, ly, nullptr, nullptr, 0.0, scratch_,
                        Strain::linearised, active);
  const double dt = info_.dt, inv_dt2 = 1.0 / (dt * dt), c = dt * dt / 12.0;
  const double* im = model_.inv_mass.data();
  add_source_accelerations(sources_, source_weights_, t - dt, inv_dt2, lx, ly, im);
  add_source_accelerations(sources_, source_weights_, t, -2.0 * inv_dt2, lx, ly, im);
  add_source_accelerations(sources_, source_weights_, t + dt, inv_dt2, lx, ly, im);
  double* ax = ax_.data();
  double* ay = ay_.data();
  for_active_ranges(active, static_cast<std::ptrdiff_t>(ux_.size()), [&](std::ptrdiff_t i) {
    ax[i] += c * lx[i];
    ay[i] += c * ly[i];
  });
}

void HpmSimulation::half_kick(const ActiveWork* active) {
  const double half_dt = 0.5 * info_.dt;
  double* vx = vx_.data();
  double* vy = vy_.data();
  const double* ax = ax_.data();
  const double* ay = ay_.data();
  for_active_ranges(active, static_cast<std::ptrdiff_t>(ux_.size()), [&](std::ptrdiff_t i) {
    vx[i] += half_dt * ax[i];
    vy[i] += half_dt * ay[i];
  });
}

void HpmSimulation::record_receiver_accelerations() {
  const double c = info_.dt * info_.dt / 12.0;
  for (std::size_t r = 0; r < receiver_coupling_.size(); ++r) {
    const PointCoupling& pc = receiver_coupling_[r];
    double* h = &receiver_accel_[kAccelHistory * r];
    for (std::size_t k = kAccelHistory - 1; k >= 2; --k) h[k] = h[k - 2];
    h[0] = pc.interpolate(ax_.data()) - c * pc.interpolate(lax_.data());
    h[1] = pc.interpolate(ay_.data()) - c * pc.interpolate(lay_.data());
  }
}

void HpmSimulation::apply_sources(double t, bool kick) {
  apply_point_sources(sources_, source_weights_, t, 0.5 * info_.dt, kick,
                      {vx_.data(), vy_.data(), ax_.data(), ay_.data(), model_.inv_mass.data()},
                      source_work_);
}

double HpmSimulation::source_power(double t) const {
  return point_source_power(sources_, source_weights_, t, vx_.data(), vy_.data());
}

void HpmSimulation::step() {
  const double dt = info_.dt, half_dt = 0.5 * dt;
  double* ux = ux_.data();
  double* uy = uy_.data();
  double* vx = vx_.data();
  double* vy = vy_.data();
  const double* ax = ax_.data();
  const double* ay = ay_.data();
  const auto n = static_cast<std::ptrdiff_t>(ux_.size());
  // Work of the force sources, exactly as the kicks do it: a kick changes v from v_b to v_a
  // with the share (dt/2) f_ext / m, which adds (dt/2) F . (v_src,b + v_src,a) / 2.
  const double t_open = time();
  const double p_before = source_power(t_open);
  // Only the active region while the wave has not yet set every particle moving.
  const ActiveWork* active = active_ && !active_->everything() ? &active_->work() : nullptr;
  // Opening half kick and drift.
  for_active_ranges(active, n, [&](std::ptrdiff_t i) {
    vx[i] += half_dt * ax[i];
    vy[i] += half_dt * ay[i];
    ux[i] += dt * vx[i];
    uy[i] += dt * vy[i];
  });
  if (pml_) pml_->clamp_edge(ux, uy, vx, vy);
  source_work_ += 0.5 * half_dt * (p_before + source_power(t_open));
  ++step_;
  const double t = time();
  const double p_half = source_power(t);
  if (scheme_ == TimeScheme::verlet) {
    // a^{n+1} and the closing half kick, fused into the force pass.
    internal_acceleration(model_, ux, uy, ax_.data(), ay_.data(), vx, vy, half_dt, scratch_,
                          Strain::model, active);
    apply_sources(t, true);
    if (pml_) pml_->correct(ux, uy, ax_.data(), ay_.data(), vx, vy, half_dt);
  } else {
    // a*^{n+1} = a + (dt^2 / 12)(L a + g''), then the closing half kick with it.
    internal_acceleration(model_, ux, uy, ax_.data(), ay_.data(), nullptr, nullptr, 0.0, scratch_,
                          Strain::model, active);
    add_source_accelerations(sources_, source_weights_, t, 1.0, ax_.data(), ay_.data(),
                             model_.inv_mass.data());
    add_fourth_order_term(t, active);
    half_kick(active);
    inject_velocity_sources(sources_, source_weights_, t,
                            {vx, vy, ax_.data(), ay_.data(), model_.inv_mass.data()}, source_work_);
  }
  source_work_ += 0.5 * half_dt * (p_half + source_power(t));
  if (!sponge_.node.empty()) apply_sponge();
  if (active_) {
    updated_particle_steps_ += static_cast<double>(active ? active_->active_particles() : ux_.size());
    if (active) {
      active_->update(ux, uy, vx, vy, ax, ay, t + dt);
      if (active_->everything()) all_active_from_ = t;
    }
  }
  if (scheme_ == TimeScheme::fourth_order) record_receiver_accelerations();
}

void HpmSimulation::apply_sponge() {
  // v <- v exp(-gamma dt); the kinetic energy removed is m |v|^2 (1 - f^2) / 2 (deterministic sum).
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

EnergyRecord HpmSimulation::energy() {
  EnergyRecord e;
  e.time = time();
  e.kinetic = kinetic_energy(model_, vx_.data(), vy_.data());
  const StrainEnergy se = strain_energy(model_, ux_.data(), uy_.data(), scratch_, Strain::model,
                                        nonaffine_weight_.data());
  e.elastic = se.elastic;
  e.artificial = se.artificial;
  last_nonaffine_ = se.nonaffine;
  e.source_work = source_work_;
  e.sponge_loss = sponge_loss_;
  e.balance_exact = !pml_;
  return e;
}

std::vector<ReceiverSample> HpmSimulation::sample_receivers() const {
  std::vector<ReceiverSample> out;
  out.reserve(receiver_coupling_.size());
  for (std::size_t r = 0; r < receiver_coupling_.size(); ++r) {
    const PointCoupling& c = receiver_coupling_[r];
    ReceiverSample s{c.interpolate(vx_.data()), c.interpolate(vy_.data()),
                     c.interpolate(ux_.data()), c.interpolate(uy_.data())};
    const unsigned q = receivers_[r].quantities;
    if (scheme_ == TimeScheme::fourth_order) {
      // v = v^n - (dt^2 / 6) da/dt with the third-order backward difference
      // da/dt = (11 a^n - 18 a^{n-1} + 9 a^{n-2} - 2 a^{n-3}) / (6 dt) + O(dt^3); a itself.
      const double* h = &receiver_accel_[kAccelHistory * r];
      const double k = info_.dt / 36.0;  // (dt^2 / 6) / (6 dt)
      s.vx -= k * (11.0 * h[0] - 18.0 * h[2] + 9.0 * h[4] - 2.0 * h[6]);
      s.vy -= k * (11.0 * h[1] - 18.0 * h[3] + 9.0 * h[5] - 2.0 * h[7]);
      if (q & kReceiverAcceleration) {
        s.ax = h[0];
        s.ay = h[1];
      }
    } else if (q & kReceiverAcceleration) {  // a^n = f^n / m (internal and source forces)
      s.ax = c.interpolate(ax_.data());
      s.ay = c.interpolate(ay_.data());
    }
    if (q & (kReceiverStrain | kReceiverPressure)) {
      const PointCoupling& g = receiver_gradient_[r];
      double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
      for (std::size_t k = 0; k < g.particles.size(); ++k) {
        const std::size_t i = g.particles[k];
        xx += g.grad_x[k] * ux_[i];
        xy += g.grad_y[k] * ux_[i];
        yx += g.grad_x[k] * uy_[i];
        yy += g.grad_y[k] * uy_[i];
      }
      set_strain(s, receivers_[r], xx, xy, yx, yy);
    }
    out.push_back(s);
  }
  return out;
}

FieldView HpmSimulation::fields() const {
  FieldView f;
  f.layout = FieldView::Layout::points;
  f.n = ux_.size();
  f.time = time();
  f.ref_x = model_.ref_x.data();
  f.ref_y = model_.ref_y.data();
  f.ux = ux_.data();
  f.uy = uy_.data();
  f.vx = vx_.data();
  f.vy = vy_.data();
  if (settings_.snapshot_div_curl) {
    velocity_div_curl();
    f.div = div_.data();
    f.curl = curl_.data();
  }
  return f;
}

void HpmSimulation::velocity_div_curl() const {
  // The MLS gradient that gives HPM its deformation gradient, of the velocity.
  const auto n = static_cast<std::ptrdiff_t>(vx_.size());
  div_.resize(vx_.size());
  curl_.resize(vx_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Gradient2 g = mls_gradient(model_, vx_.data(), vy_.data(), i);
    div_[i] = g.xx + g.yy;
    curl_[i] = g.yx - g.xy;
  }
}

// ---------------------------------------------------------------------------------------
// Guards (docs/stability.md, Guards).

std::size_t HpmSimulation::neighbour_count(std::size_t i) const {
  std::size_t n = 0;
  model_.for_each_neighbour(i, [&](std::size_t, double, double, double, double, double) { ++n; });
  return n;
}

std::string HpmSimulation::describe_place(std::size_t i) const {
  const std::size_t nb = neighbour_count(i), full = model_.max_neighbours;
  std::string place;
  if (2 * nb <= full)
    place = strprintf("a corner, peak or thin feature (%zu neighbours; interior particles have %zu)",
                      nb, full);
  else if (nb < full)
    place = strprintf("on a surface or model edge (%zu neighbours; interior particles have %zu)",
                      nb, full);
  else
    place = strprintf("in the interior (%zu neighbours)", nb);
  if (in_absorber_[i]) place += pml_ ? ", inside the C-PML" : ", inside the sponge";
  return place;
}

std::vector<std::size_t> HpmSimulation::top_particles(const std::vector<double>& score,
                                                      std::size_t count) const {
  std::vector<std::size_t> idx(score.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  auto key = [&](std::size_t i) { return std::isfinite(score[i]) ? score[i] : INFINITY; };
  count = std::min(count, idx.size());
  std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(count), idx.end(),
                    [&](std::size_t a, std::size_t b) {
                      const double ka = key(a), kb = key(b);
                      return ka > kb || (ka == kb && a < b);
                    });
  idx.resize(count);
  return idx;
}

std::string HpmSimulation::describe_particles(const std::vector<std::size_t>& top) const {
  if (top.empty()) return {};
  std::string list;
  for (std::size_t k = 0; k < top.size(); ++k) list += (k ? ", " : "") + std::to_string(top[k]);
  const std::size_t i = top.front();
  double spread = 0.0;
  for (std::size_t j : top)
    spread = std::max(spread, std::hypot(model_.ref_x[j] - model_.ref_x[i],
                                         model_.ref_y[j] - model_.ref_y[i]));
  return strprintf("particles %s near (%s, %s) m (within %s m), %s", list.c_str(),
                   num(model_.ref_x[i]).c_str(), num(model_.ref_y[i]).c_str(),
                   num(spread).c_str(), describe_place(i).c_str());
}

InstabilityLocation HpmSimulation::locate_instability() const {
  InstabilityLocation loc;
  std::vector<double> v2(vx_.size());
  std::size_t n_bad = 0;
  for (std::size_t i = 0; i < v2.size(); ++i) {
    v2[i] = vx_[i] * vx_[i] + vy_[i] * vy_[i];
    if (!std::isfinite(v2[i])) ++n_bad;
  }
  const std::vector<std::size_t> top = top_particles(v2, 3);
  if (top.empty()) return loc;
  const std::size_t i = top.front();
  loc.where = strprintf("The largest velocities (%s m/s) are at %s",
                        std::isfinite(v2[i]) ? num(std::sqrt(v2[i])).c_str() : "non-finite",
                        describe_particles(top).c_str());
  if (n_bad > 0) loc.where += strprintf("; %zu of the %zu particles are non-finite", n_bad, v2.size());
  loc.absorber = in_absorber_[i] != 0;
  loc.feature = 2 * neighbour_count(i) <= model_.max_neighbours;
  if (loc.absorber)
    loc.advice = pml_ ? "It started inside the C-PML (experimental): use the sponge instead "
                        "(remove hpm.absorber) or widen boundary.width"
                      : "It started inside the sponge: widen boundary.width (a gentler ramp)";
  else if (loc.feature)
    loc.advice = "It started at a feature with few neighbours: smooth the feature (a peak, "
                 "ridge or corner one or two particles wide), or raise hpm.artificial_force if "
                 "particle-scale oscillations grow there";
  return loc;
}

std::string HpmSimulation::check_guards(const EnergyRecord& e) {
  // The fraction of the energy in non-affine (particle-scale) motion. Waves carry a small,
  // roughly steady share; a zero-energy (hourglass) mode makes it grow without bound.
  // Relative to the largest energy so far (as the blow-up guard): the share of a wave that has
  // left through the absorber or the residual particle-scale motion that stays behind at a
  // staircase surface or a material contrast must not look like growth.
  const double h = e.total();
  if (!(h > 0.0) || !std::isfinite(h) || !std::isfinite(last_nonaffine_)) return {};
  max_energy_ = std::max(max_energy_, h);
  const double f = last_nonaffine_ / max_energy_;
  growing_checks_ = f > last_fraction_ ? growing_checks_ + 1 : 0;
  last_fraction_ = f;
  if (f > max_fraction_) {
    max_fraction_ = f;
    max_fraction_time_ = time();
  }
  if (f <= kNonaffineWarn) return {};
  auto report = [&] {
    std::vector<double> q;
    strain_energy(model_, ux_.data(), uy_.data(), scratch_, Strain::model, nullptr, &q);
    for (std::size_t i = 0; i < q.size(); ++i) q[i] *= nonaffine_weight_[i];
    const std::vector<std::size_t> top = top_particles(q, 3);
    const HpmParameters& p = model_.parameters();
    std::string fix;
    if (p.stabiliser == Stabiliser::dispersion_free)
      fix = "use hpm.stabiliser = \"kondo\" with a larger hpm.artificial_force (E_hat/E)";
    else if (!p.artificial_force_per_material.empty())
      fix = "raise the artificial force of that material ([[material]] artificial_force, E_hat/E)";
    else if (p.artificial_force_ratio == 0.0)
      fix = "set hpm.artificial_force = 0.5 (the default; 0 leaves these modes undamped)";
    else
      fix = strprintf("raise hpm.artificial_force (E_hat/E, now %s)", num(p.artificial_force_ratio).c_str());
    const bool feature = !top.empty() && 2 * neighbour_count(top.front()) <= model_.max_neighbours;
    return strprintf("non-affine (particle-scale, zero-energy) motion holds %.3g of the energy "
                     "(E_na / max H; resolved waves stay below %.2g, docs/stability.md), largest "
                     "at %s. To fix: %s%s, or reduce time.dt",
                     f, kNonaffineWarn, describe_particles(top).c_str(),
                     feature ? "smooth the feature there, " : "", fix.c_str());
  };
  // With time.allow_unstable (stability studies) or the artificial force switched off by the
  // scene (E_hat = 0 everywhere: the banner already says to expect these modes) the guard only
  // warns.
  if (f > kNonaffineFail && growing_checks_ >= kNonaffineGrowingChecks &&
      !settings_.allow_unstable && model_.artificial_force_enabled())
    throw RuntimeFailure(strprintf("non-affine growth at t = %s s (step %zu): %s",
                                   num(time()).c_str(), step_, report().c_str()));
  if (warned_) return {};
  warned_ = true;
  fraction_at_warning_ = f;
  return report();
}

}  // namespace hpmseis::solver
