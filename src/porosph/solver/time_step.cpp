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

}  // namespace porosph
