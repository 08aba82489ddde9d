#pragma once
// The projection ISPH time step. Two schemes (numerics.scheme, core/options.hpp):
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

#include <Eigen/Core>

#include "porosph/core/timer.hpp"
#include "porosph/neighbors/cell_list.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/particles/particle_store.hpp"
#include "porosph/solver/ppe.hpp"
#include "porosph/solver/pressure_projection.hpp"
#include "porosph/solver/solver_params.hpp"

namespace porosph {

/// What one step did, for the log and the time series.
struct StepStats {
  Real dt = 0;
  int ppe_iterations = 0;
  Real ppe_residual = 0;
  bool ppe_singular = false;
  std::size_t unknowns = 0;
  std::size_t surface_particles = 0;
  Real max_speed = 0;       ///< after the step [m/s]
  Real max_div_u = 0;       ///< max |div u| over interior fluid particles after the step [1/s]
  Real max_shift = 0;       ///< largest shifting displacement [m]
  InflowSample inflow;      ///< the flow leaving the damping zone (flow.damping_zone only)
  Real drive = 0;           ///< the discharge drive's body force along x of this step [m/s^2]
};

class ProjectionSolver {
 public:
  explicit ProjectionSolver(SolverParams params);

  /// Advances ps by one adaptive step of at most dt_cap; returns what it did.
  /// Throws InstabilityError.
  StepStats step(ParticleStore& ps, Real dt_cap, Real time = 0.0);

  /// The time step the next call of step() will take.
  [[nodiscard]] Real next_dt(const ParticleStore& ps) const;

  [[nodiscard]] const SolverParams& params() const { return p_; }
  [[nodiscard]] const PhaseTimers& timers() const { return timers_; }
  [[nodiscard]] PhaseTimers& timers() { return timers_; }
  [[nodiscard]] const Kernel& kernel() const { return kernel_; }

  /// The solver's only state carried from one step to the next (besides the particles): the
  /// largest fluid acceleration of the last step [m/s^2], which limits the next dt. Saved in
  /// checkpoints and restored on resume.
  [[nodiscard]] Real max_accel() const { return max_accel_; }
  void set_max_accel(Real a) { max_accel_ = a; }
  /// The discharge drive's state (flow.damping_zone.drive_time), also carried step to step and
  /// saved in checkpoints.
  [[nodiscard]] const DischargeDrive& drive() const { return drive_; }
  void set_drive(const DischargeDrive& d) { drive_ = d; }

  /// The PPE solver's state kept over steps (the AMG hierarchy) is dropped: the next step sets
  /// it up afresh. Called at checkpoints and on restore, so that a resumed run repeats the
  /// uninterrupted one bit for bit.
  void reset_solver_state() {
    ppe_solver_.reset_hierarchy();
    projection_.reset();
    pairs_.drop();
    rebuild_due_ = true;
  }
  [[nodiscard]] const PpeSolver& ppe_solver() const { return ppe_solver_; }

  /// Neighbour list at the current positions (rebuilt; no reordering). For diagnostics, probes.
  void refresh_neighbors(const ParticleStore& ps);
  /// With numerics.h_scaling the factors s_i = n_i^-1/2 are refreshed from ps.n here, so a
  /// context always matches the store's current order and porosities. Within a stage of fixed
  /// positions the context carries the stage's pair list (pairs_).
  [[nodiscard]] PairContext pair_context(const ParticleStore& ps) const {
    PairContext ctx = skin_context(ps);
    if (pairs_.serves(ps.r)) ctx.pairs = &pairs_;
    return ctx;
  }
  /// Radius of the neighbour list: the largest pair support plus the skin.
  [[nodiscard]] Real list_radius() const {
    return kernel_support(kernel_) * p_.max_h_scale() + skin_;
  }

