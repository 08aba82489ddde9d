// The pressure Poisson equation on a lattice with a manufactured pressure field: the solved
// field must be within 2 % of it (METHOD.md §4; issue 2 item 8).

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/IterativeLinearSolvers>
#include <omp.h>

#include "porosph/solver/parallel_cg.hpp"
#include "porosph/solver/ppe.hpp"

namespace porosph {
namespace {

struct Lattice {
  ParticleStore ps;
  Periodicity per;
};

/// Unit square of fluid at spacing dx, surrounded by `ring` layers of Dirichlet particles
/// (fluid particles flagged as surface) that hold the exact pressure.
template <class P>
Lattice make_lattice(Real dx, int ring, Real rho0, P&& p_exact) {
  Lattice L;
  L.per.lo = VecD{{-1.0, -1.0}};
  L.per.hi = VecD{{2.0, 2.0}};
  const int n = static_cast<int>(std::lround(1.0 / dx));
  std::int64_t id = 0;
  for (int j = -ring; j < n + ring; ++j) {
    for (int i = -ring; i < n + ring; ++i) {
      const VecD x{{(i + 0.5) * dx, (j + 0.5) * dx}};
      L.ps.push_back(x, VecD{}, rho0 * dx * dx, ParticleKind::fluid, id++);
      const std::size_t k = L.ps.size() - 1;
      L.ps.rho[k] = rho0;
      const bool boundary = i < 0 || j < 0 || i >= n || j >= n;
      L.ps.surface[k] = boundary ? 1 : 0;
      L.ps.p[k] = boundary ? p_exact(x) : 0.0;
    }
  }
  return L;
}

struct ManufacturedCase {
  KernelKind kernel;
  PpeSolverKind solver;
};

class PpeManufactured : public ::testing::TestWithParam<ManufacturedCase> {};

TEST_P(PpeManufactured, SolvesToTheManufacturedPressure) {
  const Real dx = 0.02, h = 1.3 * dx, rho0 = 1000.0;
  // p = 1000 (sin(pi x) sin(pi y) + x^2 + 1): smooth, non-symmetric, non-zero on the boundary.
  auto p_exact = [](const VecD& x) {
    return 1000.0 * (std::sin(kPi * x[0]) * std::sin(kPi * x[1]) + x[0] * x[0] + 1.0);
  };
  auto lap_exact = [](const VecD& x) {
    return 1000.0 * (-2.0 * kPi * kPi * std::sin(kPi * x[0]) * std::sin(kPi * x[1]) + 2.0);
  };
  Lattice L = make_lattice(dx, 3, rho0, p_exact);
  const Kernel kernel = GetParam().kernel == KernelKind::cubic_spline ? Kernel(CubicSpline(h))
                                                                       : Kernel(WendlandC2(h));
  CellGrid grid(L.per, 2 * h);
  NeighborList nl;
  nl.build(grid, L.per, L.ps.r, 2 * h);
  const PairContext ctx{nl, L.per, L.ps.r, 2 * h};
  std::vector<Real> source(L.ps.size());
  for (std::size_t i = 0; i < L.ps.size(); ++i) source[i] = lap_exact(L.ps.r[i]) / rho0;

  PpeSystem sys;
  assemble_ppe_system(PpeAssembly{L.ps, ctx, kernel, 0.01 * h * h, source}, sys);
  ASSERT_EQ(sys.A.rows(), 50 * 50);
  EXPECT_FALSE(sys.singular);
  // Symmetric with equal masses.
  const Eigen::SparseMatrix<double, Eigen::RowMajor> At = sys.A.transpose();
  EXPECT_LT((sys.A - At).norm(), 1e-12 * sys.A.norm());

  Eigen::VectorXd x;
  const PpeResult res = PpeSolver(GetParam().solver, 1e-10, 5000).solve(sys, x);
  ASSERT_TRUE(res.converged);
  Real max_err = 0, max_p = 0;
  for (std::size_t r = 0; r < sys.particle_of_row.size(); ++r) {
    const VecD& pos = L.ps.r[sys.particle_of_row[r]];
    max_err = std::max(max_err, std::abs(x[static_cast<Eigen::Index>(r)] - p_exact(pos)));
    max_p = std::max(max_p, std::abs(p_exact(pos)));
  }
  EXPECT_LT(max_err, 0.02 * max_p) << "max error " << max_err << " of max |p| " << max_p;
}

INSTANTIATE_TEST_SUITE_P(
    KernelsAndSolvers, PpeManufactured,
    ::testing::Values(ManufacturedCase{KernelKind::cubic_spline, PpeSolverKind::cg_jacobi},
                      ManufacturedCase{KernelKind::wendland_c2, PpeSolverKind::cg_jacobi},
                      ManufacturedCase{KernelKind::cubic_spline, PpeSolverKind::amg_pcg},
                      ManufacturedCase{KernelKind::wendland_c2, PpeSolverKind::amg_pcg}));

class PpeSingular : public ::testing::TestWithParam<PpeSolverKind> {};

TEST_P(PpeSingular, FullyPeriodicSystemIsSingularAndSolvedUpToTheGauge) {
  const Real dx = 0.025, h = 1.3 * dx, rho0 = 1000.0;
  ParticleStore ps;
  const int n = 40;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      ps.push_back(VecD{{(i + 0.5) * dx, (j + 0.5) * dx}}, VecD{}, rho0 * dx * dx,
                   ParticleKind::fluid, j * n + i);
      ps.rho.back() = rho0;
    }
  Periodicity per{VecD{{0, 0}}, VecD{{1, 1}}, {true, true}};
  CellGrid grid(per, 2 * h);
  NeighborList nl;
  nl.build(grid, per, ps.r, 2 * h);
  const PairContext ctx{nl, per, ps.r, 2 * h};
  // Manufactured periodic field p = cos(2 pi x) cos(2 pi y), Laplacian -8 pi^2 p.
  std::vector<Real> source(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i)
    source[i] = -8 * kPi * kPi * std::cos(2 * kPi * ps.r[i][0]) * std::cos(2 * kPi * ps.r[i][1]) /
                rho0;
  PpeSystem sys;
  const Kernel kernel = CubicSpline(h);
  assemble_ppe_system(PpeAssembly{ps, ctx, kernel, 0.01 * h * h, source}, sys);
  EXPECT_TRUE(sys.singular);
  Eigen::VectorXd x;
  ASSERT_TRUE(PpeSolver(GetParam(), 1e-10, 5000).solve(sys, x).converged);
  // Gauge: the smallest pressure is zero; compare the shape with the mean removed.
  EXPECT_NEAR(x.minCoeff(), 0.0, 1e-12);
  const Real mean = x.mean();
  Real max_err = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    max_err = std::max(max_err, std::abs(x[static_cast<Eigen::Index>(i)] - mean -
                                         std::cos(2 * kPi * ps.r[i][0]) *
                                             std::cos(2 * kPi * ps.r[i][1])));
  EXPECT_LT(max_err, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Solvers, PpeSingular,
                         ::testing::Values(PpeSolverKind::cg_jacobi, PpeSolverKind::amg_pcg));

/// Solves A x = b with `kind` to tolerance tol and checks the true relative residual.
Eigen::VectorXd solve_checked(PpeSolverKind kind, const Eigen::SparseMatrix<double, Eigen::RowMajor>& A,
                              const Eigen::VectorXd& b, Real tol) {
  Eigen::VectorXd rhs = b, x;
  const PpeResult res = PpeSolver(kind, tol, 20000).solve(A, rhs, false, nullptr, true, x);
  EXPECT_TRUE(res.converged);
  EXPECT_LE((b - A * x).norm(), 1.01 * tol * b.norm());
  return x;
}

/// AMG + PCG and Eigen CG + Jacobi on the same assembled systems: both reach the tolerance, so
/// |A (x_amg - x_cg)| <= 2 tol |b| (triangle inequality); at tol 1e-12 the solutions agree to
/// 1e-7 of the pressure scale (the condition number of these systems is below 1e5).
void expect_same_solution(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A,
                          const Eigen::VectorXd& b) {
  const Real tol = 1e-12;
  const Eigen::VectorXd x_cg = solve_checked(PpeSolverKind::cg_jacobi, A, b, tol);
  const Eigen::VectorXd x_amg = solve_checked(PpeSolverKind::amg_pcg, A, b, tol);
  EXPECT_LE((A * (x_amg - x_cg)).norm(), 2.02 * tol * b.norm());
  EXPECT_LE((x_amg - x_cg).lpNorm<Eigen::Infinity>(), 1e-7 * x_cg.lpNorm<Eigen::Infinity>());
}

TEST(PpeAmg, SameSolutionAsEigenCgOnTheShaoLoSystem) {
  const Real dx = 0.02, h = 1.3 * dx, rho0 = 1000.0;
  auto p_exact = [](const VecD& x) { return 1000.0 * (1.0 + x[0] * x[0] + 0.5 * x[1]); };
  Lattice L = make_lattice(dx, 3, rho0, p_exact);
  const Kernel kernel = CubicSpline(h);
  CellGrid grid(L.per, 2 * h);
  NeighborList nl;
  nl.build(grid, L.per, L.ps.r, 2 * h);
  const PairContext ctx{nl, L.per, L.ps.r, 2 * h};
  std::vector<Real> source(L.ps.size(), 2000.0 / rho0);

  PpeSystem sys;
  assemble_ppe_system(PpeAssembly{L.ps, ctx, kernel, 0.01 * h * h, source}, sys);
  expect_same_solution(sys.A, sys.rhs);

}

/// The parallel CG (parallel_cg.hpp) against Eigen's ConjugateGradient + Jacobi on a 5-point
/// Laplacian with a varying coefficient and a Dirichlet ring, large enough (200 x 200 unknowns)
/// to run in parallel: the same iteration count within one, a solution within the tolerance,
/// and bit-identical results on 1 and 2 threads and run to run.
TEST(ParallelCg, MatchesEigenCgAndIsIndependentOfTheThreadCount) {
  const int m = 200;
  const auto n = static_cast<Eigen::Index>(m) * m;
  std::vector<Eigen::Triplet<double>> t;
  auto id = [&](int i, int j) { return static_cast<Eigen::Index>(j) * m + i; };
  Eigen::VectorXd b(n);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) {
      const double k = 1.0 + 0.5 * std::sin(0.1 * i) * std::cos(0.07 * j);
      double diag = 0.1 * k;
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int e = 0; e < 4; ++e) {
        diag += k;
        const int ii = i + di[e], jj = j + dj[e];
        if (ii >= 0 && jj >= 0 && ii < m && jj < m) t.emplace_back(id(i, j), id(ii, jj), -k);
      }
      t.emplace_back(id(i, j), id(i, j), diag);
      b[id(i, j)] = std::cos(0.05 * i + 0.03 * j) + (i == j ? 1.0 : 0.0);
    }
  // Symmetrise (k differs between the two ends of an edge): A = (A + A^T) / 2.
  Eigen::SparseMatrix<double, Eigen::RowMajor> A0(n, n);
  A0.setFromTriplets(t.begin(), t.end());
  const Eigen::SparseMatrix<double, Eigen::RowMajor> At = A0.transpose();
  const Eigen::SparseMatrix<double, Eigen::RowMajor> A = 0.5 * (A0 + At);
  const double tol = 1e-8;
  const int max_it = 5000;

