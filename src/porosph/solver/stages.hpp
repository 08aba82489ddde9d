#pragma once
// The stages of a time step (docs/architecture.md, "The step"). ProjectionSolver chooses the
// sequence once, from the case: the scheme, the turbulence model, shifting, the damping zone.
// A stage owns the state it keeps and takes what one step shares through StepData; no stage
// tests a case option inside a particle or pair loop.
//
//   production (docs/decisions/0010):  Predictor, [DampingZoneRelaxation], DensityAndSurface,
//                                       Projection, AdvancePositions (symplectic)
//   wu2020 (the paper, METHOD.md §4):  Predictor, [DampingZoneRelaxation], PredictPositions,
//                                       DensityAndSurface, ShaoLoPressure, AdvancePositions (mean)
//   then, in both:                     [Shifting], [InitialDamping], Diagnostics, [DischargeDrive]

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "porosph/core/timer.hpp"
#include "porosph/particles/particle_store.hpp"
#include "porosph/physics/damping_zone.hpp"
#include "porosph/solver/ppe.hpp"
#include "porosph/solver/pressure_projection.hpp"
#include "porosph/solver/solver_params.hpp"
#include "porosph/solver/step_neighbors.hpp"

namespace porosph {

/// What one step did, for the log and the time series.
struct StepStats {
  Real dt = 0;
  int ppe_iterations = 0;
  Real ppe_residual = 0;
  bool ppe_singular = false;
  std::size_t unknowns = 0;
  std::size_t surface_particles = 0;
  Real max_speed = 0;   ///< after the step [m/s]
  Real max_div_u = 0;   ///< max |div u| over interior fluid particles after the step [1/s]
  Real max_shift = 0;   ///< largest shifting displacement [m]
  InflowSample inflow;  ///< the flow leaving the damping zone (flow.damping_zone only)
  Real drive = 0;       ///< the discharge drive's body force along x of this step [m/s^2]
};

/// What the stages of one step share.
struct StepData {
  ParticleStore& ps;
  StepNeighbors& neighbors;
  PhaseTimers& timers;
  Real dt;
  Real time;  ///< at the start of the step [s]
  VecD body;  ///< gravity plus the discharge drive's force [m/s^2]
  StepStats& stats;
  /// The predictor's semi-implicit drag factor per slot (Predictor::drag_scale).
  const std::vector<Real>* drag_scale = nullptr;
};

class Stage {
 public:
  virtual ~Stage() = default;
  virtual void run(StepData& d) = 0;
  /// The next step starts afresh (checkpoint, restore): what a stage keeps over steps for
  /// speed only (an AMG hierarchy) is dropped, so that a resumed run repeats the straight one.
  virtual void reset() {}
};

/// ps.n, ps.n_ref and ps.zone of fluid particles from the porosity field at the current
/// positions (nothing without zones).
void update_porosity(const SolverParams& p, ParticleStore& ps);

/// "quantity (x, y)" of the first non-finite persistent field of slot i, or "".
[[nodiscard]] std::string non_finite_field(const ParticleStore& ps, std::size_t i);

/// u* = s (u_n + dt f), f = body + nu lap u (Morris et al. 1997; with the Smagorinsky model
/// nu + nu_t), s = 1 / (1 + dt (a + b |u_n|)) the semi-implicit Darcy-Forchheimer factor
/// (METHOD.md §2; 1 in clear water). Saves r_n, u_n; positions stay.
class Predictor final : public Stage {
 public:
  Predictor(const SolverParams& p, const Kernel& kernel);
  void run(StepData& d) override;
  /// The largest eddy viscosity of the last step, for the viscous limit of dt (0: laminar).
  [[nodiscard]] Real max_nu_t() const { return max_nu_t_; }

 private:
  void update_eddy_viscosity(const ParticleStore& ps, const PairContext& ctx);

  const SolverParams& p_;
  const Kernel& kernel_;
  bool turbulent_;
  std::vector<VecD> force_;  ///< f per slot
  std::vector<Real> nu_t_;   ///< Smagorinsky eddy viscosity per slot [m^2/s]
  Real max_nu_t_ = 0;
  std::vector<Real> drag_scale_;
};

/// The damping zone of a periodic flume (physics/damping_zone.hpp): the relaxation toward the
/// inflow profile becomes part of the predicted velocity, so the projection makes it
/// divergence-free. It acts on u_n, not on u*: relaxing u* would also damp this step's gravity
/// increment g dt inside the zone, a rotational forcing (the relaxation varies along x) that
/// the projection cannot remove and that stirs the water at the zone's ends
/// (docs/decisions/0005-damping-zone.md).
class DampingZoneRelaxation final : public Stage {
 public:
  explicit DampingZoneRelaxation(const DampingZoneParams& z) : z_(z) {}
  void run(StepData& d) override;

 private:
  const DampingZoneParams& z_;
};

/// Summation density rho* of the fluid (n rho0 on walls) and the free surface where rho* falls
/// below the threshold (boundary/free_surface.hpp): with porous zones where both rho* and the
/// kernel sum of reference volumes are short, as rho* alone is short inside the water beside a
/// zone's face.
class DensityAndSurface final : public Stage {
 public:
  DensityAndSurface(const SolverParams& p, const Kernel& kernel);
  void run(StepData& d) override;