 private:
  /// A context on the skin list (no pair list), s_i refreshed as in pair_context().
  [[nodiscard]] PairContext skin_context(const ParticleStore& ps) const {
    PairContext ctx{nl_, p_.periodicity, ps.r, kernel_support(kernel_)};
    if (p_.h_scaling == HScalingKind::porosity) {
      h_scale_.resize(ps.size());
      for_each_particle(ps.size(), [&](std::size_t i) { h_scale_[i] = 1.0 / std::sqrt(ps.n[i]); });
      ctx.scale = &h_scale_;
    }
    return ctx;
  }
  /// Lists the pairs at the current positions for the loops of a stage that does not move
  /// particles (pairs_); every change of positions or neighbour list releases it first
  /// (release_pairs).
  void build_pairs(const ParticleStore& ps);
  /// The pairs at r_n: the last step's list if it still matches, else a new one.
  void resume_or_build_pairs(const ParticleStore& ps);
  /// Ends the pair list's life, checking that the stage left positions and s_i as they were.
  void release_pairs(const ParticleStore& ps);
  void rebuild_neighbors(ParticleStore& ps);
  /// The list is built with a skin; rebuilds it if a particle moved more than half the skin.
  void ensure_neighbors_current(const ParticleStore& ps);
  /// A particle moved more than half the skin since the list was built (or none was built).
  [[nodiscard]] bool neighbors_stale(const ParticleStore& ps) const;
  /// u* = u + dt (forces), drag semi-implicit, the damping zone's relaxation; positions stay.
  void predictor(ParticleStore& ps, Real dt);
  /// r* = r_n + dt u* (wu2020 evaluates the projection at r*).
  void predict_positions(ParticleStore& ps, Real dt);
  /// The stages every scheme starts with: neighbours, dt, porosity at r_n, predictor; returns
  /// dt. Throws InstabilityError when dt falls below dt_min.
  Real begin_step(ParticleStore& ps, Real dt_cap);
  /// The production step (docs/decisions/0010): the stages at r_n.
  StepStats step_production(ParticleStore& ps, Real dt_cap, Real time);
  /// The paper's step (numerics.scheme wu2020): the projection at r*.
  StepStats step_wu2020(ParticleStore& ps, Real dt_cap, Real time);
  /// The stages every scheme shares after the projection: shifting, initial damping,
  /// diagnostics and the discharge drive.
  void finish_step(ParticleStore& ps, Real dt, Real time, StepStats& st);
  /// Smagorinsky eddy viscosity nu_t_ at the current positions and velocities.
  void update_eddy_viscosity(const ParticleStore& ps);
  void density_and_surface(ParticleStore& ps, StepStats& st);
  void assemble_ppe(ParticleStore& ps, Real dt);
  void solve_ppe(ParticleStore& ps, StepStats& st);
  void corrector(ParticleStore& ps, Real dt);
  /// Positions from the corrected velocity, r = r_n + dt (u_n + u) / 2 (paper eq. 19).
  void advance_positions(ParticleStore& ps, Real dt);
  void diagnostics(ParticleStore& ps, StepStats& st);

  SolverParams p_;
  Kernel kernel_;
  Real skin_;
  CellGrid grid_;
  NeighborList nl_;
  PpeSolver ppe_solver_;
  PressureProjection projection_;  ///< the production scheme's projection stage
  PpeSystem ppe_;
  Eigen::VectorXd ppe_x_;
  std::vector<std::int64_t> row_ids_;  ///< particle id of each PPE row (AMG hierarchy reuse)
  std::vector<Real> source_;  ///< PPE right-hand side b_i per particle
  PhaseTimers timers_;
  Real max_accel_ = 0;  ///< largest fluid acceleration of the last step, for the force limit
  DischargeDrive drive_;
  /// Gravity plus the discharge drive: the body force on the water this step.
  [[nodiscard]] VecD body_force() const { return p_.gravity + VecD{{drive_.force, 0.0}}; }
  std::vector<VecD> accel_;
  std::vector<Real> nu_t_;        ///< Smagorinsky eddy viscosity per slot [m^2/s] (this step)
  Real max_nu_t_ = 0;             ///< largest nu_t of the last step, for the viscous dt limit
  mutable std::vector<Real> h_scale_;  ///< s_i of numerics.h_scaling (pair_context)
  std::vector<VecD> r_at_build_;  ///< positions at the last neighbour-list build
  /// The pairs within support at the current positions, for the loops of a stage of fixed
  /// positions: built for the diagnostics at the end of a step, dormant between steps, taken
  /// back by the next step's stages at r_n where nothing it was built from has changed (no
  /// neighbour-list rebuild, the same s_i), live until the positions move (advance_positions).
  PairList pairs_;
  /// The next step re-sorts the store and rebuilds the list whether or not a particle moved
  /// half the skin (the first step, and after reset_solver_state()).
  bool rebuild_due_ = true;
  /// Per slot, the semi-implicit drag factor s_i = 1 / (1 + dt (a_i + b_i |v_i|)) of this step
  /// (1 in clear water and on walls); the corrector scales the pressure acceleration by it, so
  /// that pressure and drag are implicit together (docs/porous.md §5).
  std::vector<Real> drag_scale_;
  /// ps.n and ps.zone of fluid particles from the porosity field at the current positions.
  void update_porosity(ParticleStore& ps) const;
};

}  // namespace porosph