  Eigen::ConjugateGradient<Eigen::SparseMatrix<double, Eigen::RowMajor>,
                           Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>>
      eigen_cg;
  eigen_cg.setTolerance(tol);
  eigen_cg.setMaxIterations(max_it);
  eigen_cg.compute(A);
  const Eigen::VectorXd x_eigen = eigen_cg.solve(b);
  ASSERT_EQ(eigen_cg.info(), Eigen::Success);

  const int threads_before = omp_get_max_threads();
  std::vector<Eigen::VectorXd> xs;
  std::vector<CgResult> rs;
  for (const int threads : {1, 2, 2}) {
    omp_set_num_threads(threads);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    rs.push_back(cg_jacobi(A, b, x, tol, max_it));
    xs.push_back(x);
  }
  omp_set_num_threads(threads_before);
  for (std::size_t k = 0; k < rs.size(); ++k) {
    EXPECT_TRUE(rs[k].converged);
    EXPECT_LE(rs[k].residual, tol);
    EXPECT_NEAR(rs[k].iterations, static_cast<int>(eigen_cg.iterations()), 1);
    EXPECT_LE((b - A * xs[k]).norm(), 1.01 * tol * b.norm());
    EXPECT_LE((xs[k] - x_eigen).norm(), 1e-5 * x_eigen.norm());
    EXPECT_EQ(rs[k].iterations, rs[0].iterations);
    EXPECT_EQ(rs[k].residual, rs[0].residual);  // bit-identical by construction, not a tolerance
    EXPECT_TRUE(xs[k] == xs[0]);
  }
}

