#include "solver/hpm/hpm_simulation.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/fpu.hpp"
#include "core/reduce.hpp"

namespace hpmseis::solver {

HpmSimulation::HpmSimulation(const HpmModel& model, std::vector<PointSource> sources,
                             std::vector<Receiver> receivers, const TimeSettings& time,
                             Sponge sponge, HpmPmlProfile pml)
    : Simulation(time, std::move(receivers), "particle set"), model_(model),
      sources_(std::move(sources)), sponge_(std::move(sponge)) {
  flush_subnormals_to_zero();  // the calling thread (sources, receivers, serial parts)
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
  for (const Receiver& r : receivers_)
    receiver_coupling_.push_back(couple_point(model_, r.position, "receiver '" + r.name + "'"));

  // Time step from the stability limit of this particle set.
  info_ = choose_time_step(time, estimate_stability(model_), max_p_velocity(model_),
                           model_.spacing(), what_);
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
  if (margin > 0.0 && !initial_motion) {
    Wavefront wf;
    for (const PointSource& s : sources_) wf.sources.push_back(s.position);
    wf.vp_max = max_p_velocity(model_);
    wf.margin = margin * model_.spacing();
    active_.emplace(model_, seeds, &wf);
  } else {
    active_.emplace(model_, seeds);
  }
  if (active_->everything()) all_active_from_ = time();
}

std::optional<double> HpmSimulation::updated_fraction() const {
  if (!model_.parameters().active_region || pml_) return std::nullopt;
  const double all = static_cast<double>(step_) * static_cast<double>(ux_.size());
  return all > 0.0 ? updated_particle_steps_ / all : 1.0;
}

std::size_t HpmSimulation::memory_bytes() const {
  return 6 * sizeof(double) * ux_.size() + scratch_.memory_bytes() +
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
  if (pml_) pml_->reset();
  compute_acceleration(0.0);
  reset_active_region();
}

void HpmSimulation::save_solver_state(StateWriter& w) const {
  std::uint64_t geometry = fnv1a(model_.ref_x.data(), sizeof(double) * model_.size());
  geometry = fnv1a(model_.ref_y.data(), sizeof(double) * model_.size(), geometry);
  geometry = fnv1a(model_.inv_mass.data(), sizeof(double) * model_.size(), geometry);
  w.value("hpm.particles", geometry);
  w.array("hpm.ux", ux_);
  w.array("hpm.uy", uy_);
  w.array("hpm.vx", vx_);
  w.array("hpm.vy", vy_);
  w.array("hpm.ax", ax_);
  w.array("hpm.ay", ay_);
  w.value("hpm.source_work", source_work_);
  w.value("hpm.sponge_loss", sponge_loss_);
  w.value("hpm.updated_particle_steps", updated_particle_steps_);
  w.value("hpm.all_active", all_active_from_.has_value());
  w.value("hpm.all_active_from", all_active_from_.value_or(0.0));
  w.value("hpm.pml", pml_.has_value());
  if (pml_) pml_->save(w);
  w.value("hpm.active_region", active_.has_value());
  if (active_) active_->save(w);
}

void HpmSimulation::load_solver_state(StateReader& r) {
  std::uint64_t geometry = fnv1a(model_.ref_x.data(), sizeof(double) * model_.size());
  geometry = fnv1a(model_.ref_y.data(), sizeof(double) * model_.size(), geometry);
  geometry = fnv1a(model_.inv_mass.data(), sizeof(double) * model_.size(), geometry);
  r.same("hpm.particles", geometry, "the particle set (positions or masses)");
  r.array("hpm.ux", ux_);
  r.array("hpm.uy", uy_);
  r.array("hpm.vx", vx_);
  r.array("hpm.vy", vy_);
  r.array("hpm.ax", ax_);
  r.array("hpm.ay", ay_);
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
}

void HpmSimulation::compute_acceleration(double t) {
  // Every particle (set-up only): the active region starts from the result.
  internal_acceleration(model_, ux_.data(), uy_.data(), ax_.data(), ay_.data(), nullptr, nullptr,
                        0.0, scratch_);
  if (pml_) pml_->correct(ux_.data(), uy_.data(), ax_.data(), ay_.data(), nullptr, nullptr, 0.0);
  apply_sources(t, false);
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
        for (std::ptrdiff_t i = begin[r]; i < end[r]; ++i) {
          vx[i] += half_dt * ax[i];
          vy[i] += half_dt * ay[i];
          ux[i] += dt * vx[i];
          uy[i] += dt * vy[i];
        }
      }
    }
  } else {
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
    }
  }
  if (pml_) pml_->clamp_edge(ux, uy, vx, vy);
  source_work_ += 0.5 * half_dt * (p_before + source_power(t_open));
  ++step_;
  const double t = time();
  const double p_half = source_power(t);
  // a^{n+1} and the closing half kick, fused into the force pass.
  internal_acceleration(model_, ux, uy, ax_.data(), ay_.data(), vx, vy, half_dt, scratch_,
                        Strain::model, active);
  apply_sources(t, true);
  if (pml_) pml_->correct(ux, uy, ax_.data(), ay_.data(), vx, vy, half_dt);
  source_work_ += 0.5 * half_dt * (p_half + source_power(t));
  if (!sponge_.node.empty()) apply_sponge();
  if (active_) {
    updated_particle_steps_ += static_cast<double>(active ? active_->active_particles() : ux_.size());
    if (active) {
      active_->update(ux, uy, vx, vy, ax, ay, t + dt);
      if (active_->everything()) all_active_from_ = t;
    }
  }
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
  const StrainEnergy se = strain_energy(model_, ux_.data(), uy_.data(), scratch_);
  e.elastic = se.elastic;
  e.artificial = se.artificial;
  e.source_work = source_work_;
  e.sponge_loss = sponge_loss_;
  e.balance_exact = !pml_;
  return e;
}

std::vector<ReceiverSample> HpmSimulation::sample_receivers() const {
  std::vector<ReceiverSample> out;
  out.reserve(receiver_coupling_.size());
  for (const PointCoupling& c : receiver_coupling_)
    out.push_back({c.interpolate(vx_.data()), c.interpolate(vy_.data()),
                   c.interpolate(ux_.data()), c.interpolate(uy_.data())});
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
  // The MLS gradient that gives HPM its deformation gradient (hpm.md 2), of the velocity.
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

}  // namespace hpmseis::solver
