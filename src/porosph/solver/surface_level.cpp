#include "porosph/solver/surface_level.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace porosph {

void SurfaceLevel::update(const ParticleStore& ps, const Periodicity& per, Real dx, Real rho0) {
  periodic_ = per.periodic[0];
  Real lo = per.lo[0], hi = per.hi[0];
  if (!periodic_) {
    lo = std::numeric_limits<Real>::infinity();
    hi = -lo;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (ps.kind[i] != ParticleKind::fluid) continue;
      lo = std::min(lo, ps.r[i][0]);
      hi = std::max(hi, ps.r[i][0]);
    }
    if (!(hi > lo)) {  // no water, or a single column
      eta_.clear();
      return;
    }
  }
  const Real length = hi - lo;
  const auto nb = static_cast<std::size_t>(std::max(4.0, std::round(length / (2.0 * dx))));
  x0_ = lo;
  width_ = length / static_cast<Real>(nb);
  const Real none = -std::numeric_limits<Real>::infinity();
  std::vector<Real> eta(nb, none);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    if (ps.rho[i] > 0 && ps.rho[i] < kSprayDensity * ps.n_ref[i] * rho0) continue;
    Real x = ps.r[i][0] - x0_;
    if (periodic_) x -= length * std::floor(x / length);
    const auto k = std::min(nb - 1, static_cast<std::size_t>(std::max(0.0, x / width_)));
    eta[k] = std::max(eta[k], ps.r[i][1]);
  }
  auto index = [&](std::size_t k, int d) -> std::size_t {  // neighbour bin, wrapped or clamped
    const long j = static_cast<long>(k) + d, n = static_cast<long>(nb);
    if (periodic_) return static_cast<std::size_t>((j % n + n) % n);
    return static_cast<std::size_t>(std::clamp(j, 0L, n - 1));
  };
  // Bins without water (a gap in the surface, a dry bin) take their neighbours' level.
  for (std::size_t pass = 0; pass < nb; ++pass) {
    bool empty_left = false;
    std::vector<Real> next = eta;
    for (std::size_t k = 0; k < nb; ++k) {
      if (eta[k] != none) continue;
      const Real a = eta[index(k, -1)], c = eta[index(k, 1)];
      if (a != none && c != none) next[k] = 0.5 * (a + c);
      else if (a != none) next[k] = a;
      else if (c != none) next[k] = c;
      else empty_left = true;
    }
    eta.swap(next);
    if (!empty_left) break;
  }
  if (eta[0] == none) {  // no water at all
    eta_.clear();
    return;
  }
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Real> next(nb);
    for (std::size_t k = 0; k < nb; ++k)
      next[k] = 0.25 * eta[index(k, -1)] + 0.5 * eta[k] + 0.25 * eta[index(k, 1)];
    eta.swap(next);
  }
  eta_ = std::move(eta);
}

Real SurfaceLevel::at(Real x, Real& slope) const {
  slope = 0;
  if (eta_.empty()) return 0;
  const long n = static_cast<long>(eta_.size());
  const Real t = (x - x0_) / width_ - 0.5;  // in bin-centre units
  if (!periodic_ && t <= 0) return eta_.front();  // beyond the outer bin centres: flat
  if (!periodic_ && t >= static_cast<Real>(n - 1)) return eta_.back();
  const Real tk = std::floor(t);
  const Real f = t - tk;
  const long k = static_cast<long>(tk);
  auto e = [&](long j) {
    if (periodic_) return eta_[static_cast<std::size_t>((j % n + n) % n)];
    return eta_[static_cast<std::size_t>(std::clamp(j, 0L, n - 1))];
  };
  const Real e0 = e(k), e1 = e(k + 1);
  const Real m0 = 0.5 * (e1 - e(k - 1)), m1 = 0.5 * (e(k + 2) - e0);  // per bin width
  const Real f2 = f * f, f3 = f2 * f;
  slope = ((6 * f2 - 6 * f) * e0 + (3 * f2 - 4 * f + 1) * m0 + (6 * f - 6 * f2) * e1 +
           (3 * f2 - 2 * f) * m1) / width_;
  return (2 * f3 - 3 * f2 + 1) * e0 + (f3 - 2 * f2 + f) * m0 + (3 * f2 - 2 * f3) * e1 +
         (f3 - f2) * m1;
}

}  // namespace porosph
