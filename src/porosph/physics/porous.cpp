#include "porosph/physics/porous.hpp"

#include <cmath>
#include <limits>

namespace porosph {

namespace {
/// A zone of porosity 1 is clear water: no resistance.
PorousZone clear_water() {
  PorousZone z;
  z.porosity = 1.0;
  z.kp = std::numeric_limits<Real>::infinity();
  z.cf = 0.0;
  return z;
}
}  // namespace

PorousZone porous_zone_wu2020(Real porosity, Real d50) {
  constexpr Real d0 = 0.01;
  const Real n = porosity;
  if (n >= 1.0) return clear_water();
  PorousZone z;
  z.porosity = n;
  z.kp = 1.643e-7 * std::pow(d50 / d0, 1.57) * n * n * n / ((1.0 - n) * (1.0 - n));
  z.cf = 100.0 * std::pow(d50 * std::sqrt(n / z.kp), -1.5);
  return z;
}

PorousZone porous_zone_engelund(Real porosity, Real d50, Real alpha, Real beta) {
  const Real n = porosity;
  if (n >= 1.0) return clear_water();
  PorousZone z;
  z.porosity = n;
  z.kp = n * n * n * d50 * d50 / (alpha * (1.0 - n) * (1.0 - n));
  z.cf = beta * (1.0 - n) / (n * n * n * d50) * std::sqrt(z.kp);
  return z;
}

}  // namespace porosph
