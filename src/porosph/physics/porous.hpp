#pragma once
// Darcy-Forchheimer resistance of a porous zone (METHOD.md §2). Inside a zone the particles move
// with the pore velocity v and feel  -a v - b |v| v  with
//   a = nu n / Kp            (linear, Darcy)
//   b = Cf n^2 / sqrt(Kp)    (nonlinear, Forchheimer)

#include "porosph/core/types.hpp"

namespace porosph {

/// Resistance parameters of one porous zone, in the "direct" form every closure reduces to.
struct PorousZone {
  Real porosity = 1.0;  ///< n_w [-]
  Real kp = 0.0;        ///< permeability Kp [m^2]
  Real cf = 0.0;        ///< Forchheimer coefficient Cf [-]
};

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
