#pragma once
// The pressure projection of the production scheme (docs/decisions/0010-production-scheme.md).
//
// At the positions r^n, with the predicted pore velocity v* = s (v^n + dt f) (s the
// semi-implicit drag factor, 1 in clear water), it finds the pressure p with p = 0 on the free
// surface such that v^{n+1} = v* - (dt s / rho0) G p satisfies div(n v^{n+1}) = 0:
//
//   L_k p = rho0 L_k phi + (rho0 / dt) D(n v*_rest),    k = n s,                         (1)
//
//   L_k p_i  = sum_j V_j (k_i + k_j) (p_i - p_j) F_ij     (Cleary & Monaghan 1999 form of
//              div(k grad p), the Shao & Lo 2003 Laplacian with k; fluid neighbours only)
//   D w_i    = sum_j V_j (w_j - w_i) . grad_i W_ij         (difference divergence, fluid only)
//   phi      = g_s . r, the potential of the gravity along the non-periodic axes g_s
//   v*_rest  = v* - s dt g_s
//   V_j      = m_j / rho_j, the particle's spatial volume (summation density)
//
// Gravity enters (1) as the discrete Laplacian of its potential, not as the divergence of a
// force: then the hydrostatic field p = rho0 (phi - phi_surface) solves (1) exactly on any
// particle set at rest, and with the renormalised gradient G below (exact for linear fields)
// it balances gravity exactly: water at rest stays at rest to round-off. A free-surface
// particle holds p_s = rho0 max(0, -g_s . n_s) dx / 2 (n_s its outward normal), the water of
// its own half spacing above it, so that the bed of still water carries rho0 g H.
//
// Walls (dummy particles) carry the Neumann condition of the projection pairwise: seen from
// fluid particle i, wall particle w holds
//
//   p_w = p_i + rho0 g_s . (r_w - r_i) + rho0 a_n (r_w - r_i) . n_w,
//
//   a_n = v*_rest,i . n_w / (dt s_i),
//
// so that dp/dn = rho0 (g + a*) . n at the wall: the pressure that stops the normal velocity
// (no penetration) and holds the water's weight (after Adami, Hu & Adams 2012, eq. 27, with the
// wall's acceleration replaced by the fluid particle's predicted one, as in the Neumann
// condition of a projection method). Wall particles above the water beside them (dry) are left
// out, as air would be; with a free surface, the corrector clamps p_w >= 0 (no suction). The wall terms are known and go to the right-hand side, so the matrix is
// over fluid unknowns only, symmetric after scaling row i by V_i, and an M-matrix: BoomerAMG
// solves it in about ten iterations.
//
// The corrector's gradient is the renormalised difference gradient (Bonet & Lok 1999) over
// fluid and wall neighbours with the walls' p_w above, and at an unknown a term in the part of
// p_i off its fluid neighbours' linear fit p_bar_i (zero for a linear field):
//   G p_i = B_i^-1 sum_j V_j (p_j - p_i) grad_i W_ij + (p_i - p_bar_i) (a_i + B_i^-1 a_i - w_i),
//   B_i = -sum_j V_j F_ij r_ij (x) r_ij,   a_i = sum_j V_j grad_i W_ij (fluid j),
//   w_i = sum_w 2 V_w F_iw ((r_w - r_i) . n_w) n_w (wet walls),
//   p_bar_i = sum_j V_j W_ij (p_j + G_0 p_i . r_ij) / sum_j V_j W_ij (fluid j, G_0 the first term).
// Particle i's own velocity enters the source as n_i v_i . (w_i - a_i); the difference gradient
// alone couples p_i back with -B^-1 a_i, the same sign, and the correction then feeds the
// divergence it should remove wherever a_i is not small inside the water (a porous zone's faces:
// an odd-even mode of the face rows grew from round-off by 4-5 % a step). The last term gives
// the off-linear part of p_i the coupling of the source's adjoint, a_i - w_i, instead
// (PressureProjection::self_coupling_term); not at an unknown beside the free surface away from
// a zone, where a_i is the kernel's truncation (PressureProjection::correct).

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <cstdint>
#include <vector>

#include "porosph/kernels/kernel.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/particles/particle_store.hpp"
#include "porosph/solver/ppe.hpp"

