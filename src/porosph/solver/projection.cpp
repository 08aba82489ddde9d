#include "porosph/solver/projection.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <utility>

#include "porosph/core/error.hpp"
#include "porosph/solver/time_step.hpp"

namespace porosph {

namespace {

/// Largest speed over fluid particles (0 if none).
Real max_fluid_speed(const ParticleStore& ps) {
  Real m = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.kind[i] == ParticleKind::fluid) m = std::max(m, norm(ps.u[i]));
  return m;
}

/// Why the stable time step fell below dt_min: a non-finite field, or the fastest particle and
/// the force bound that set it.
std::string dt_limit_message(const ParticleStore& ps, const SolverParams& p, Real max_accel,
                             Real dt) {
  std::string msg =
      fmt::format("time step {:.3e} s fell below numerics.dt_min {:.3e} s", dt, p.dt_min);
  std::size_t fastest = ps.size();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    const std::string bad = non_finite_field(ps, i);
    if (!bad.empty())
      return msg + fmt::format(": particle id {} has a non-finite {}", ps.id[i], bad);
    if (fastest == ps.size() || norm(ps.u[i]) > norm(ps.u[fastest])) fastest = i;
  }
  msg += fmt::format(
      ": body force |g| = {:.4g} m/s^2, largest acceleration of the last step "
      "{:.4g} m/s^2",
      norm(p.gravity), max_accel);
  if (fastest < ps.size())
    msg += fmt::format(", fastest particle id {} at ({:.6g}, {:.6g}) with speed {:.4g} m/s",
                       ps.id[fastest], ps.r[fastest][0], ps.r[fastest][1], norm(ps.u[fastest]));
  return msg;
}

/// Appends a stage to the step and returns it, for the solver to keep a view of it.
template <class S, class... Args>
S* add_stage(std::vector<std::unique_ptr<Stage>>& stages, Args&&... args) {
  auto stage = std::make_unique<S>(std::forward<Args>(args)...);
  S* view = stage.get();
  stages.push_back(std::move(stage));
  return view;
}

}  // namespace

ProjectionSolver::ProjectionSolver(SolverParams params)
    : p_(std::move(params)), kernel_(p_.make_kernel()), neighbors_(p_, kernel_, timers_) {
  // The step, chosen once (stages.hpp lists both sequences).
  predictor_ = add_stage<Predictor>(stages_, p_, kernel_);
  if (p_.damping_zone.enabled) add_stage<DampingZoneRelaxation>(stages_, p_.damping_zone);
  if (p_.scheme == SchemeKind::production) {
    add_stage<DensityAndSurface>(stages_, p_, kernel_);
    add_stage<Projection>(stages_, p_, kernel_);
    advance_ = add_stage<AdvancePositions>(stages_, p_.periodicity, 0.0);
  } else {
    add_stage<PredictPositions>(stages_, p_);
    add_stage<DensityAndSurface>(stages_, p_, kernel_);
    add_stage<ShaoLoPressure>(stages_, p_, kernel_);
    advance_ = add_stage<AdvancePositions>(stages_, p_.periodicity, 0.5);
  }
  if (p_.shifting) add_stage<Shifting>(stages_, p_, kernel_);
  if (p_.damping_duration > 0)
    add_stage<InitialDamping>(stages_, p_.damping_duration, p_.damping_timescale);
  add_stage<Diagnostics>(stages_, p_, kernel_);
  if (p_.damping_zone.enabled)
    drive_ = add_stage<DischargeDriveStage>(stages_, p_.damping_zone, p_);
}

Real ProjectionSolver::next_dt(const ParticleStore& ps) const {
  const Real f_max = std::max(norm(p_.gravity), max_accel());
  return stable_time_step(TimeStepLimits{p_.cfl, p_.h, p_.nu + predictor_->max_nu_t(), p_.dt_max},
                          max_fluid_speed(ps), f_max);
}

void ProjectionSolver::reset_solver_state() {
  for (auto& stage : stages_) stage->reset();
  neighbors_.reset();
  steps_since_reset_ = 0;
}

Real ProjectionSolver::begin_step(ParticleStore& ps, Real dt_cap) {
  neighbors_.begin_step(ps);
  const Real dt_stable = next_dt(ps);
  if (!(dt_stable >= p_.dt_min))
    throw InstabilityError(dt_limit_message(ps, p_, max_accel(), dt_stable));
  const Real dt = step_towards(dt_stable, dt_cap);
  update_porosity(p_, ps);  // n(r_n) for the drag of the predictor
  // Positions, neighbour list and porosities stay as they are now until the positions move.
  neighbors_.resume_or_build_pairs(ps);
  return dt;
}

StepStats ProjectionSolver::step(ParticleStore& ps, Real dt_cap, Real time) {
  try {
    if (steps_since_reset_ >= kStepsPerRenewal) reset_solver_state();
    StepStats st;
    st.dt = begin_step(ps, dt_cap);
    StepData d{ps, neighbors_, timers_, st.dt, time, body_force(), st};
    for (const auto& stage : stages_) stage->run(d);
    neighbors_.suspend_pairs(ps);
    ++steps_since_reset_;
    return st;
  } catch (...) {
    neighbors_.drop_pairs();  // a step that failed midway leaves no list live for whoever goes on
    throw;
  }
}

}  // namespace porosph
