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
