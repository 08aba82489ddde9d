#include "porosph/solver/time_step.hpp"

#include <algorithm>
#include <cmath>

namespace porosph {

Real stable_time_step(const TimeStepLimits& lim, Real u_max, Real f_max) {
  Real dt = lim.dt_max;
  if (u_max > 0) dt = std::min(dt, lim.cfl * lim.h / u_max);
  if (lim.nu > 0) dt = std::min(dt, 0.125 * lim.h * lim.h / lim.nu);
  if (f_max > 0) dt = std::min(dt, 0.25 * std::sqrt(lim.h / f_max));
  return dt;
}

Real step_towards(Real dt_stable, Real to_go) {
  // A remainder within round-off of a stable step is one step (a fixed dt_max landing on its
  // multiples).
  if (to_go <= dt_stable * (1.0 + 1e-9)) return to_go;
  if (to_go < 1.5 * dt_stable) return 0.5 * to_go;
  return dt_stable;
}

}  // namespace porosph
