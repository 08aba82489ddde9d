#include "porosph/solver/reference_flow.hpp"

#include <algorithm>
#include <limits>

namespace porosph {

namespace {

/// Signed distance to the nearest zone outline (negative inside).
Real zone_distance(const ReferenceFlow& f, const Vec2& x) {
  Real d = std::numeric_limits<Real>::max();
  for (const auto& z : f.porous_zones) d = std::min(d, signed_distance(z.outline, x, f.field));
  return d;
}

/// t of the smoothstep, (d - half_width) / mask_width, unclamped.
Real mask_coordinate(const ReferenceFlow& f, Real d) {
  return (d - f.field.half_width) / f.mask_width;
}

}  // namespace

Real reference_mask(const ReferenceFlow& f, const Vec2& x) {
  if (f.porous_zones.empty()) return 1.0;
  const Real t = std::clamp(mask_coordinate(f, zone_distance(f, x)), 0.0, 1.0);
  return t * t * t * (10.0 + t * (6.0 * t - 15.0));
}

VecD reference_velocity(const ReferenceFlow& f, const Vec2& x, Real n) {
  const Real ut = target_velocity(f.zone, x[1]);
  if (f.porous_zones.empty()) return VecD{{ut / n, 0.0}};
  const Real d = zone_distance(f, x);
  const Real t = mask_coordinate(f, d);
  if (t <= 0) return VecD{};
  if (t >= 1) return VecD{{ut / n, 0.0}};
  // q = (Psi' chi + Psi chi_y, -Psi chi_x), grad chi = 30 t^2 (1 - t)^2 grad d / mask_width;
  // the distance (smooth outside a zone) differentiated by central differences.
  const Real psi = target_stream_function(f.zone, x[1]);
  const Real chi = t * t * t * (10.0 + t * (6.0 * t - 15.0));
  const Real e = 1e-4 * f.mask_width;
  const Real d_x = (zone_distance(f, Vec2{{x[0] + e, x[1]}}) - zone_distance(f, Vec2{{x[0] - e, x[1]}})) / (2 * e);
  const Real d_y = (zone_distance(f, Vec2{{x[0], x[1] + e}}) - zone_distance(f, Vec2{{x[0], x[1] - e}})) / (2 * e);
  const Real slope = 30.0 * t * t * (1.0 - t) * (1.0 - t) / f.mask_width;
  return VecD{{(ut * chi + psi * slope * d_y) / n, -psi * slope * d_x / n}};
}

}  // namespace porosph
