#pragma once
// The pressure Poisson equation of the projection step (paper eq. 16; Shao & Lo 2003):
//   div(grad p / rho)_i = b_i  on unknown particles,  p = 0 on free-surface particles.
//
// Assembled as A p = -b with A = -L, where L is the Shao & Lo Laplacian
// (L p)_i = sum_j c_ij (p_i - p_j), c_ij <= 0 (operators/). With equal particle masses A is
// symmetric positive (semi-)definite, an M-matrix, and is solved with hypre's AMG or
// Jacobi-preconditioned CG (our parallel one, parallel_cg.hpp), warm-started from the last
// pressure.
//
// Unknowns: fluid particles not on the free surface, and wall particles with at least one fluid
// neighbour. Walls without fluid neighbours are left out of the system (they influence no fluid
// particle). Wall rows use the same Laplacian with their own source (see projection.cpp). If no
// row touches a Dirichlet particle (closed or fully periodic box) the system is singular: the
// right-hand side is projected onto the range and the gauge fixed by setting the smallest
// pressure to zero (a non-negative field keeps the symmetric gradient repulsive; a closed tank
// then has p = 0 at its top, as if vented there).

#include <Eigen/Sparse>
#include <cstdint>
#include <string>
#include <vector>

#include "porosph/core/options.hpp"
#include "porosph/core/types.hpp"
#include "porosph/kernels/kernel.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/particles/particle_store.hpp"
#include "porosph/solver/hypre_amg.hpp"

namespace porosph {

struct PpeSystem {
  std::vector<std::int32_t> row_of;          ///< particle slot -> row, -1 if not an unknown
  std::vector<std::size_t> particle_of_row;  ///< row -> particle slot
  Eigen::SparseMatrix<double, Eigen::RowMajor> A;
  Eigen::VectorXd rhs;
  bool singular = false;
};

/// Pair term of rho_i (div u)_i with walls at rest: across a fluid-wall pair only the velocity
/// normal to the wall counts (no penetration; sliding along a wall is no source of divergence);
/// wall-wall pairs give nothing. (div u)_i = (sum of these over the neighbours) / rho_i.
inline Real divergence_pair_walls(const ParticleStore& ps, std::size_t i, std::size_t j,
                                  const VecD& r_ij, Real F) {
  const bool wall_i = ps.kind[i] == ParticleKind::wall;
  const bool wall_j = ps.kind[j] == ParticleKind::wall;
  if (wall_i && wall_j) return 0.0;
  VecD u_ij;
  if (wall_j) {
    u_ij = dot(ps.u[i], ps.normal[j]) * ps.normal[j];
  } else if (wall_i) {
    u_ij = -dot(ps.u[j], ps.normal[i]) * ps.normal[i];
  } else {
    u_ij = ps.u[i] - ps.u[j];
  }
  return divergence_pair(ps.m[j], u_ij, F, r_ij);
}

/// The divergence part of the right-hand side, summed in the assembly's own pass over the
/// neighbours (one pass instead of two): b_i = source_i + w_i (div u*)_i / dt, w_i = 1 on wall
/// rows and `fluid_weight` on fluid rows (1 for the divergence source, 1 - w for the mixed one).
struct FusedDivergence {
  Real dt;
  Real fluid_weight;
};

/// What the assembly reads. Densities ps.rho and the free-surface flags ps.surface must be
/// current; ps.p holds the Dirichlet values of free-surface particles (0 in the solver).
struct PpeAssembly {
  const ParticleStore& ps;
  const PairContext& ctx;
  const Kernel& kernel;
  Real eta2;                        ///< (0.1 h)^2
  const std::vector<Real>& source;  ///< b_i of div(grad p / rho)_i = b_i per particle
  /// With it, source holds only the rest of b_i (the density part) and the divergence part is
  /// added here.
  const FusedDivergence* divergence = nullptr;
};

/// Sorts the first e entries of a CSR row by column (insertion sort: the neighbours of a
/// cell-sorted store come nearly in column order, where std::sort of pairs was 5 % of a step).
inline void sort_row_by_column(int* cols, double* vals, int e) {
  for (int a = 1; a < e; ++a) {
    const int col = cols[a];
    const double val = vals[a];
    int b = a;
    for (; b > 0 && cols[b - 1] > col; --b) {
      cols[b] = cols[b - 1];
      vals[b] = vals[b - 1];
    }
    cols[b] = col;
    vals[b] = val;
  }
}

/// Builds the system A p = rhs (A = -L) for the unknowns described above.
void assemble_ppe_system(const PpeAssembly& in, PpeSystem& sys);

struct PpeResult {
  int iterations = 0;
  Real residual = 0;  ///< relative residual |rhs - A p| / |rhs|
  bool converged = false;
  std::string failure;  ///< what hypre reported when it gave up (a set-up error), or empty
};

class PpeSolver {
 public:
  PpeSolver(PpeSolverKind kind, Real tolerance, int max_iterations)
      : kind_(kind), tol_(tolerance), max_it_(max_iterations) {}

  /// Solves sys in place of x (x: warm start in, solution out, one entry per row).
  /// row_ids: the particle id of each row; with amg_pcg the solve then runs our PCG over the
  /// hierarchy of the filtered matrix kept while it serves (AmgHierarchy); without them hypre's
  /// own PCG runs with a fresh hierarchy of A.
  PpeResult solve(PpeSystem& sys, Eigen::VectorXd& x,
                  const std::vector<std::int64_t>* row_ids = nullptr);

  /// Solves A x = rhs. A singular system (null space: constants) has rhs made consistent with
  /// the weights w (the left null vector, e.g. particle volumes) and the gauge min x = 0.
  /// `symmetric` false: GMRES instead of PCG in hypre (amg_pcg). row_ids as above.
  PpeResult solve(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A, Eigen::VectorXd& rhs,
                  bool singular, const Eigen::VectorXd* weights, bool symmetric,
                  Eigen::VectorXd& x, const std::vector<std::int64_t>* row_ids = nullptr);

  /// Drops the AMG hierarchy: the next solve sets one up afresh (ProjectionSolver's schedule).
  void reset_hierarchy() { amg_.reset(); }
  /// AMG set-ups and solves so far (amg_pcg; both 0 otherwise).
  [[nodiscard]] long amg_setups() const { return amg_.setups(); }
  [[nodiscard]] long amg_solves() const { return amg_.solves(); }

 private:
  PpeSolverKind kind_;
  Real tol_;
  int max_it_;
  AmgHierarchy amg_;  ///< the hierarchy kept over solves (amg_pcg with row ids)
};

}  // namespace porosph
