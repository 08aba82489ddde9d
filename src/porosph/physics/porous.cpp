#include "porosph/physics/porous.hpp"

#include "porosph/physics/porosity_reference.hpp"

#include <algorithm>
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

namespace porosph {

namespace {

bool on_periodic_boundary(const Vec2& a, const Vec2& b, const PorosityFieldParams& fp) {
  for (int k = 0; k < 2; ++k) {
    if (!fp.periodic[static_cast<std::size_t>(k)]) continue;
    const Real tol = 1e-9 * (fp.hi[k] - fp.lo[k]);
    for (const Real edge : {fp.lo[k], fp.hi[k]})
      if (std::abs(a[k] - edge) <= tol && std::abs(b[k] - edge) <= tol) return true;
  }
  return false;
}

}  // namespace

Real signed_distance(const PorousOutline& o, const Vec2& x, const PorosityFieldParams& fp) {
  const auto& v = o.vertices;
  if (v.size() < 3) return std::numeric_limits<Real>::infinity();
  bool inside = false;
  Real best = std::numeric_limits<Real>::infinity();
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    // Even-odd rule; a point on the lower/left edge of a box counts as inside.
    const bool crosses = (v[i][1] > x[1]) != (v[j][1] > x[1]);
    if (crosses && x[0] < (v[j][0] - v[i][0]) * (x[1] - v[i][1]) / (v[j][1] - v[i][1]) + v[i][0])
      inside = !inside;
    if (on_periodic_boundary(v[i], v[j], fp)) continue;
    const Vec2 e = v[i] - v[j];
    const Real len2 = norm2(e);
    const Real t = len2 > 0 ? std::clamp(dot(x - v[j], e) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, norm(x - (v[j] + t * e)));
  }
  return inside ? -best : best;
}

PorositySample porosity_at(const std::vector<PorousZone>& zones, const Vec2& x,
                           const PorosityFieldParams& fp) {
  PorositySample s;
  Real t_best = 0;
  for (std::size_t z = 0; z < zones.size(); ++z) {
    if (zones[z].porosity >= 1.0) continue;
    const Real d = signed_distance(zones[z].outline, x, fp);
    const Real t = fp.half_width > 0
                       ? std::clamp((fp.half_width - d) / (2.0 * fp.half_width), 0.0, 1.0)
                       : (d <= 0 ? 1.0 : 0.0);
    if (t > t_best) {
      t_best = t;
      s.zone = static_cast<std::int32_t>(z);
      s.n = 1.0 + (zones[z].porosity - 1.0) * t;
    }
  }
  s.n_ref = fp.kernel_reference ? fp.kernel_reference->at(x, s.n) : s.n;
  return s;
}

}  // namespace porosph
