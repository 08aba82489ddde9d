#pragma once
// The projection ISPH time step: a short orchestration of stages (solver/stages.hpp), chosen
// once from the case. Two schemes (numerics.scheme, core/options.hpp):
//
// production (docs/decisions/0010-production-scheme.md), every stage at r_n:
//   1. predictor  v* = s (v + dt f)   (s the semi-implicit drag factor), positions kept
//   2. density    rho* by summation; free surface where rho* < thr n rho0
//   3. projection L_k p = rho0 L_k phi + (rho0/dt) D(n v*_rest)  (solver/pressure_projection.hpp),
//                 v = v* - (dt s / rho0) G p
//   4. positions  r = r_n + dt v;  particle shifting (Lind et al. 2012)
//
// wu2020, the paper's scheme as it states it (METHOD.md §4, Shao & Lo 2003):
//   1. predictor  u* = u + dt (g + nu lap u - drag),  r* = r + dt u*          (eq. 13-15)
//   2. density    rho* by summation at r*; free surface where rho* < thr n rho0
//   3. PPE        div(grad p / rho) = (n rho0 - rho*) / (n rho0 dt^2)        (eq. 16)
//   4. corrector  u = u* - dt grad p / rho*,  r = r_n + dt (u_n + u) / 2     (eq. 17-19)

#include <memory>
#include <vector>

#include "porosph/core/timer.hpp"
#include "porosph/particles/particle_store.hpp"
#include "porosph/solver/solver_params.hpp"
#include "porosph/solver/stages.hpp"
#include "porosph/solver/step_neighbors.hpp"

namespace porosph {

class ProjectionSolver {
 public:
  explicit ProjectionSolver(SolverParams params);
  // The stages keep references to the parameters, the kernel and the timers.
  ProjectionSolver(const ProjectionSolver&) = delete;
  ProjectionSolver& operator=(const ProjectionSolver&) = delete;

  /// Advances ps by one adaptive step of at most dt_cap; returns what it did.
  /// Throws InstabilityError.
  StepStats step(ParticleStore& ps, Real dt_cap, Real time = 0.0);

  /// The time step the next call of step() will take.
  [[nodiscard]] Real next_dt(const ParticleStore& ps) const;

  [[nodiscard]] const SolverParams& params() const { return p_; }
  [[nodiscard]] const PhaseTimers& timers() const { return timers_; }
  [[nodiscard]] PhaseTimers& timers() { return timers_; }
  [[nodiscard]] const Kernel& kernel() const { return kernel_; }

  /// The solver's state carried from one step to the next (besides the particles), saved in
  /// checkpoints and restored on resume: the largest fluid acceleration of the last step
  /// [m/s^2], which limits the next dt, ...
  [[nodiscard]] Real max_accel() const { return advance_->max_accel(); }
  void set_max_accel(Real a) { advance_->set_max_accel(a); }
  /// ... and the discharge drive's state (flow.damping_zone.drive_time; zero without one).
  [[nodiscard]] const DischargeDrive& drive() const {
    return drive_ != nullptr ? drive_->drive() : no_drive_;
  }
  void set_drive(const DischargeDrive& d) {
    if (drive_ != nullptr) drive_->set_drive(d);
  }

  /// What the stages keep over steps for speed only is dropped (the AMG hierarchy, the pair
  /// list) and the next step re-sorts the store: it starts afresh. Called at checkpoints, output
  /// times and on restore, and by step() itself every kStepsPerRenewal steps, so that a run
  /// resumed from a checkpoint written at any of these repeats the uninterrupted one bit for
  /// bit.
  void reset_solver_state();
  /// The next step starts afresh (reset_solver_state), in the straight run as in one resumed
  /// here: where an interrupted run may stop and checkpoint (app/runner.cpp).
  [[nodiscard]] bool starts_afresh() const {
    return steps_since_reset_ == 0 || steps_since_reset_ >= kStepsPerRenewal;
  }
  /// Steps after which step() renews the state kept for speed: the AMG hierarchy serves at most
  /// this many solves, and an interrupt waits at most this many steps for a point to stop at.
  static constexpr int kStepsPerRenewal = 20;

  /// Neighbour list at the current positions (rebuilt; no reordering). For diagnostics, probes.
  void refresh_neighbors(const ParticleStore& ps) { neighbors_.refresh(ps); }
  /// The neighbours at the current positions (StepNeighbors::pair_context).
  [[nodiscard]] PairContext pair_context(const ParticleStore& ps) const {
    return neighbors_.pair_context(ps);
  }
  /// Radius of the neighbour list: the largest pair support plus the skin.
  [[nodiscard]] Real list_radius() const { return neighbors_.list_radius(); }

 private:
  /// Neighbours and dt of the step: throws InstabilityError when dt falls below dt_min.
  Real begin_step(ParticleStore& ps, Real dt_cap);
  /// Gravity plus the discharge drive: the body force on the water this step.
  [[nodiscard]] VecD body_force() const { return p_.gravity + VecD{{drive().force, 0.0}}; }

  SolverParams p_;
  Kernel kernel_;
  PhaseTimers timers_;
  StepNeighbors neighbors_;
  /// The step: the stages in their order.
  std::vector<std::unique_ptr<Stage>> stages_;
  // Stages whose state the solver reads (owned by stages_).
  const Predictor* predictor_ = nullptr;
  AdvancePositions* advance_ = nullptr;
  DischargeDriveStage* drive_ = nullptr;  ///< null without a damping zone
  DischargeDrive no_drive_;
  int steps_since_reset_ = 0;  ///< steps since reset_solver_state()
};

}  // namespace porosph
