#include "solver/common/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::solver {
namespace {

/// The longest run accepted (a guard against a mistyped duration or dt).
constexpr double kMaxSteps = 1e9;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The largest share of the stability limit a scene's time.dt may take (without allow_unstable).
constexpr double kUserDtShare = 0.99;

}  // namespace

SpongeProfile SpongeProfile::for_velocity(double width, double vp) {
  // R = exp(-2/vp int_0^W gamma dx) for the quadratic profile: int = gamma_max W / 3.
  constexpr double kReflection = 1e-3;
  return {width, 3.0 * vp * std::log(1.0 / kReflection) / (2.0 * width)};
}

TimeStepInfo choose_time_step(const TimeSettings& time, const StabilityEstimate& stability,
                              double vp_max, double spacing, const std::string& what) {
  if (!(time.duration > 0.0) || !std::isfinite(time.duration))
    throw InputError("duration = " + num(time.duration) + " s must be > 0");
  if (!(time.safety > 0.0 && time.safety <= 1.0))
    throw InputError("time step safety factor must lie in (0, 1]");
  TimeStepInfo info;
  info.scheme = time.scheme;
  info.stability = stability;
  info.vp_max = vp_max;
  info.spacing = spacing;
  const double limit = stability.dt_limit;
  auto steps_for = [&](double step) {
    const double steps = std::ceil(time.duration / step - 1e-9);
    if (!(steps <= kMaxSteps))
      throw InputError(strprintf(
          "duration = %s s with dt = %s s needs %.3g steps; hpmseis runs at most %.0e steps. "
          "Shorten time.duration",
          num(time.duration).c_str(), num(step).c_str(), steps, kMaxSteps));
    return static_cast<std::size_t>(std::max(1.0, steps));
  };
  const std::size_t default_steps = steps_for(time.safety * limit);
  const double default_dt = time.duration / static_cast<double>(default_steps);
  if (time.dt) {
    const double dt = *time.dt;
    if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError("dt = " + num(dt) + " s must be > 0");
    if (dt > limit && !time.allow_unstable)
      throw InputError(strprintf(
          "dt = %s s exceeds the stability limit %s s of this %s (Courant number %.3g > %.3g; "
          "%s). Remove time.dt to use the default %s s (%.2f of the limit), or set dt <= %s s",
          num(dt).c_str(), num(limit).c_str(), what.c_str(), vp_max * dt / spacing,
          vp_max * limit / spacing, stability.method.c_str(), num(default_dt).c_str(),
          default_dt / limit, num(limit).c_str()));
    // The estimate is the limit to 0.1 % (docs/stability.md): at the limit itself every stress
    // case blew up, at 0.99 of it none did.
    if (dt > kUserDtShare * limit && !time.allow_unstable)
      throw InputError(strprintf(
          "dt = %s s is within %.0f %% of the stability limit %s s of this %s (Courant number "
          "%.3g, limit %.3g): runs that close to the limit blow up (docs/stability.md). Set dt <= "
          "%s s, or remove time.dt to use the default %s s",
          num(dt).c_str(), 100.0 * (1.0 - kUserDtShare), num(limit).c_str(), what.c_str(),
          vp_max * dt / spacing, vp_max * limit / spacing, num(kUserDtShare * limit).c_str(),
          num(default_dt).c_str()));
    info.dt = dt;
    info.user_dt = true;
    info.n_steps = steps_for(dt);
  } else {
    info.dt = default_dt;
    info.n_steps = default_steps;
  }
  info.courant = vp_max * info.dt / spacing;
  return info;
}

Simulation::Simulation(const TimeSettings& settings, std::vector<Receiver> receivers,
                       std::string what)
    : settings_(settings), receivers_(std::move(receivers)), what_(std::move(what)) {
  if (settings.sample_every < 1) throw InputError("receiver sample interval must be >= 1 step");
}

void Simulation::set_output_intervals(int sample_every, int snapshot_every,
                                      bool snapshot_displacement, bool snapshot_div_curl) {
  if (sample_every < 1) throw InputError("receiver sample interval must be >= 1 step");
  if (snapshot_every < 0) throw InputError("snapshot interval must be >= 0 steps");
  settings_.sample_every = sample_every;
  settings_.snapshot_every = snapshot_every;
  settings_.snapshot_displacement = snapshot_displacement;
  settings_.snapshot_div_curl = snapshot_div_curl;
  output_settings_changed();
}