/// The Shao & Lo system of lattice L (neighbour list at its current positions) with source b.
PpeSystem shao_lo_system(const Lattice& L, Real h, Real b) {
  CellGrid grid(L.per, 2 * h);
  NeighborList nl;
  nl.build(grid, L.per, L.ps.r, 2 * h);
  const PairContext ctx{nl, L.per, L.ps.r, 2 * h};
  const Kernel kernel = CubicSpline(h);
  PpeSystem sys;
  assemble_ppe_system(
      PpeAssembly{L.ps, ctx, kernel, 0.01 * h * h, std::vector<Real>(L.ps.size(), b)}, sys);
  return sys;
}

std::vector<std::int64_t> ids_of_rows(const Lattice& L, const PpeSystem& sys) {
  std::vector<std::int64_t> ids;
  for (const std::size_t i : sys.particle_of_row) ids.push_back(L.ps.id[i]);
  return ids;
}

/// The row-id solve (AmgHierarchy: our PCG and V-cycle over the BoomerAMG hierarchy of the
/// filtered matrix, kept while it serves) on a system whose particles have moved, been
/// re-sorted (rows in another order) and partly become Dirichlet particles: the first system's
/// hierarchy, its rows matched by particle id, serves the second, which meets the tolerance on
/// the true residual and agrees with hypre's own solve to within what the tolerance allows;
/// after reset_hierarchy() the next solve sets up afresh.
TEST(PpeAmg, RowIdSolveOfAMovedReorderedSystemAgreesWithHypre) {
  const Real dx = 0.02, h = 1.3 * dx, rho0 = 1000.0, tol = 1e-8;
  auto p_exact = [](const VecD& x) { return 1000.0 * (1.0 + x[0] * x[0] + 0.5 * x[1]); };
  Lattice L = make_lattice(dx, 3, rho0, p_exact);
  PpeSolver solver(PpeSolverKind::amg_pcg, tol, 5000);

  PpeSystem s0 = shao_lo_system(L, h, 2.0);
  const std::vector<std::int64_t> ids0 = ids_of_rows(L, s0);
  Eigen::VectorXd x0;
  ASSERT_TRUE(solver.solve(s0, x0, &ids0).converged);
  EXPECT_EQ(solver.amg_setups(), 1);

  // Move every particle by up to 0.1 dx (a smooth, deterministic field), flag a column of
  // interior particles as surface, and reverse the store's order.
  for (std::size_t i = 0; i < L.ps.size(); ++i) {
    const VecD& x = L.ps.r[i];
    L.ps.r[i] += 0.1 * dx * VecD{{std::sin(7.0 * x[1]), std::cos(5.0 * x[0])}};
    if (std::abs(x[0] - 0.51) < 0.5 * dx) L.ps.surface[i] = 1;
  }
  std::vector<std::size_t> order(L.ps.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = order.size() - 1 - k;
  L.ps.permute(order);
  PpeSystem s1 = shao_lo_system(L, h, 3.0);
  ASSERT_LT(s1.A.rows(), s0.A.rows());
  const std::vector<std::int64_t> ids1 = ids_of_rows(L, s1);
  ASSERT_NE(ids1.front(), ids0.front());

  Eigen::VectorXd x1 = Eigen::VectorXd::Zero(s1.A.rows());
  const Eigen::VectorXd b1 = s1.rhs;
  ASSERT_TRUE(solver.solve(s1, x1, &ids1).converged);
  EXPECT_EQ(solver.amg_setups(), 1) << "the first system's hierarchy serves the moved one";
  EXPECT_EQ(solver.amg_solves(), 2);
  EXPECT_LE((b1 - s1.A * x1).norm(), 1.01 * tol * b1.norm());

  Eigen::VectorXd x_hypre = Eigen::VectorXd::Zero(s1.A.rows());
  PpeSystem s1_copy = s1;
  s1_copy.rhs = b1;
  ASSERT_TRUE(PpeSolver(PpeSolverKind::amg_pcg, tol, 5000).solve(s1_copy, x_hypre).converged);
  EXPECT_LE((s1.A * (x1 - x_hypre)).norm(), 2.02 * tol * b1.norm());

  solver.reset_hierarchy();
  PpeSystem s2 = shao_lo_system(L, h, 3.0);
  Eigen::VectorXd x2 = Eigen::VectorXd::Zero(s2.A.rows());
  ASSERT_TRUE(solver.solve(s2, x2, &ids1).converged);
  EXPECT_EQ(solver.amg_setups(), 2) << "a reset hierarchy is set up afresh";
}

// The row-id solve's cycle is ours (solver/amg_cycle), with its finest level split between the
// threads once the system has 4096 rows or more. On 10,000 unknowns and 3 threads (3 blocks of
// the hybrid smoother) it must still solve to the tolerance, agree with a fresh hypre solve,
// and need at most 1.5x the iterations of the one-block cycle.
TEST(PpeAmg, RowIdSolveOnThreeThreadsSolvesAsOnOne) {
  const Real dx = 0.01, h = 1.3 * dx, rho0 = 1000.0, tol = 1e-8;
  auto p_exact = [](const VecD& x) { return 1000.0 * (1.0 + x[0] * x[0] + 0.5 * x[1]); };
  Lattice L = make_lattice(dx, 3, rho0, p_exact);
  PpeSystem s = shao_lo_system(L, h, 2.0);
  ASSERT_GE(s.A.rows(), 4096);
  const std::vector<std::int64_t> ids = ids_of_rows(L, s);
  const Eigen::VectorXd b = s.rhs;
  const int threads_before = omp_get_max_threads();
  int iterations[2] = {0, 0};
  Eigen::VectorXd x[2];
  for (const int k : {0, 1}) {
    omp_set_num_threads(k == 0 ? 1 : 3);
    PpeSolver solver(PpeSolverKind::amg_pcg, tol, 5000);
    PpeSystem sk = s;
    x[k] = Eigen::VectorXd::Zero(s.A.rows());
    const PpeResult r = solver.solve(sk, x[k], &ids);
    ASSERT_TRUE(r.converged) << (k == 0 ? 1 : 3) << " threads";
    EXPECT_LE((b - s.A * x[k]).norm(), 1.01 * tol * b.norm());
    iterations[k] = r.iterations;
  }
  omp_set_num_threads(threads_before);
  EXPECT_LE(iterations[1], 1.5 * iterations[0] + 1)
      << iterations[1] << " iterations on 3 threads, " << iterations[0] << " on 1";
  Eigen::VectorXd x_fresh = Eigen::VectorXd::Zero(s.A.rows());
  PpeSystem s_copy = s;
  ASSERT_TRUE(PpeSolver(PpeSolverKind::amg_pcg, tol, 5000).solve(s_copy, x_fresh).converged);
  for (const int k : {0, 1})
    EXPECT_LE((s.A * (x[k] - x_fresh)).norm(), 2.02 * tol * b.norm());
}

}  // namespace
}  // namespace porosph
