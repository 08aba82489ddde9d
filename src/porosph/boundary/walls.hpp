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

}  // namespace porosph
