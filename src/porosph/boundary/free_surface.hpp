#pragma once
// Free-surface detection by the density threshold of the paper (§3.3.1; Shao & Lo 2003): a fluid
// particle is on the free surface where rho* < threshold * n rho0, and gets the Dirichlet
// condition p = 0 in the pressure Poisson equation.

#include "porosph/particles/particle_store.hpp"

namespace porosph {

/// Sets ps.surface from ps.rho; returns the number of free-surface particles.
std::size_t mark_free_surface(ParticleStore& ps, Real rho0, Real threshold);

}  // namespace porosph
