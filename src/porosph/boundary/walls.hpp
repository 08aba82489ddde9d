#pragma once
// Fixed dummy wall particles (paper §3.3.3, METHOD.md §5).
//
// No-slip: the velocity a wall particle shows the fluid in the viscous term is the extrapolated
// fluid velocity mirrored through the wall, u_w = 2 u_wall - sum_f u_f W_wf / sum_f W_wf with
// u_wall = 0 for fixed walls (Adami, Hu & Adams 2012, eq. 22-23). Wall particles without fluid
// neighbours show zero velocity.

#include "porosph/kernels/kernel.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/particles/particle_store.hpp"

namespace porosph {

/// Fills ps.u_wall for every wall particle from the fluid velocities at the current positions.
void extrapolate_wall_velocity(const Kernel& kernel, const PairContext& ctx, ParticleStore& ps);

/// Replaces the pressure of every wall particle by the fluid pressure extrapolated to it with
/// the hydrostatic correction, Adami, Hu & Adams (2012) eq. 27 for a wall at rest:
///   p_w = sum_f (p_f + rho0 g . (r_w - r_f)) W_wf / sum_f W_wf,   clamped at p_w >= 0.
/// The PPE solution on the wall particles carries the no-penetration jump; the corrector needs
/// instead a pressure that continues the fluid's smoothly into the wall (no kink at the wall, so
/// the gradient at the first fluid rows is that of the fluid). Negative values, which occur on
/// wall particles above the free surface, would pull fluid onto the wall and are clamped.
void extrapolate_wall_pressure(const Kernel& kernel, const PairContext& ctx, ParticleStore& ps,
                               Real rho0, const VecD& gravity);

}  // namespace porosph
