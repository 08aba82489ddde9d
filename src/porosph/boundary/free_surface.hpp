#pragma once
// Free-surface detection by the density threshold of the paper (§3.3.1; Shao & Lo 2003): a fluid
// particle where rho* < threshold * n rho0 is a candidate, confirmed by the scan region below; a
// surface particle gets a known pressure in the pressure Poisson equation (0 with the paper's
// scheme; decision 0010 item 5 with the production scheme).
//
// With porous zones the solver also asks the kernel sum of the neighbours' reference volumes,
//
//   k_i = sum_j m_j / (n_j rho0) W_ij   (j = i and the walls included),
//
// and flags a particle only where both are short: rho* < threshold n rho0 and k_i < threshold.
// Why: rho* = sum_j m_j W_ij follows the kernel average of the porosity field over the support,
// not n at the particle, so beside a zone's face (n_i = 1, neighbours on the zone's sparser
// lattice at n_j < 1) rho* / (n_i rho0) falls short inside the water wherever the placement
// does not compensate it (0.75-0.77 at the top face of the block of docs/flumes.md at 836830c,
// "Still water around a porous block": p = 0 inside the water). k_i is about 1 there on any lattice
// that tiles its porosity. k_i alone is not enough either: the interface packing
// (physics/packing.hpp) places the layer for rho* = n(x) rho0, not for k_i = 1 (a target the
// solver's sane band on rho* / (n rho0) does not admit at low porosity), and there k_i falls to
// 0.86-0.87 just inside the block's side faces. Wherever n is uniform over the support k_i = rho* /
// (n rho0), the two tests agree and this is the paper's test (clear water never comes here: without
// a zone of n < 1 the solver calls mark_free_surface). At a free surface both fall to about 0.5.
//
// A particle short of density is confirmed as surface only where the scan region of Marrone,
// Colagrossi, Le Touzé & Graziani (2010, J. Comput. Phys. 229, §2.2) holds no neighbour: with
// n_i = -grad C / |grad C| (C = sum_j m_j / (n_j rho0) W_ij over fluid and walls), T = r_i +
// h_i n_i and tau_i normal to n_i, no neighbour j with |r_j - r_i| >= sqrt(2) h_i and
// |r_j - T| < h_i, nor with |r_j - r_i| < sqrt(2) h_i and |n_i . (r_j - T)| + |tau_i . (r_j -
// T)| < h_i: the cone of half-angle 45 degrees along n_i, capped by the circle about T, reaching
// 2 h_i. The density test alone flags the neighbours of a vacancy (rho* = 0.88 rho0 on the
// h = 1.3 dx lattice) and of any gap narrower than the support inside the water, as a zone's
// face off the lattice rows leaves them (1.5-1.9 dx; p = 0 inside the water kicked still water
// to 0.39 m/s in one step); such a particle has water across the gap within its scan region. A
// cavity wider than 2 h_i is surface on its rim, as air there would be. A candidate beside a
// confirmed surface particle is surface too: a void within one support of the free surface is
// open to the air (without this rule a particle two spacings below the surface, where it dips in
// the lee of a block's top edge, expanded to 0.81 n_ref rho0). docs/decisions/0003-free-surface.md.

#include "porosph/kernels/kernel.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/particles/particle_store.hpp"

namespace porosph {

/// Sets ps.surface on the candidates rho* < threshold n rho0 (ps.rho) whose scan region is
/// empty or that have such a neighbour (module comment); returns the number of free-surface
/// particles.
std::size_t mark_free_surface(const Kernel& kernel, const PairContext& ctx, ParticleStore& ps,
                              Real rho0, Real threshold);

/// The same with the candidates rho* < threshold n rho0 and k_i < threshold (module comment;
/// ps.m and ps.n of fluid and walls at the current positions).
std::size_t mark_free_surface_porous(const Kernel& kernel, const PairContext& ctx,
                                     ParticleStore& ps, Real rho0, Real threshold);

}  // namespace porosph
