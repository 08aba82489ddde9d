#pragma once
// Algebraic multigrid for the pressure Poisson equation: hypre's BoomerAMG (Henson & Yang 2002)
// as the preconditioner of hypre's PCG (symmetric systems) or GMRES (non-symmetric ones).
//
// Why: with a point (Jacobi) preconditioner the Krylov iterations grow like sqrt(N); one AMG
// V-cycle per iteration keeps them nearly independent of N (METHOD.md §4, docs/performance.md).
//
// hypre on Debian is built on MPI. The solver runs on one rank (MPI_COMM_SELF); MPI is started
// on the first call if nobody has started it (MPI_Init_thread, a singleton: no mpirun needed)
// and finalised at exit. hypre's headers and MPI stay inside hypre_amg.cpp.

#include <Eigen/Sparse>
#include <cstdint>
#include <memory>
#include <vector>

namespace porosph {

struct AmgResult {
  int iterations = 0;
  double residual = 0;  ///< true relative residual |b - A x| / |b| after the solve
  bool converged = false;
  double setup_seconds = 0;  ///< matrix copy + AMG hierarchy
  double solve_seconds = 0;  ///< Krylov iterations
  bool fresh_hierarchy = true;  ///< the hierarchy was set up for this matrix (not reused)
};

struct AmgOptions {
  double tolerance = 1e-6;  ///< relative residual |b - A x|_2 / |b|_2
  int max_iterations = 500;
  bool symmetric = true;  ///< PCG; false: GMRES(50)
  /// The system has the constants as null space (rhs already made consistent): the coarsest
  /// level is smoothed instead of factorised.
  bool singular = false;
};

/// Solves A x = b (x: initial guess in, solution out) with AMG-preconditioned PCG or GMRES.
AmgResult solve_boomeramg(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A,
                          const Eigen::VectorXd& b, Eigen::VectorXd& x, const AmgOptions& opt);

/// The BoomerAMG hierarchy of the row-id solve below, built from the filtered matrix
/// (AmgPolicy), preconditioning our PCG with our threaded V-cycle (amg_cycle.hpp). The rows are
/// named by particle id (MatchedPreconditioner in hypre_amg.cpp), so that the hierarchy of one
/// step preconditions the next steps' matrices while it serves: it is set up afresh when there
/// is none (first solve, reset()) or when the last solve on it took more than twice the
/// iterations of its fresh one plus two, and a kept one that fails is replaced by a fresh one
/// at once. The rules read the solves since the last reset() only: the owner resets it on a
/// schedule a resumed run repeats (ProjectionSolver, docs/decisions/0012).
/// How the hierarchy is built (docs/decisions/0012-ppe-linear-solver.md): the light cycle (one
/// forward Gauss-Seidel sweep down, one backward up; hypre_amg.cpp, configure_amg) on the matrix
/// with its weak entries below `filter` lumped onto the diagonal.
struct AmgPolicy {
  bool light_cycle = true;   ///< one forward / backward Gauss-Seidel sweep (else two symmetric)
  double filter = 0.1;       ///< weak-entry threshold of the matrix the hierarchy is built from
};

class AmgHierarchy {
 public:
  AmgHierarchy();
  ~AmgHierarchy();
  AmgHierarchy(AmgHierarchy&&) noexcept;
  AmgHierarchy& operator=(AmgHierarchy&&) noexcept;
  AmgHierarchy(const AmgHierarchy&) = delete;
  AmgHierarchy& operator=(const AmgHierarchy&) = delete;

  /// Drops the hierarchy: the next solve sets one up afresh.
  void reset();
  [[nodiscard]] const AmgPolicy& policy() const { return policy_; }
  /// Solves so far that set up a hierarchy, and solves in all (for the run summary).
  [[nodiscard]] long setups() const { return setups_; }
  [[nodiscard]] long solves() const { return solves_; }

  struct Impl;

 private:
  friend AmgResult solve_boomeramg(const Eigen::SparseMatrix<double, Eigen::RowMajor>&,
                                   const Eigen::VectorXd&, Eigen::VectorXd&, const AmgOptions&,
                                   const std::vector<std::int64_t>&, AmgHierarchy&);
  std::unique_ptr<Impl> impl_;
  AmgPolicy policy_;
  int fresh_iterations_ = 0;  ///< PCG iterations of the solve that set up the hierarchy
  bool renew_due_ = false;    ///< the last solve on the kept hierarchy took too many
  long setups_ = 0;
  long solves_ = 0;
};

/// As above, with our PCG and V-cycle over the hierarchy in `h` (AmgHierarchy); row_ids holds
/// the particle id of each row. Symmetric, non-singular systems only: the others take hypre's
/// solve above.
AmgResult solve_boomeramg(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A,
                          const Eigen::VectorXd& b, Eigen::VectorXd& x, const AmgOptions& opt,
                          const std::vector<std::int64_t>& row_ids, AmgHierarchy& h);

}  // namespace porosph