InstabilityLocation Simulation::locate_instability() const {
  // The point with the largest |v| (non-finite counts as the largest).
  const FieldView f = fields();
  InstabilityLocation loc;
  if (f.n == 0 || !f.vx || !f.vy) return loc;
  std::size_t best = 0, n_bad = 0;
  double best_v2 = -1.0;
  for (std::size_t i = 0; i < f.n; ++i) {
    double v2 = f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i];
    if (!std::isfinite(v2)) {
      ++n_bad;
      v2 = INFINITY;
    }
    if (v2 > best_v2) {
      best_v2 = v2;
      best = i;
    }
  }
  double x, y;
  std::string point;
  if (f.layout == FieldView::Layout::grid) {
    const int i = static_cast<int>(best % static_cast<std::size_t>(f.nx));
    const int j = static_cast<int>(best / static_cast<std::size_t>(f.nx));
    x = f.x0 + i * f.h;
    y = f.y0 + j * f.h;
    point = strprintf("grid node (%d, %d) of %d x %d", i, j, f.nx, f.ny);
  } else {
    x = f.ref_x[best];
    y = f.ref_y[best];
    point = strprintf("%s %zu", f.layout == FieldView::Layout::quads ? "mesh node" : "point", best);
  }
  loc.where = strprintf("The largest velocity (%s m/s) is at %s, (%s, %s) m",
                        std::isfinite(best_v2) ? num(std::sqrt(best_v2)).c_str() : "non-finite",
                        point.c_str(), num(x).c_str(), num(y).c_str());
  if (n_bad > 0) loc.where += strprintf("; %zu of the %zu points are non-finite", n_bad, f.n);
  loc.point = static_cast<std::ptrdiff_t>(best);
  return loc;
}

std::string Simulation::blow_up_advice() const {
  InstabilityLocation loc;
  try {
    loc = locate_instability();
  } catch (const std::exception&) {  // a report must not hide the blow-up
  }
  std::string out = loc.where.empty() ? std::string() : loc.where + ". ";
  const double limit = info_.stability.dt_limit, ratio = info_.dt / limit;
  if (info_.user_dt && info_.dt > limit)
    return out + strprintf("The time step %s s from the scene is above the stability limit %s s "
                           "of this %s (Courant %.3g, %.2f of the limit): reduce time.dt to at "
                           "most %s s or remove it to use the default",
                           num(info_.dt).c_str(), num(limit).c_str(), what_.c_str(),
                           info_.courant, ratio, num(limit).c_str());
  if (!loc.advice.empty()) out += loc.advice + ". ";
  if (info_.user_dt)
    return out + strprintf("The time step %s s from the scene (Courant %.3g, %.2f of the "
                           "estimated limit %s s) proved unstable for this %s: reduce time.dt "
                           "(e.g. to %s s) or remove it to use the default",
                           num(info_.dt).c_str(), info_.courant, ratio, num(limit).c_str(),
                           what_.c_str(), num(0.5 * info_.dt).c_str());
  return out + strprintf("The default time step %s s (Courant %.3g, %.2f of the estimated "
                         "limit) proved unstable, so the stability estimate failed for this %s: "
                         "set time.safety = 0.5 to work around it, and please report the scene",
                         num(info_.dt).c_str(), info_.courant, ratio, what_.c_str());
}

void Simulation::save_state(StateWriter& w) const {
  w.text("discretisation", what_);
  w.value("dt", info_.dt);
  w.value("n_steps", static_cast<std::uint64_t>(info_.n_steps));
  w.value("sample_every", settings_.sample_every);
  w.value("snapshot_every", settings_.snapshot_every);
  w.value("energy_every", settings_.energy_every);
  w.value("receivers", static_cast<std::uint64_t>(receivers_.size()));
  w.value("step", static_cast<std::uint64_t>(step_));
  w.value("loop", loop_);
  save_solver_state(w);
}

void Simulation::load_state(StateReader& r, bool extend) {
  std::string what;
  r.text("discretisation", what);
  if (what != what_) r.mismatch("it was written for a " + what + ", this run has a " + what_);
  r.same("dt", info_.dt, "the time step");
  if (extend) {
    std::uint64_t n_steps = 0;
    r.value("n_steps", n_steps);
  } else {
    r.same("n_steps", static_cast<std::uint64_t>(info_.n_steps), "the number of steps");
  }
  r.same("sample_every", settings_.sample_every, "the seismogram sample interval");
  r.same("snapshot_every", settings_.snapshot_every, "the snapshot interval");
  r.same("energy_every", settings_.energy_every, "the energy interval");
  r.same("receivers", static_cast<std::uint64_t>(receivers_.size()), "the number of receivers");
  std::uint64_t step = 0;
  r.value("step", step);
  if (step >= info_.n_steps)
    r.mismatch(strprintf("it holds the state at step %llu; the run has only %zu steps",
                         static_cast<unsigned long long>(step), info_.n_steps));
  r.value("loop", loop_);
  step_ = static_cast<std::size_t>(step);
  load_solver_state(r);
}

