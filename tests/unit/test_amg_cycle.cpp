// ThreadedVCycle (solver/amg_cycle.hpp) on a hierarchy built by hand: the 5-point Poisson matrix
// on an 80 x 80 grid (6400 rows, Dirichlet sides), two levels of 2 x 2 aggregation (piecewise
// constant interpolation, Galerkin coarse matrices), coarsest 400 rows, solved directly.
// Checked against exact algebra: the cycle must be a symmetric positive definite operator
// (PCG's requirement), one level must be the exact inverse, its iteration must contract the
// error in the A-norm every cycle (the l1 hybrid smoother's guarantee, for any blocks), and it
// must make PCG converge in far fewer iterations than Jacobi.

#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <cmath>
#include <random>
#include <vector>

#include "porosph/solver/amg_cycle.hpp"

namespace porosph {
namespace {

using RowMatrix = ThreadedVCycle::RowMatrix;

RowMatrix poisson(int m) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [m](int x, int y) { return y * m + x; };
  for (int y = 0; y < m; ++y)
    for (int x = 0; x < m; ++x) {
      t.emplace_back(id(x, y), id(x, y), 4.0);
      if (x > 0) t.emplace_back(id(x, y), id(x - 1, y), -1.0);
      if (x + 1 < m) t.emplace_back(id(x, y), id(x + 1, y), -1.0);
      if (y > 0) t.emplace_back(id(x, y), id(x, y - 1), -1.0);
      if (y + 1 < m) t.emplace_back(id(x, y), id(x, y + 1), -1.0);
    }
  RowMatrix A(m * m, m * m);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

/// Interpolation from the (m/2)^2 aggregates of 2 x 2 points to the m^2 points.
RowMatrix aggregation(int m) {
  std::vector<Eigen::Triplet<double>> t;
  for (int y = 0; y < m; ++y)
    for (int x = 0; x < m; ++x) t.emplace_back(y * m + x, (y / 2) * (m / 2) + x / 2, 1.0);
  RowMatrix P(m * m, (m / 2) * (m / 2));
  P.setFromTriplets(t.begin(), t.end());
  return P;
}

ThreadedVCycle three_levels(int threads) {
  const RowMatrix A0 = poisson(80);
  const RowMatrix P0 = aggregation(80);
  const RowMatrix A1 = RowMatrix(P0.transpose()) * A0 * P0;
  const RowMatrix P1 = aggregation(40);
  const RowMatrix A2 = RowMatrix(P1.transpose()) * A1 * P1;
  return ThreadedVCycle({A0, A1, A2}, {P0, P1}, threads);
}

Eigen::VectorXd random_vector(Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = g(rng);
  return v;
}

Eigen::VectorXd apply(const ThreadedVCycle& M, const Eigen::VectorXd& f) {
  Eigen::VectorXd u;
  M.apply(f, u);
  return u;
}

TEST(ThreadedVCycle, IsSymmetricPositiveDefiniteOnAnyBlockCount) {
  for (const int threads : {1, 3}) {
    const ThreadedVCycle M = three_levels(threads);
    ASSERT_EQ(M.levels(), 3);
    ASSERT_EQ(M.rows(), 6400);
    for (unsigned s = 0; s < 4; ++s) {
      const Eigen::VectorXd x = random_vector(6400, 2 * s + 1), y = random_vector(6400, 2 * s + 2);
      const Eigen::VectorXd Mx = apply(M, x), My = apply(M, y);
      const double yMx = y.dot(Mx), xMy = x.dot(My);
      EXPECT_NEAR(yMx, xMy, 1e-12 * (std::abs(yMx) + Mx.norm() * y.norm()))
          << threads << " blocks";
      EXPECT_GT(x.dot(Mx), 0.0) << threads << " blocks";
    }
  }
}

TEST(ThreadedVCycle, OneSmallLevelIsTheExactInverse) {
  const RowMatrix A = poisson(20);  // 400 rows: factorised
  const ThreadedVCycle M({A}, {}, 2);
  const Eigen::VectorXd f = random_vector(400, 7);
  const Eigen::VectorXd u = apply(M, f);
  EXPECT_LT((A * u - f).norm(), 1e-12 * f.norm());
}

TEST(ThreadedVCycle, ContractsTheErrorInTheEnergyNormEveryCycle) {
  const RowMatrix A = poisson(80);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> exact{Eigen::SparseMatrix<double>(A)};
  const Eigen::VectorXd b = random_vector(6400, 11);
  const Eigen::VectorXd x_exact = exact.solve(b);
  for (const int threads : {1, 4}) {
    const ThreadedVCycle M = three_levels(threads);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(6400);
    auto energy = [&](const Eigen::VectorXd& e) { return std::sqrt(e.dot(A * e)); };
    double e_prev = energy(x - x_exact);
    const double e0 = e_prev;
    for (int k = 0; k < 10; ++k) {
      x += apply(M, b - A * x);
      const double e = energy(x - x_exact);
      EXPECT_LT(e, e_prev) << "cycle " << k << ", " << threads << " blocks";
      e_prev = e;
    }
    // Piecewise-constant two-level aggregation on Poisson contracts by about 0.8 per cycle.
    EXPECT_LT(e_prev, 0.2 * e0) << threads << " blocks";
  }
}

/// Iterations of PCG with preconditioner `prec` to |r| <= 1e-8 |b|.
template <class Prec>
int pcg_iterations(const RowMatrix& A, const Eigen::VectorXd& b, Prec&& prec) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size()), r = b, z = prec(r), p = z;
  double rz = r.dot(z);
  for (int it = 1; it <= 2000; ++it) {
    const Eigen::VectorXd q = A * p;
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    if (r.norm() <= 1e-8 * b.norm()) return it;
    z = prec(r);
    const double rz_new = r.dot(z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  return 2001;
}

TEST(ThreadedVCycle, PreconditionsPcgFarBetterThanJacobi) {
  const RowMatrix A = poisson(80);
  const Eigen::VectorXd b = random_vector(6400, 5);
  const int jacobi = pcg_iterations(A, b, [](const Eigen::VectorXd& r) { return r / 4.0; });
  for (const int threads : {1, 2}) {
    const ThreadedVCycle M = three_levels(threads);
    const int cycle = pcg_iterations(A, b, [&](const Eigen::VectorXd& r) { return apply(M, r); });
    EXPECT_LT(3 * cycle, jacobi) << threads << " blocks: " << cycle << " against " << jacobi;
  }
}

// A row whose diagonal is zero (an isolated unknown of a filtered matrix) is not smoothed; the
// others are, and the result stays finite and symmetric.
TEST(ThreadedVCycle, LeavesARowWithoutDiagonalUnsmoothed) {
  RowMatrix A = poisson(20);
  for (RowMatrix::InnerIterator it(A, 0); it; ++it) it.valueRef() = 0.0;  // row 0 empty
  for (int k = 0; k < A.rows(); ++k)
    for (RowMatrix::InnerIterator it(A, k); it; ++it)
      if (it.col() == 0) it.valueRef() = 0.0;  // and column 0: A stays symmetric
  A.prune(0.0);
  const ThreadedVCycle M({A, poisson(3)}, {RowMatrix(400, 9)}, 2);  // no coarse correction
  const Eigen::VectorXd x = random_vector(400, 3), y = random_vector(400, 4);
  const Eigen::VectorXd Mx = apply(M, x), My = apply(M, y);
  ASSERT_TRUE(Mx.allFinite());
  EXPECT_EQ(Mx[0], 0.0);
  EXPECT_NEAR(y.dot(Mx), x.dot(My), 1e-12 * Mx.norm() * y.norm());
  EXPECT_NE(Mx[1], 0.0);
}

TEST(ThreadedVCycle, RejectsLevelsThatDoNotFit) {
  const RowMatrix A0 = poisson(8);
  EXPECT_THROW(ThreadedVCycle({A0}, {aggregation(8)}, 1), std::invalid_argument);
  EXPECT_THROW(ThreadedVCycle({A0, poisson(3)}, {aggregation(8)}, 1), std::invalid_argument);
}

}  // namespace
}  // namespace porosph
