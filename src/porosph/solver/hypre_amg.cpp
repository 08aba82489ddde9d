#include "porosph/solver/hypre_amg.hpp"

#include <HYPRE.h>
#include <HYPRE_krylov.h>
#include <HYPRE_parcsr_ls.h>
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

// Under LeakSanitizer (make test-asan) Open MPI's and hypre's process-lifetime allocations,
// made once by MPI_Init and HYPRE_Init, are not leaks of porosph. The sanitizer runtime reads
// this hook if it is linked; otherwise it is an unused function.
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libmpi.so\nleak:libopen-pal.so\nleak:libopen-rte.so\nleak:libhwloc.so\n"
         "leak:libpmix.so\nleak:libevent\nleak:libHYPRE\nleak:mca_\n";
}

namespace porosph {

namespace {

static_assert(sizeof(HYPRE_Int) == sizeof(int) && sizeof(HYPRE_BigInt) == sizeof(int),
              "hypre built with 32-bit indices is assumed (Debian's libhypre-dev)");
static_assert(sizeof(HYPRE_Real) == sizeof(double), "hypre built in double precision");

void finalize_at_exit() {
  HYPRE_Finalize();
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

/// Starts MPI (one rank, no mpirun) and hypre once per process, unless the host program has
/// started MPI itself; then it also finalises it.
void ensure_started() {
  static std::once_flag once;
  std::call_once(once, [] {
    int initialized = 0;
    MPI_Initialized(&initialized);
    bool own = false;
    if (!initialized) {
      int provided = 0;
      if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        throw std::runtime_error("hypre AMG: MPI_Init_thread failed");
      own = true;
    }
    HYPRE_Init();
    if (own) std::atexit(finalize_at_exit);
  });
}

void check(HYPRE_Int err, const char* what) {
  // hypre flags a non-converged Krylov solve as an error too; that is reported, not thrown.
  if (err != 0 && !HYPRE_CheckError(err, HYPRE_ERROR_CONV)) {
    HYPRE_ClearAllErrors();
    throw std::runtime_error(std::string("hypre AMG: ") + what + " failed");
  }
  HYPRE_ClearAllErrors();
}

/// RAII owners of the hypre objects of one solve.
struct IJMatrix {
  HYPRE_IJMatrix m = nullptr;
  ~IJMatrix() {
    if (m) HYPRE_IJMatrixDestroy(m);
  }
};
struct IJVector {
  HYPRE_IJVector v = nullptr;
  ~IJVector() {
    if (v) HYPRE_IJVectorDestroy(v);
  }
};
struct Amg {
  HYPRE_Solver s = nullptr;
  ~Amg() {
    if (s) HYPRE_BoomerAMGDestroy(s);
  }
};
struct Krylov {
  HYPRE_Solver s = nullptr;
  bool symmetric = true;
  ~Krylov() {
    if (!s) return;
    if (symmetric) {
      HYPRE_ParCSRPCGDestroy(s);
    } else {
      HYPRE_ParCSRGMRESDestroy(s);
    }
  }
};

void copy_matrix(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A, IJMatrix& ij) {
  const int n = static_cast<int>(A.rows());
  check(HYPRE_IJMatrixCreate(MPI_COMM_SELF, 0, n - 1, 0, n - 1, &ij.m), "IJMatrixCreate");
  check(HYPRE_IJMatrixSetObjectType(ij.m, HYPRE_PARCSR), "IJMatrixSetObjectType");
  std::vector<HYPRE_Int> ncols(static_cast<std::size_t>(n)), rows(static_cast<std::size_t>(n));
  const auto* outer = A.outerIndexPtr();
  for (int r = 0; r < n; ++r) {
    rows[static_cast<std::size_t>(r)] = r;
    ncols[static_cast<std::size_t>(r)] = static_cast<HYPRE_Int>(outer[r + 1] - outer[r]);
  }
  // One rank: every column is in the diagonal block.
  const std::vector<HYPRE_Int> offd(static_cast<std::size_t>(n), 0);
  check(HYPRE_IJMatrixSetDiagOffdSizes(ij.m, ncols.data(), offd.data()), "SetDiagOffdSizes");
  check(HYPRE_IJMatrixInitialize(ij.m), "IJMatrixInitialize");
  static_assert(sizeof(*A.innerIndexPtr()) == sizeof(HYPRE_BigInt));
  check(HYPRE_IJMatrixSetValues(ij.m, n, ncols.data(), rows.data(),
                                reinterpret_cast<const HYPRE_BigInt*>(A.innerIndexPtr() + outer[0]),
                                A.valuePtr() + outer[0]),
        "IJMatrixSetValues");
  check(HYPRE_IJMatrixAssemble(ij.m), "IJMatrixAssemble");
}

void copy_vector(const Eigen::VectorXd& v, IJVector& ij) {
  const int n = static_cast<int>(v.size());
  check(HYPRE_IJVectorCreate(MPI_COMM_SELF, 0, n - 1, &ij.v), "IJVectorCreate");
  check(HYPRE_IJVectorSetObjectType(ij.v, HYPRE_PARCSR), "IJVectorSetObjectType");
  check(HYPRE_IJVectorInitialize(ij.v), "IJVectorInitialize");
  std::vector<HYPRE_BigInt> idx(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) idx[static_cast<std::size_t>(i)] = i;
  check(HYPRE_IJVectorSetValues(ij.v, n, idx.data(), v.data()), "IJVectorSetValues");
  check(HYPRE_IJVectorAssemble(ij.v), "IJVectorAssemble");
}

/// One BoomerAMG V-cycle as a preconditioner. Choices for 2D scalar elliptic problems (hypre
/// reference manual, "BoomerAMG"): HMIS coarsening with extended+i interpolation truncated to
/// 4 entries keeps the operator complexity low on the wide SPH stencils; strong threshold 0.25
/// (the 2D recommendation); l1-scaled hybrid symmetric Gauss-Seidel smoothing, 2 sweeps (keeps
/// PCG's preconditioner symmetric). Measured on the 60k still tank, consistent operator
/// (docs/performance.md): 91 PCG iterations a step against 142 with 1 sweep of plain hybrid
/// symmetric Gauss-Seidel, and less time; strong thresholds 0.5 / 0.8, classical coarsening and
/// interpolation, or no truncation did not help. The Shao & Lo operator needs 4 iterations
/// with either. Aggressive coarsening on the first level (2026-12-13): the hierarchy's setup
/// dominates a solve of a few iterations; on the 4 m x 3 m dam break (Shao & Lo, 23k unknowns,
/// first 0.1 s) the solve phase falls from 5.2-6.5 s to 4.1-4.5 s at 6 iterations instead of 3,
/// and on the porous block channel (consistent, 1 s) from 19.6-19.8 s to 15.0-16.1 s at the same
/// 73 iterations (docs/performance.md).
void configure_amg(HYPRE_Solver s, bool singular) {
  HYPRE_BoomerAMGSetPrintLevel(s, 0);
  HYPRE_BoomerAMGSetCoarsenType(s, 10);  // HMIS
  HYPRE_BoomerAMGSetInterpType(s, 6);    // extended+i
  HYPRE_BoomerAMGSetPMaxElmts(s, 4);
  HYPRE_BoomerAMGSetAggNumLevels(s, 1);  // aggressive coarsening on the first level
  HYPRE_BoomerAMGSetStrongThreshold(s, 0.25);
  HYPRE_BoomerAMGSetRelaxType(s, 8);  // l1-scaled hybrid symmetric Gauss-Seidel
  HYPRE_BoomerAMGSetNumSweeps(s, 2);
  HYPRE_BoomerAMGSetMaxIter(s, 1);
  HYPRE_BoomerAMGSetTol(s, 0.0);
  if (singular) {
    // A singular coarsest matrix cannot be factorised: smooth it instead.
    HYPRE_BoomerAMGSetCycleRelaxType(s, 6, 3);
    HYPRE_BoomerAMGSetCycleNumSweeps(s, 4, 3);
  }
}

/// |b - A x|_2; for a singular system with the mean removed, as from the right-hand side (with
/// unequal densities the Shao & Lo operator's left null vector is not exactly the constants).
double r_norm_of(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A, const Eigen::VectorXd& b,
                 const Eigen::VectorXd& x, bool singular) {
  Eigen::VectorXd r = b - A * x;
  if (singular) r.array() -= r.mean();
  return r.norm();
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

AmgResult solve_boomeramg(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A_in,
                          const Eigen::VectorXd& b, Eigen::VectorXd& x, const AmgOptions& opt) {
  Eigen::SparseMatrix<double, Eigen::RowMajor> compressed;
  if (!A_in.isCompressed()) {
    compressed = A_in;
    compressed.makeCompressed();
  }
  const auto& A = A_in.isCompressed() ? A_in : compressed;
  AmgResult res;
  const Eigen::Index n = A.rows();
  if (n == 0) {
    res.converged = true;
    return res;
  }
  if (x.size() != n) x = Eigen::VectorXd::Zero(n);
  ensure_started();
  const auto t0 = std::chrono::steady_clock::now();
  IJMatrix ijA;
  IJVector ijb, ijx;
  copy_matrix(A, ijA);
  copy_vector(b, ijb);
  copy_vector(x, ijx);
  HYPRE_ParCSRMatrix pA = nullptr;
  HYPRE_ParVector pb = nullptr, px = nullptr;
  check(HYPRE_IJMatrixGetObject(ijA.m, reinterpret_cast<void**>(&pA)), "IJMatrixGetObject");
  check(HYPRE_IJVectorGetObject(ijb.v, reinterpret_cast<void**>(&pb)), "IJVectorGetObject");
  check(HYPRE_IJVectorGetObject(ijx.v, reinterpret_cast<void**>(&px)), "IJVectorGetObject");

  Amg amg;
  check(HYPRE_BoomerAMGCreate(&amg.s), "BoomerAMGCreate");
  configure_amg(amg.s, opt.singular);
  Krylov kry;
  kry.symmetric = opt.symmetric;
  if (opt.symmetric) {
    check(HYPRE_ParCSRPCGCreate(MPI_COMM_SELF, &kry.s), "PCGCreate");
    HYPRE_PCGSetTol(kry.s, opt.tolerance);
    HYPRE_PCGSetAbsoluteTol(kry.s, 0.0);
    HYPRE_PCGSetTwoNorm(kry.s, 1);  // |r|_2 <= tol |b|_2, Eigen's criterion
    HYPRE_PCGSetRelChange(kry.s, 0);
    HYPRE_PCGSetPrintLevel(kry.s, 0);
    HYPRE_PCGSetPrecond(kry.s, reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSolve),
                        reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSetup), amg.s);
    check(HYPRE_ParCSRPCGSetup(kry.s, pA, pb, px), "PCGSetup");
  } else {
    check(HYPRE_ParCSRGMRESCreate(MPI_COMM_SELF, &kry.s), "GMRESCreate");
    HYPRE_GMRESSetKDim(kry.s, 50);
    HYPRE_GMRESSetTol(kry.s, opt.tolerance);
    HYPRE_GMRESSetAbsoluteTol(kry.s, 0.0);
    HYPRE_GMRESSetPrintLevel(kry.s, 0);
    HYPRE_GMRESSetPrecond(kry.s, reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSolve),
                          reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSetup), amg.s);
    check(HYPRE_ParCSRGMRESSetup(kry.s, pA, pb, px), "GMRESSetup");
  }
  res.setup_seconds = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<HYPRE_BigInt> idx(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) idx[static_cast<std::size_t>(i)] = static_cast<HYPRE_BigInt>(i);
  const double bn = b.norm();
  // The true residual decides. hypre stops on its recursive residual, which can sit just below
  // the tolerance while the true one is just above it (seen on the singular, fully periodic
  // Taylor-Green system); the solve then continues from where it stopped (same hierarchy).
  for (int attempt = 0; attempt < 4 && res.iterations < opt.max_iterations; ++attempt) {
    HYPRE_Int its = 0;
    const int budget = opt.max_iterations - res.iterations;
    if (opt.symmetric) {
      HYPRE_PCGSetMaxIter(kry.s, budget);
      check(HYPRE_ParCSRPCGSolve(kry.s, pA, pb, px), "PCGSolve");
      HYPRE_PCGGetNumIterations(kry.s, &its);
    } else {
      HYPRE_GMRESSetMaxIter(kry.s, budget);
      check(HYPRE_ParCSRGMRESSolve(kry.s, pA, pb, px), "GMRESSolve");
      HYPRE_GMRESGetNumIterations(kry.s, &its);
    }
    res.iterations += static_cast<int>(its);
    check(HYPRE_IJVectorGetValues(ijx.v, static_cast<HYPRE_Int>(n), idx.data(), x.data()),
          "IJVectorGetValues");
    res.residual = r_norm_of(A, b, x, opt.singular) / (bn > 0 ? bn : 1.0);
    res.converged = std::isfinite(res.residual) && x.allFinite() && res.residual <= opt.tolerance;
    if (res.converged || !std::isfinite(res.residual) || its == 0) break;
  }
  // PCG relies on symmetry; the Shao & Lo operator is symmetric only up to the differences of
  // the particle densities, and PCG can stagnate on its last digits. Then GMRES finishes the
  // solve from where PCG stopped, with a fresh hierarchy of the same matrix.
  if (!res.converged && opt.symmetric && std::isfinite(res.residual) &&
      res.iterations < opt.max_iterations) {
    Amg amg2;
    check(HYPRE_BoomerAMGCreate(&amg2.s), "BoomerAMGCreate");
    configure_amg(amg2.s, opt.singular);
    Krylov gm;
    gm.symmetric = false;
    check(HYPRE_ParCSRGMRESCreate(MPI_COMM_SELF, &gm.s), "GMRESCreate");
    HYPRE_GMRESSetKDim(gm.s, 50);
    HYPRE_GMRESSetTol(gm.s, 0.1 * opt.tolerance);  // margin: its recursive residual decides
    HYPRE_GMRESSetAbsoluteTol(gm.s, 0.0);
    HYPRE_GMRESSetPrintLevel(gm.s, 0);
    HYPRE_GMRESSetMaxIter(gm.s, opt.max_iterations - res.iterations);
    HYPRE_GMRESSetPrecond(gm.s, reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSolve),
                          reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSetup), amg2.s);
    check(HYPRE_ParCSRGMRESSetup(gm.s, pA, pb, px), "GMRESSetup");
    check(HYPRE_ParCSRGMRESSolve(gm.s, pA, pb, px), "GMRESSolve");
    HYPRE_Int its = 0;
    HYPRE_GMRESGetNumIterations(gm.s, &its);
    res.iterations += static_cast<int>(its);
    check(HYPRE_IJVectorGetValues(ijx.v, static_cast<HYPRE_Int>(n), idx.data(), x.data()),
          "IJVectorGetValues");
    res.residual = r_norm_of(A, b, x, opt.singular) / (bn > 0 ? bn : 1.0);
    res.converged = std::isfinite(res.residual) && x.allFinite() && res.residual <= opt.tolerance;
  }
  res.solve_seconds = seconds_since(t1);
  return res;
}

}  // namespace porosph
