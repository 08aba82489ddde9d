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

}  // namespace porosph