RunResult Simulation::run(Observer& observer) {
  using clock = std::chrono::steady_clock;
  RunResult result;
  const std::size_t n_steps = info_.n_steps;
  const std::size_t progress_every = std::max<std::size_t>(1, n_steps / 200);
  LoopState& L = loop_;

  auto observe = [&](auto&& f) {
    const auto t0 = clock::now();
    f();
    result.seconds_observer += seconds_since(t0);
  };
  auto check_samples = [&](const std::vector<ReceiverSample>& s) {
    for (std::size_t r = 0; r < s.size(); ++r)
      if (!std::isfinite(s[r].vx) || !std::isfinite(s[r].vy) || !std::isfinite(s[r].ux) ||
          !std::isfinite(s[r].uy))
        throw RuntimeFailure(strprintf(
            "blow-up at t = %s s (step %zu): receiver '%s' recorded a non-finite value. %s",
            num(time()).c_str(), step_, receivers_[r].name.c_str(), blow_up_advice().c_str()));
  };

  if (!L.started) {
    const EnergyRecord e0 = energy();
    L.h0 = e0.total();
    L.max_scale = std::max(L.h0, 0.0);
    L.started = true;
    observe([&] {
      const auto s = sample_receivers();
      observer.samples(0.0, s);
      observer.energy(e0);
      if (settings_.snapshot_every > 0) observer.snapshot(L.n_snapshot++, fields());
    });
  }
  const double h0 = L.h0;

  // The energy balance and the blow-up guard at this step.
  auto check_energy = [&] {
    const EnergyRecord e = energy();
    const double h = e.total();
    const double scale = std::max({h, std::fabs(e.source_work), h0});
    L.max_scale = std::max(L.max_scale, scale);
    const double err = std::fabs(e.balance() - h0);
    L.max_error = std::max(L.max_error, err);
    L.balance_exact = L.balance_exact && e.balance_exact;
    L.max_work = std::max(L.max_work, std::fabs(e.source_work));
    L.max_energy = std::max(L.max_energy, h);
    observe([&] { observer.energy(e); });
    // The balance H - H0 - W + D is exact up to the integrator's O(dt^2) error, a few 1e-3
    // of the largest energy so far; an unstable mode makes it grow to the size of H itself.
    // With an absorber whose loss is not counted (C-PML), the energy can only stay below
    // what the sources put in: H <= H0 + W up to the O(dt^2) oscillation.
    const bool grew = e.balance_exact ? L.max_scale > 0.0 && err > 0.5 * L.max_scale
                                      : h > 2.0 * (h0 + L.max_work) && h > 0.0;
    if (!std::isfinite(h) || grew)
      throw RuntimeFailure(strprintf(
          "blow-up at t = %s s (step %zu): the energy %s J/m is not explained by the work of "
          "the sources (%s J/m). %s",
          num(time()).c_str(), step_, num(h).c_str(), num(e.source_work).c_str(),
          blow_up_advice().c_str()));
    const std::string warning = check_guards(e);
    if (!warning.empty()) observe([&] { observer.warning(time(), warning); });
  };

  const auto t_start = clock::now();
  while (step_ < n_steps) {
    step();
    const bool last = step_ == n_steps;
    const bool sample = step_ % static_cast<std::size_t>(settings_.sample_every) == 0;
    const bool check = settings_.energy_every > 0 &&
                       step_ % static_cast<std::size_t>(settings_.energy_every) == 0;
    const bool snap = settings_.snapshot_every > 0 &&
                      step_ % static_cast<std::size_t>(settings_.snapshot_every) == 0;
    if (sample) {
      const auto s = sample_receivers();
      check_samples(s);
      observe([&] { observer.samples(time(), s); });
    }
    if (check) check_energy();
    if (snap) observe([&] { observer.snapshot(L.n_snapshot++, fields()); });
    if (step_ % progress_every == 0 || last)
      observe([&] { observer.progress({step_, n_steps, time()}); });
    if (last) {
      // The end always gets an energy check, after the state that a longer run shares.
      observe([&] { observer.final_state(*this); });
      if (!check && settings_.energy_every > 0) check_energy();
      break;
    }
    // A checkpoint holds everything up to and including this step's outputs.
    const bool stop = observer.stop_requested();
    if (stop || observer.checkpoint_due(step_)) observe([&] { observer.checkpoint(*this); });
    if (stop) {
      result.interrupted = true;
      break;
    }
  }
  result.steps_done = step_;
  result.end_time = time();
  result.max_energy = L.max_energy;
  result.energy_balance_error =
      !L.balance_exact ? NAN : L.max_scale > 0.0 ? L.max_error / L.max_scale : 0.0;
  result.seconds_compute = seconds_since(t_start) - result.seconds_observer;
  return result;
}

}  // namespace hpmseis::solver