namespace porosph {

/// What one projection reads besides the particles (ps.u holds v*, ps.rho, ps.surface, ps.n
/// current at r^n).
struct ProjectionInput {
  const PairContext& ctx;
  const Kernel& kernel;
  Real dt;
  Real rho0;
  Real dx;                              ///< particle spacing [m]
  VecD gravity_split;                   ///< g_s: gravity along the non-periodic axes [m/s^2]
  const std::vector<Real>& drag_scale;  ///< s_i per slot (1 in clear water)
  /// n_ref is the kernel average of n (numerics.porosity_reference: kernel), what particles at
  /// the number density n / dx^2 sum to across a face also where h is scaled.
  bool kernel_reference = false;
};

/// What the projection did.
struct ProjectionResult {
  PpeResult solve;
  std::size_t unknowns = 0;
  bool singular = false;
};

class PressureProjection {
 public:
  PressureProjection(PpeSolverKind solver, Real tolerance, int max_iterations);

  /// Solves (1), writes p into ps.p (0 on the free surface; walls: the mirror pressure seen
  /// from their nearest fluid neighbours, for output only) and v^{n+1} into ps.u, ps.grad_p.
  /// A solve that does not converge leaves ps untouched (result.solve.converged false).
  ProjectionResult project(ParticleStore& ps, const ProjectionInput& in);

  /// The last system, for the message of a failed solve.
  [[nodiscard]] const Eigen::SparseMatrix<double, Eigen::RowMajor>& matrix() const { return A_; }
  [[nodiscard]] const Eigen::VectorXd& rhs() const { return rhs_; }
  [[nodiscard]] const Eigen::VectorXd& solution() const { return x_; }
  [[nodiscard]] const std::vector<std::size_t>& slot_of_row() const { return slot_of_row_; }

  /// The next solve builds a fresh AMG hierarchy (checkpoint, restart).
  void reset() { solver_.reset_hierarchy(); }
  [[nodiscard]] const PpeSolver& solver() const { return solver_; }

 private:
  void assemble(const ParticleStore& ps, const ProjectionInput& in);
  /// The unknowns (fluid, not on the free surface, not detached) and the matrix of (1).
  void build_system(const ParticleStore& ps, const ProjectionInput& in);
  /// Where a component of the matrix's graph has a free-surface neighbour and another has none,
  /// gives the highest particle of each such closed one a known pressure 0 (detached_); true if
  /// any.
  bool anchor_closed_components(const ParticleStore& ps, const ProjectionInput& in);
  void correct(ParticleStore& ps, const ProjectionInput& in) const;
  /// The term of the corrector's gradient at unknown i that gives the part of p_i off its
  /// neighbours' linear fit the self coupling of the source's adjoint (module comment).
  template <class K>
  [[nodiscard]] VecD self_coupling_term(const K& k, const ParticleStore& ps,
                                        const ProjectionInput& in, std::size_t i,
                                        const VecD& grad_i, const SymMat2& B,
                                        bool renormalised) const;

  PpeSolver solver_;
  std::vector<std::int32_t> row_of_;       ///< slot -> unknown (-1: not an unknown)
  std::vector<std::size_t> slot_of_row_;   ///< unknown -> slot
  std::vector<std::int64_t> row_ids_;      ///< particle id per unknown (AMG hierarchy reuse)
  Eigen::SparseMatrix<double, Eigen::RowMajor> A_;
  Eigen::VectorXd rhs_;
  Eigen::VectorXd x_;
  Eigen::VectorXd volume_;                 ///< V_i per unknown (left null vector when singular)
  bool singular_ = false;
  std::vector<VecD> rest_;                 ///< v*_rest per slot
  bool last_pressure_ = false;             ///< ps.p holds a step's pressure (not all zero)
  std::vector<Real> surface_p_;            ///< known pressure of a free-surface slot [Pa]
  std::vector<std::uint8_t> near_zone_;    ///< a zone's particle within the slot's support
  std::vector<std::uint8_t> wet_;          ///< wall slot below the water beside it (1) or dry
  std::vector<std::uint8_t> detached_;     ///< the anchor (p = 0) of a closed component
  std::vector<std::uint8_t> closed_;       ///< fluid slot of a closed component (no clamp)
  std::vector<std::uint8_t> touches_surface_;  ///< per unknown: a free-surface neighbour
};

}  // namespace porosph
