#pragma once
// Fickian particle shifting, Lind, Xu, Stansby & Rogers (2012), option (off in the paper's
// scheme). dr_i = -D grad C_i with D = A h |u|_max dt and
//   grad C_i = sum_j V_j (1 + R (W_ij / W(dx))^4) grad_i W_ij,  R = 0.2
// (the tensile correction of Monaghan 2000 as used by Lind et al.), with the reference volumes
// V_j = m_j / (n_j rho0): C is then the number density relative to n(x) / dx^2, 1 in clear water
// and inside a porous zone alike, and shifting evens out particles toward n(x) / dx^2 (Lind et
// al.'s incompressible V_j = m_j / rho0 where n = 1; the summation volume m_j / rho*_j would make
// C a Shepard sum, near 1 however compressed the particles are). Free-surface particles are
// not shifted; their neighbours are shifted only tangentially to the surface (normal removed).
// Velocities are corrected to the shifted position by a first-order Taylor expansion.

#include "porosph/kernels/kernel.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/particles/particle_store.hpp"

namespace porosph {

struct ShiftingParams {
  Real dx;
  Real diffusion;     ///< D [m^2]
  Real max_fraction;  ///< cap on |dr| as a fraction of dx
  Real rho0;          ///< reference density [kg/m^3]
};

/// One shifting step measured at the current positions, per slot (0 where not shifted).
struct Shift {
  std::vector<VecD> dr;  ///< displacement [m]
  std::vector<VecD> du;  ///< Taylor correction of the velocity to the shifted position [m/s]
};

/// The shift of every fluid particle, V_j = m_j / (n_j rho0); moves nothing, so that all its
/// pair loops run at the positions of ctx.
Shift shifting_lind2012(const Kernel& kernel, const PairContext& ctx, const ParticleStore& ps,
                        const ShiftingParams& params);

/// Moves the fluid particles by the shift (positions wrapped, velocities corrected).
/// Returns the largest shift [m].
Real apply_shift(const Shift& shift, const Periodicity& per, ParticleStore& ps);

/// Shifts fluid particles in place (positions and velocities): shifting_lind2012, then
/// apply_shift. Returns the largest shift [m].
Real apply_shifting_lind2012(const Kernel& kernel, const PairContext& ctx, ParticleStore& ps,
                             const ShiftingParams& params);

}  // namespace porosph
