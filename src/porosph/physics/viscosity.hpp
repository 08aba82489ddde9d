#pragma once
// Laminar viscous acceleration, Morris, Fox & Zhu (1997), paper eq. 5, evaluated with the
// reference densities n rho0 (incompressible flow; the summation density is noisy near the free
// surface and would make the viscosity there depend on the surface deficit). Wall particles
// show the fluid their no-slip velocity ps.u_wall.

#include "porosph/operators/sph_operators.hpp"
#include "porosph/particles/particle_store.hpp"

namespace porosph {

template <class K>
inline VecD viscous_acceleration_morris1997(const K& k, const PairContext& ctx,
                                            const ParticleStore& ps, std::size_t i, Real nu,
                                            Real rho0, Real eta2) {
  VecD acc{};
  const Real rho_i = ps.n[i] * rho0;
  for_each_neighbor(ctx, i, [&](std::size_t j, const VecD&, Real r) {
    const bool wall = ps.kind[j] == ParticleKind::wall;
    const VecD u_j = wall ? ps.u_wall[j] : ps.u[j];
    const Real rho_j = ps.n[j] * rho0;
    acc += laplacian_morris1997_pair(ps.m[j], nu, rho_i, rho_j, k.F(r), r * r, eta2, ps.u[i] - u_j);
  });
  return acc;
}

}  // namespace porosph
