#pragma once
// The consistent (exact) projection: the pressure Poisson operator is the product of the very
// discrete divergence and gradient that the corrector uses, A = D G, so that after the corrector
// the discrete divergence of the velocity vanishes on every interior particle.
//
// Why: with the Shao & Lo (2003) Laplacian L and a separate SPH gradient G, L != D G near free
// surfaces and walls. An error mode for which D G / L > 2 is amplified at every step, however
// small dt is (smaller steps: faster growth in time), which shows in a still tank as a noise
// that grows without bound. With A = D G the velocity update is a projection (eigenvalues 0 and
// 1) and cannot amplify anything. docs/decisions/0002-consistent-projection.md has the
// derivation and the measurements.
//
// Operators (notation of docs/notation.md, V_j = m_j / rho_j):
//   gradient  (G p)_i = B_i^-1 sum_j V_j (p_j - p_i) grad_i W_ij / rho_i      (renormalised
//             difference form, Bonet & Lok 1999: exact for linear p, also at the free surface)
//   divergence (D u)_i = -(1/rho_i) sum_j m_j u_ij . grad_i W_ij, with u_ij = (u_i . n_w) n_w
//             for a wall neighbour w (only the normal velocity counts: no penetration)
//   wall pressure p_w = sum_f a_wf p_f + b_w,  a_wf = W_wf / sum_f W_wf,
//             b_w = rho0 g . sum_f a_wf (r_w - r_f)   (Adami et al. 2012, wall at rest)
// Unknowns are the interior fluid pressures; free-surface particles hold p = 0; the walls are
// eliminated through their extrapolation, so G maps interior pressures to all fluid particles
// with an affine part c from the b_w.

#include <Eigen/Sparse>
#include <cstdint>
#include <vector>

#include "porosph/kernels/kernel.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/particles/particle_store.hpp"

namespace porosph {

struct ConsistentSystem {
  std::vector<std::int32_t> fluid_of;      ///< slot -> fluid index (-1 if wall)
  std::vector<std::int32_t> unknown_of;    ///< slot -> unknown index (-1 if not an unknown)
  std::vector<std::size_t> slot_of_fluid;  ///< fluid index -> slot
  std::vector<std::size_t> slot_of_unknown;
  Eigen::SparseMatrix<double, Eigen::RowMajor> G;  ///< (2 n_fluid) x n_unknown [1/(kg/m^3 m)]
  Eigen::VectorXd c;                               ///< (2 n_fluid): G's affine part
  Eigen::VectorXd s;  ///< (2 n_fluid): drag factor S of the corrector u = u* - dt S (G p + c)
  /// Per fluid particle, the weight V_f of the inner product: D = G^T V (not stored; m_f for
  /// the symmetric gradient, m_f / rho_f for the difference form).
  Eigen::VectorXd vol;
  Eigen::SparseMatrix<double, Eigen::RowMajor> A;  ///< D S G (+ the wall penalty)
  Eigen::VectorXd rhs;
  Eigen::VectorXd penalty_rhs;  ///< right-hand side part of the wall regularisation
  bool singular = false;  ///< no Dirichlet particle: pressure defined up to a constant
  /// Wall extrapolation, per wall slot: (fluid slot, weight) pairs and the constant b_w.
  std::vector<std::vector<std::pair<std::size_t, Real>>> wall_weights;
  std::vector<Real> wall_constant;
};

struct ConsistentInput {
  const ParticleStore& ps;  ///< rho, surface, normal, n current; u holds u*
  const PairContext& ctx;
  const Kernel& kernel;
  Real rho0;
  VecD gravity;
  /// true: wet wall particles are unknowns of the projection (their pressures enforce no
  /// penetration); false: walls carry the fluid pressure extrapolated (Adami et al. 2012).
  bool walls_solved = true;
  /// Gradient: the symmetric form of the paper (eq. 3), adjoint to the difference divergence in
  /// the mass inner product; false: the renormalised difference form (adjoint in volumes).
  bool symmetric = true;
  /// Weight of the wall regularisation relative to the mean diagonal of D G.
  Real wall_penalty = 0.1;
  /// Per slot, the semi-implicit drag factor s_i of the step (docs/porous.md §5); the corrector
  /// is u = u* - dt S (G p + c), so A = D S G. nullptr: S = I.
  const std::vector<Real>* drag_scale = nullptr;
  /// Per slot, the known pressure of the free-surface particles (nullptr: 0). Non-zero with
  /// the hydrostatic split (numerics.ppe.hydrostatic_split), where the unknown is the pressure
  /// less the hydrostatic field, p' = p - p_h, and p = 0 on the surface reads p' = -p_h.
  const std::vector<Real>* dirichlet = nullptr;
  /// With the split: p_h per slot (fluid and wall) and the gravity it balances. The row of a
  /// free-surface particle then acts on the full pressure p = p' + p_h with the full gravity,
  /// a_i = g_s - (G p')_i - (G p_h)_i: exactly the unsplit row. A surface particle's support is
  /// one-sided, so its discrete (G p_h)_i is not -g_s: an isolated particle (no neighbour)
  /// would otherwise fall without gravity (docs/decisions/0007-hydrostatic-split.md).
  const std::vector<Real>* hydrostatic = nullptr;
  VecD split_gravity{};
  /// With the split on the water's local level (numerics.ppe.split_level: local): per slot, the
  /// gravity the split takes out at that particle, grad p_h / rho0 = g_s + |g| eta'(x) e_x;
  /// nullptr: split_gravity everywhere.
  const std::vector<VecD>* split_gravity_field = nullptr;
  [[nodiscard]] VecD split_gravity_at(std::size_t i) const {
    return split_gravity_field != nullptr ? (*split_gravity_field)[i] : split_gravity;
  }
  /// The gravity of the walls' extrapolation at slot w: gravity, less the difference between
  /// the field and split_gravity where the local level slopes.
  [[nodiscard]] VecD gravity_at(std::size_t w) const {
    return split_gravity_field != nullptr ? gravity + split_gravity - (*split_gravity_field)[w]
                                          : gravity;
  }
};

/// Builds G, c, V and A = D S G (D = G^T V) at the current positions.
void assemble_consistent(const ConsistentInput& in, ConsistentSystem& sys);

/// Right-hand side of D S G p = div_weight D (u* - u_ref) / dt - D S c + b, with u* = ps.u,
/// u_ref per slot (nullptr: 0; solver/reference_flow.hpp) and b_i (extra_source, per slot) on
/// the unknowns.
Eigen::VectorXd consistent_rhs(const ConsistentSystem& sys, const ParticleStore& ps, Real dt,
                               Real div_weight, const std::vector<Real>& extra_source,
                               const std::vector<VecD>* u_ref = nullptr);

/// Pressure gradient / rho0 on every fluid particle (fluid order, 2 per particle) for the
/// interior pressures x (without the drag factor S).
Eigen::VectorXd consistent_gradient(const ConsistentSystem& sys, const Eigen::VectorXd& x);

/// Writes the pressures into ps.p: x on unknowns, the known value on the free surface
/// (dirichlet per slot; nullptr: 0), the extrapolation on walls.
void scatter_consistent_pressure(const ConsistentSystem& sys, const Eigen::VectorXd& x,
                                 ParticleStore& ps, const std::vector<Real>* dirichlet = nullptr);

}  // namespace porosph
