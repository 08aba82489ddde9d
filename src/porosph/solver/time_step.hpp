#pragma once
// Adaptive time step (METHOD.md §4 item 5):
//   dt = min( C h / u_max,  0.125 h^2 / nu,  0.25 sqrt(h / |f|_max),  dt_max )

#include "porosph/core/types.hpp"

namespace porosph {

struct TimeStepLimits {
  Real cfl;
  Real h;
  Real nu;
  Real dt_max;
};

/// u_max: largest fluid speed [m/s]; f_max: largest acceleration magnitude [m/s^2].
[[nodiscard]] Real stable_time_step(const TimeStepLimits& lim, Real u_max, Real f_max);

/// The step taken towards a time that must be landed on (an output, probe or end time) `to_go`
/// ahead: the whole remainder where it fits in a stable step, the stable step where at least
/// half a stable step would be left after it, and otherwise half the remainder, so that no step
/// is shorter than half a stable one (while dt_stable holds). Why: a step cut to the sliver left
/// before an output time (2e-7 s after a stable 6.2e-4 s in the fine Liu et al. dam break)
/// makes the density-invariant source (rho0 - rho*) / dt^2 of the PPE enormous, and the run
/// blew up there (docs/reliability.md "Steps landing on output times").
[[nodiscard]] Real step_towards(Real dt_stable, Real to_go);

}  // namespace porosph
