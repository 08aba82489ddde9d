// CPU-time comparison of porosph::cg_jacobi and Eigen's CG + Jacobi on a 2D 25-point SPD
// matrix (m x m unknowns) at OMP_NUM_THREADS threads: process CPU time and wall time. Not part
// of the CMake build; the command is in docs/performance.md.
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <omp.h>
#include <cstdio>
#include <ctime>
#include <vector>
#include <cmath>
#include "porosph/solver/parallel_cg.hpp"
static double cpu() { timespec t; clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static double wall() { timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char** argv) {
  const int m = argc > 1 ? std::atoi(argv[1]) : 490;  // 240k unknowns
  const int rad = 2;  // stencil radius: (2 rad + 1)^2 = 25 non-zeros per row
  const long n = long(m) * m;
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < m; ++j) for (int i = 0; i < m; ++i) {
    double d = 1e-3;
    for (int dj = -rad; dj <= rad; ++dj) for (int di = -rad; di <= rad; ++di) {
      if (!di && !dj) continue; const int ii = i + di, jj = j + dj;
      const double w = 1.0 / (di * di + dj * dj); d += w;
      if (ii >= 0 && jj >= 0 && ii < m && jj < m) t.emplace_back(long(j) * m + i, long(jj) * m + ii, -w);
    }
    t.emplace_back(long(j) * m + i, long(j) * m + i, d);
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> A(n, n); A.setFromTriplets(t.begin(), t.end());
  Eigen::VectorXd b(n); for (long k = 0; k < n; ++k) b[k] = std::sin(0.001 * k);
  const int maxit = 300;
  for (int rep = 0; rep < 3; ++rep) {
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double, Eigen::RowMajor>, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> s;
    s.setTolerance(1e-12); s.setMaxIterations(maxit);
    double c0 = cpu(), w0 = wall(); s.compute(A); Eigen::VectorXd x = s.solve(b); double c1 = cpu(), w1 = wall();
    Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
    double c2 = cpu(), w2 = wall(); auto r = porosph::cg_jacobi(A, b, y, 1e-12, maxit); double c3 = cpu(), w3 = wall();
    std::printf("threads %d n %ld: eigen %ld it cpu %.3f s wall %.3f s | ours %d it cpu %.3f s wall %.3f s | |x-y|/|x| %.2e\n",
      omp_get_max_threads(), n, long(s.iterations()), c1 - c0, w1 - w0, r.iterations, c3 - c2, w3 - w2, (x - y).norm() / x.norm());
  }
}