 private:
  const SolverParams& p_;
  const Kernel& kernel_;
  bool porous_;
};

/// The production scheme's pressure projection at r_n (solver/pressure_projection.hpp): ps.p,
/// and v_{n+1} into ps.u. Throws InstabilityError if the solve fails.
class Projection final : public Stage {
 public:
  Projection(const SolverParams& p, const Kernel& kernel);
  void run(StepData& d) override;
  void reset() override { projection_.reset(); }

 private:
  const SolverParams& p_;
  const Kernel& kernel_;
  VecD gravity_split_;
  bool kernel_reference_;
  PressureProjection projection_;
};

/// r* = r_n + dt u* and the porosity there (the paper evaluates its projection at r*).
class PredictPositions final : public Stage {
 public:
  explicit PredictPositions(const SolverParams& p) : p_(p) {}
  void run(StepData& d) override;

 private:
  const SolverParams& p_;
};

/// The paper's pressure step at r* (Shao & Lo 2003; METHOD.md §4, eq. 16-18):
/// div(grad p / rho) = (n rho0 - rho*) / (n rho0 dt^2) with the walls in the system, then
/// u = u* - dt s grad p / rho* with the symmetric gradient. Throws InstabilityError if the solve
/// fails.
class ShaoLoPressure final : public Stage {
 public:
  ShaoLoPressure(const SolverParams& p, const Kernel& kernel);
  void run(StepData& d) override;
  void reset() override { solver_.reset_hierarchy(); }

 private:
  void assemble(StepData& d);
  void solve(StepData& d);
  void correct(StepData& d);

  const SolverParams& p_;
  const Kernel& kernel_;
  PpeSolver solver_;
  PpeSystem ppe_;
  Eigen::VectorXd x_;
  std::vector<std::int64_t> row_ids_;  ///< particle id of each PPE row (AMG hierarchy reuse)
  std::vector<Real> source_;           ///< right-hand side b_i per slot
};

/// r_{n+1} = r_n + dt ((1 - w) u_{n+1} + w u_n); the acceleration (u_{n+1} - u_n) / dt of the
/// step bounds the next dt (the force limit). The production scheme takes w = 0: its pressure is
/// a force of the positions at the start of the step, so the step is symplectic Euler, which
/// keeps an oscillation's energy; the paper's w = 1/2 (eq. 19) with that force is the explicit
/// Taylor step, whose standing wave grows 6-8 % a period at dt = 0.004 s (docs/decisions/0010).
class AdvancePositions final : public Stage {
 public:
  AdvancePositions(const Periodicity& per, Real weight_old) : per_(per), w_(weight_old) {}
  void run(StepData& d) override;
  /// The largest fluid acceleration of the last step [m/s^2]: the one state of the step that
  /// a checkpoint must carry (it limits the next dt).
  [[nodiscard]] Real max_accel() const { return max_accel_; }
  void set_max_accel(Real a) { max_accel_ = a; }

 private:
  const Periodicity& per_;
  Real w_;
  std::vector<VecD> accel_;
  Real max_accel_ = 0;
};

/// Particle shifting (Lind et al. 2012, tangential at the free surface) at r_{n+1}, on a pair
/// list of its own, released before the particles move.
class Shifting final : public Stage {
 public:
  Shifting(const SolverParams& p, const Kernel& kernel) : p_(p), kernel_(kernel) {}
  void run(StepData& d) override;

 private:
  const SolverParams& p_;
  const Kernel& kernel_;
};

/// The initial damping of numerics.damping (velocities times exp(-dt / T) while t < its
/// duration), which lets a case settle from its start.
class InitialDamping final : public Stage {
 public:
  InitialDamping(Real duration, Real timescale) : duration_(duration), timescale_(timescale) {}
  void run(StepData& d) override;

 private:
  Real duration_;
  Real timescale_;
};

/// At r_{n+1}: the velocity divergence (ps.div_u), the largest speed and divergence, and the
/// checks that stop a run going unstable (non-finite fields, a particle out of the domain, a
/// density out of the sane band). Builds the pair list the next step's stages at r_n take back.
class Diagnostics final : public Stage {
 public:
  Diagnostics(const SolverParams& p, const Kernel& kernel) : p_(p), kernel_(kernel) {}
  void run(StepData& d) override;

 private:
  const SolverParams& p_;
  const Kernel& kernel_;
};

/// The discharge drive of a periodic flume (docs/decisions/0008): samples the flow leaving the
/// damping zone and sets the body force of the next step by its PI law.
class DischargeDriveStage final : public Stage {
 public:
  DischargeDriveStage(const DampingZoneParams& z, const SolverParams& p) : z_(z), p_(p) {}
  void run(StepData& d) override;
  /// The drive's state, carried from step to step and saved in checkpoints.
  [[nodiscard]] const DischargeDrive& drive() const { return drive_; }
  void set_drive(const DischargeDrive& d) { drive_ = d; }

 private:
  const DampingZoneParams& z_;
  const SolverParams& p_;
  DischargeDrive drive_;
};

}  // namespace porosph
