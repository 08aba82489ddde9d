#pragma once
// Darcy-Forchheimer resistance of a porous zone (METHOD.md §2). Inside a zone the particles move
// with the pore velocity v and feel  -a v - b |v| v  with
//   a = nu n / Kp            (linear, Darcy)
//   b = Cf n^2 / sqrt(Kp)    (nonlinear, Forchheimer)

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "porosph/core/types.hpp"

namespace porosph {

/// Outline of a porous zone: a simple polygon, vertices in order, closed implicitly (a box is
/// its four corners). Plain geometry of the solver's own, independent of io/.
struct PorousOutline {
  std::vector<Vec2> vertices;
};

/// Resistance parameters and shape of one porous zone, in the "direct" form every closure
/// reduces to.
struct PorousZone {
  Real porosity = 1.0;    ///< n_w [-]
  Real kp = 0.0;          ///< permeability Kp [m^2]
  Real cf = 0.0;          ///< Forchheimer coefficient Cf [-]
  PorousOutline outline;  ///< where the zone is (empty: nowhere)
};

/// What the porosity field needs besides the zones: the interface half-width and the periodic
/// axes (a zone edge lying on a periodic boundary of the domain is no interface: the zone
/// continues in the next period).
class KernelPorosity;

struct PorosityFieldParams {
  Real half_width = 0.0;                      ///< half the interface layer, dx [m]
  Vec2 lo{};                                  ///< domain bounds [m]
  Vec2 hi{};
  std::array<bool, 2> periodic{false, false};
  /// numerics.porosity_reference kernel: the tables of n_ref (physics/porosity_reference.hpp);
  /// null: n_ref = n.
  std::shared_ptr<const KernelPorosity> kernel_reference;
};

/// Porosity and zone at a point.
struct PorositySample {
  Real n = 1.0;            ///< porosity [-], 1 in clear water
  std::int32_t zone = -1;  ///< zone index where n < 1, else -1
  /// The reference porosity of the summation density, rho* -> n_ref rho0: n, or with
  /// numerics.porosity_reference kernel the kernel average of n (docs/porous.md §12).
  Real n_ref = 1.0;
};

/// Signed distance from x to the outline of a zone [m]: negative inside, positive outside.
/// Edges on a periodic domain boundary are skipped (see PorosityFieldParams).
[[nodiscard]] Real signed_distance(const PorousOutline& o, const Vec2& x,
                                   const PorosityFieldParams& fp);

/// The porosity field n(x) (docs/porous.md §3; Wu et al. 2020 §3.3.2): 1 in clear water, n_w
/// inside zone z, linear in the signed distance d across the interface layer |d| < half_width
/// centred on the zone boundary:  n = 1 + (n_w - 1) t,  t = clamp((half_width - d) /
/// (2 half_width), 0, 1). Where layers of two zones overlap the zone with the larger t wins.
[[nodiscard]] PorositySample porosity_at(const std::vector<PorousZone>& zones, const Vec2& x,
                                         const PorosityFieldParams& fp);

/// Kp and Cf from stone size and porosity: Wu et al. (2020) eq. 12, corrected form of METHOD.md §2
/// (after van Gent 1995 / Liu et al. 1999 / Huang et al. 2003):
///   Kp = 1.643e-7 (d50/d0)^1.57 n^3 / (1-n)^2,  d0 = 0.01 m;   Cf = 100 (d50 sqrt(n/Kp))^-1.5
[[nodiscard]] PorousZone porous_zone_wu2020(Real porosity, Real d50);

/// Kp and Cf equivalent to the Engelund / van Gent resistance in olaFlow's convention:
///   I = alpha (1-n)^2 / n^3 nu / (g d50^2) q + beta (1-n) / n^3 / (g d50) |q| q
/// so that nu/Kp = alpha (1-n)^2 nu / (n^3 d50^2) and Cf/sqrt(Kp) = beta (1-n) / (n^3 d50).
[[nodiscard]] PorousZone porous_zone_engelund(Real porosity, Real d50, Real alpha, Real beta);

/// Linear drag coefficient a [1/s] of a particle of porosity n in zone z.
[[nodiscard]] inline Real darcy_coefficient(const PorousZone& z, Real n, Real nu) {
  return nu * n / z.kp;
}

/// Quadratic drag coefficient b [1/m] of a particle of porosity n in zone z.
[[nodiscard]] inline Real forchheimer_coefficient(const PorousZone& z, Real n) {
  return z.cf * n * n / std::sqrt(z.kp);
}

}  // namespace porosph
