#pragma once
// Scheme choices shared by the case description (io/) and the numerics (solver/). Plain enums:
// each is turned into a type or a branch outside the hot loops.

#include <cstdint>

namespace porosph {

/// numerics.scheme: the production scheme (solver/pressure_projection.hpp, the default), or
/// wu2020, the paper's own scheme as it states it (Shao & Lo 2003 Laplacian, density-invariant
/// source, symmetric gradient, the projection at r*), kept to compare with
/// (docs/decisions/0010-production-scheme.md, 0014-one-scheme.md).
enum class SchemeKind { production, wu2020 };

enum class KernelKind { cubic_spline, wendland_c2 };
/// Smoothing length per particle: none (h everywhere), or porosity: h_i = h n_i^-1/2, so that
/// h over the local particle spacing dx n^-1/2 is the same in a porous zone as in clear water
/// (docs/porous.md §11); a pair uses the mean of its two factors.
enum class HScalingKind { none, porosity };
/// numerics.porosity_reference: the reference porosity of the summation density (docs/porous.md §12).
enum class PorosityReferenceKind { point, kernel };
/// Turbulence closure: laminar viscosity only, or the sub-particle-scale Smagorinsky eddy
/// viscosity nu_t = (Cs dx)^2 |S| (Shao & Gotoh 2005).
enum class TurbulenceKind { laminar, smagorinsky };
/// Linear solver of the PPE: hypre's BoomerAMG as the preconditioner of PCG (the default), or
/// Jacobi-preconditioned CG (solver/parallel_cg.hpp, Eigen's algorithm, parallel), a check on
/// the first that needs no hypre set-up.
enum class PpeSolverKind { cg_jacobi, amg_pcg };

/// The tangential condition of a wall (walls[].slip), carried by each of its particles
/// (ParticleStore::slip): no_slip, the fluid's velocity vanishes at the wall; free_slip, the wall
/// exerts no tangential shear (boundary/walls.hpp, docs/decisions/0011-free-slip-walls.md).
/// Both hold the normal velocity at zero (no penetration).
enum class WallSlip : std::uint8_t { no_slip = 0, free_slip = 1 };

}  // namespace porosph
