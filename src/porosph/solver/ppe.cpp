#include "porosph/solver/ppe.hpp"

#include <Eigen/IterativeLinearSolvers>

namespace porosph {

namespace {

template <class Solver>
PpeResult run_solver(Solver& solver, const PpeSystem& sys, Eigen::VectorXd& x, Real tol,
                     int max_it) {
  solver.setTolerance(tol);
  solver.setMaxIterations(max_it);
  solver.compute(sys.A);
  x = solver.solveWithGuess(sys.rhs, x);
  PpeResult r;
  r.iterations = static_cast<int>(solver.iterations());
  r.residual = solver.error();
  r.converged = solver.info() == Eigen::Success;
  return r;
}

}  // namespace

PpeResult PpeSolver::solve(PpeSystem& sys, Eigen::VectorXd& x) const {
  const auto n = sys.A.rows();
  if (n == 0) return PpeResult{0, 0.0, true};
  if (x.size() != n) x = Eigen::VectorXd::Zero(n);
  if (sys.singular) sys.rhs.array() -= sys.rhs.mean();
  if (sys.rhs.squaredNorm() == 0.0) {
    x.setZero();
    return PpeResult{0, 0.0, true};
  }
  using Mat = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  PpeResult res;
  if (kind_ == PpeSolverKind::bicgstab_jacobi) {
    Eigen::BiCGSTAB<Mat, Eigen::DiagonalPreconditioner<double>> s;
    res = run_solver(s, sys, x, tol_, max_it_);
  } else {
    Eigen::ConjugateGradient<Mat, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> s;
    res = run_solver(s, sys, x, tol_, max_it_);
  }
  if (sys.singular) x.array() -= x.mean();
  return res;
}

}  // namespace porosph
