#pragma once
// The level of the water eta(x) for the hydrostatic split with numerics.ppe.split_level: local
// (docs/decisions/0007-hydrostatic-split.md, "A local level").
//
// The split solves for p' = p - p_h. With a level fixed at its t = 0 height, p_h = rho0 |g|
// (eta0 - y) is the hydrostatic field of a flat surface, and wherever the surface is not flat
// (a wave, the dip over a block) the free-surface particles carry p' = -p_h != 0 and the
// symmetric gradient again acts on a pressure of the size rho0 |g| (eta - eta0). With the
// local level, p_h = rho0 |g| (eta(x) - y) vanishes on the surface that the particles have,
// and its exact gradient puts the surface slope force -|g| eta'(x) into the predictor.
//
// eta(x): the domain (the periodic axis x, or the fluid's extent in x) in bins about 2 dx
// wide; in each bin the highest fluid particle that is not spray (summation density at least
// kSprayDensity n rho0: a particle alone has m W(0) = 0.27 rho0 at h = 1.3 dx, one on a flat
// surface about 0.6 rho0); bins without water take their neighbours' level; then two passes
// of a 1-2-1 filter. Between bin centres a cubic Hermite curve with central-difference
// slopes (Catmull-Rom): C1, and the slope it returns is the exact derivative of the level it
// returns, so that p_h and grad p_h are one field.

#include <vector>

#include "porosph/core/types.hpp"
#include "porosph/neighbors/periodicity.hpp"
#include "porosph/particles/particle_store.hpp"

namespace porosph {

/// The surface layer of the local-level split: p_h = rho0 |g| split_depth(eta - y, layer),
/// with split_depth(d) = d below the layer (d >= layer), 0 above the level (d <= 0) and
/// 2 d^2 / layer - d^3 / layer^2 between, so that p_h is C1 and grad p_h / (rho0 |g|) carries
/// the weight split_weight = d split_depth / dd (0 at the level, up to 4/3 within the layer, 1
/// below it). The water within the layer is computed as without the split (its pressure is
/// the unknown); below it the split removes the hydrostatic pressure exactly (docs/decisions/
/// 0007-hydrostatic-split.md, "A surface layer"). layer = 0: the plain split, d everywhere.
[[nodiscard]] inline Real split_depth(Real d, Real layer) {
  if (layer <= 0 || d >= layer) return d;
  if (d <= 0) return 0;
  return d * d * (2 * layer - d) / (layer * layer);
}
[[nodiscard]] inline Real split_weight(Real d, Real layer) {
  if (layer <= 0 || d >= layer) return 1;
  if (d <= 0) return 0;
  return d * (4 * layer - 3 * d) / (layer * layer);
}

class SurfaceLevel {
 public:
  /// Below this summation density (relative to n rho0) a particle is spray, not the surface.
  static constexpr Real kSprayDensity = 0.45;

  /// eta from the fluid particles of ps (positions r, densities rho, porosities n).
  void update(const ParticleStore& ps, const Periodicity& per, Real dx, Real rho0);
  /// eta(x) [m]; slope = d eta / dx at x.
  [[nodiscard]] Real at(Real x, Real& slope) const;
  [[nodiscard]] bool empty() const { return eta_.empty(); }
  [[nodiscard]] const std::vector<Real>& bins() const { return eta_; }

 private:
  Real x0_ = 0;     ///< left edge of bin 0 [m]
  Real width_ = 0;  ///< bin width [m]
  bool periodic_ = false;
  std::vector<Real> eta_;  ///< level per bin [m]
};

}  // namespace porosph
