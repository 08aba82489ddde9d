#include "porosph/solver/hypre_amg.hpp"

#include "porosph/solver/amg_cycle.hpp"

#include <HYPRE.h>
#include <HYPRE_krylov.h>
#include <HYPRE_parcsr_ls.h>
#include <_hypre_parcsr_ls.h>  // hypre_ParAMGData: the levels of a set-up hierarchy
#include <_hypre_parcsr_mv.h>  // hypre_ParVectorLocalVector / hypre_VectorData: a vector's values
#include <omp.h>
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
/// (docs/decisions/0012-ppe-linear-solver.md): 91 PCG iterations a step against 142 with 1 sweep of
/// plain hybrid symmetric Gauss-Seidel, and less time; strong thresholds 0.5 / 0.8, classical
/// coarsening and interpolation, or no truncation did not help. The Shao & Lo operator needs 4
/// iterations with either. Aggressive coarsening on the first level (2026-12-13): the hierarchy's
/// setup dominates a solve of a few iterations; on the 4 m x 3 m dam break (Shao & Lo, 23k
/// unknowns, first 0.1 s) the solve phase falls from 5.2-6.5 s to 4.1-4.5 s at 6 iterations instead
/// of 3, and on the porous block channel (consistent, 1 s) from 19.6-19.8 s to 15.0-16.1 s at the
/// same 73 iterations (decision 0012).
///
/// The light cycle (AmgOptions::light_cycle, the kept-hierarchy solves of the Shao & Lo
/// system): one forward Gauss-Seidel sweep on the way down and one backward sweep on the way up
/// (l1 variants, relax types 13 / 14), which keeps the V-cycle symmetric at half the smoothing
/// work. On the 4 m x 3 m dam break (first 0.1 s, Shao & Lo) the solve phase took 2.1 s against
/// 3.8 s with the two symmetric sweeps, at 13.7 iterations a step against 11.2; on the consistent
/// operator (Chan flume, first 0.3 s) it took 18.4 s against 11.7 s, so that keeps the default.
void configure_amg(HYPRE_Solver s, bool singular, bool light_cycle = false) {
  HYPRE_BoomerAMGSetPrintLevel(s, 0);
  HYPRE_BoomerAMGSetCoarsenType(s, 10);  // HMIS
  HYPRE_BoomerAMGSetInterpType(s, 6);    // extended+i
  HYPRE_BoomerAMGSetPMaxElmts(s, 4);
  HYPRE_BoomerAMGSetAggNumLevels(s, 1);  // aggressive coarsening on the first level
  HYPRE_BoomerAMGSetStrongThreshold(s, 0.25);
  HYPRE_BoomerAMGSetRelaxType(s, 8);  // l1-scaled hybrid symmetric Gauss-Seidel
  HYPRE_BoomerAMGSetNumSweeps(s, 2);
  if (light_cycle) {
    HYPRE_BoomerAMGSetNumSweeps(s, 1);
    HYPRE_BoomerAMGSetCycleRelaxType(s, 13, 1);  // down: l1 forward Gauss-Seidel
    HYPRE_BoomerAMGSetCycleRelaxType(s, 14, 2);  // up: l1 backward Gauss-Seidel
  }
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


// ---- A hierarchy kept over steps (AmgHierarchy) ----------------------------------------------

struct AmgHierarchy::Impl {
  IJMatrix A;  ///< the matrix the hierarchy was set up for (BoomerAMGSolve reads its level 0)
  IJVector f, u;  ///< right-hand side and solution of one V-cycle, in that matrix's rows
  Amg amg;
  HYPRE_ParCSRMatrix pA = nullptr;
  HYPRE_ParVector pf = nullptr, pu = nullptr;
  double* f_data = nullptr;
  double* u_data = nullptr;
  int rows = 0;
  /// The light cycle, run by us over hypre's levels with the finest one threaded (then the
  /// hypre objects above are released); null: hypre's own cycle.
  std::unique_ptr<ThreadedVCycle> cycle;
  mutable Eigen::VectorXd f_own, u_own;  ///< its right-hand side and solution
  std::vector<std::int32_t> row_of_id;  ///< particle id -> row of that matrix, -1 if none
  /// BoomerAMG could not set up a hierarchy of this matrix: the solve preconditions with the
  /// diagonal alone (no row is matched).
  bool jacobi_only = false;
};

AmgHierarchy::AmgHierarchy() = default;
AmgHierarchy::~AmgHierarchy() = default;
AmgHierarchy::AmgHierarchy(AmgHierarchy&&) noexcept = default;
AmgHierarchy& AmgHierarchy::operator=(AmgHierarchy&&) noexcept = default;
void AmgHierarchy::reset() {
  impl_.reset();
  fresh_iterations_ = 0;
  renew_due_ = false;
}

namespace {

using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

/// PCG iterations the row-id solve may take before hypre's own solve takes over (about ten are
/// normal): in the fine Liu dam break one step's PCG over the filtered matrix's hierarchy
/// stagnated for 5,000 iterations where hypre's PCG over the matrix's own took 7.
constexpr int kRowIdPassBudget = 200;


/// Below this many rows the product runs on one thread (as parallel_cg.cpp).
constexpr Eigen::Index kParallelRows = 16384;

void multiply(const RowMatrix& A, const Eigen::VectorXd& p, Eigen::VectorXd& q) {
  multiply_rows(A, p, q, kParallelRows);
}

/// A with its weak off-diagonal entries (|a_ij| < theta sqrt(max_i max_j), max_i the largest
/// off-diagonal magnitude of row i) lumped into the diagonal: the matrix that the kept
/// hierarchy is built from. The test is symmetric in i and j, so a symmetric A gives a symmetric
/// filtered matrix, and lumping keeps the row sums, so constants stay in the near null space and
/// diagonal dominance, hence positive definiteness, is kept. The Shao & Lo rows (21 entries on
/// average) keep about 9: the kernel weight F(r) r^2 / (r^2 + eta^2) falls steeply towards 2h.
/// PCG still multiplies by A itself; only the preconditioner sees the filtered matrix. On the
/// 4 m x 3 m dam break (first 0.3 s) the solve phase took 7.5 s against 9.6 s unfiltered, at
/// 17.0 iterations a step against 16.2 (decision 0012).
RowMatrix filtered_for_amg(const RowMatrix& A, double theta) {
  const Eigen::Index n = A.rows();
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  std::vector<double> row_max(static_cast<std::size_t>(n), 0.0);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int e = outer[i]; e < outer[i + 1]; ++e)
      if (inner[e] != i) row_max[static_cast<std::size_t>(i)] =
          std::max(row_max[static_cast<std::size_t>(i)], std::abs(val[e]));
  auto keep = [&](Eigen::Index i, int e) {
    const int j = inner[e];
    return j == i || std::abs(val[e]) >= theta * std::sqrt(row_max[static_cast<std::size_t>(i)] *
                                                           row_max[static_cast<std::size_t>(j)]);
  };
  RowMatrix F(n, n);
  Eigen::Index nnz = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int e = outer[i]; e < outer[i + 1]; ++e) nnz += keep(i, e) ? 1 : 0;
  F.resizeNonZeros(nnz);
  int* f_outer = F.outerIndexPtr();
  int* f_inner = F.innerIndexPtr();
  double* f_val = F.valuePtr();
  int k = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    f_outer[i] = k;
    double lumped = 0;
    int diag = -1;
    for (int e = outer[i]; e < outer[i + 1]; ++e) {
      if (!keep(i, e)) {
        lumped += val[e];
        continue;
      }
      if (inner[e] == i) diag = k;
      f_inner[k] = inner[e];
      f_val[k] = val[e];
      ++k;
    }
    if (diag >= 0) f_val[diag] += lumped;
  }
  f_outer[n] = k;
  return F;
}

/// A one-rank ParCSR matrix as an Eigen one (every column is in its diagonal block), columns
/// ascending within a row (hypre puts the diagonal first).
RowMatrix from_hypre(hypre_ParCSRMatrix* M) {
  hypre_CSRMatrix* d = hypre_ParCSRMatrixDiag(M);
  if (hypre_CSRMatrixNumNonzeros(hypre_ParCSRMatrixOffd(M)) != 0)
    throw std::runtime_error("hypre AMG: a level has off-processor columns on one rank");
  const HYPRE_Int n = hypre_CSRMatrixNumRows(d);
  const HYPRE_Int* I = hypre_CSRMatrixI(d);
  const HYPRE_Int* J = hypre_CSRMatrixJ(d);
  const HYPRE_Real* a = hypre_CSRMatrixData(d);
  RowMatrix out(n, hypre_CSRMatrixNumCols(d));
  out.resizeNonZeros(I[n]);
  int* outer = out.outerIndexPtr();
  int* inner = out.innerIndexPtr();
  double* val = out.valuePtr();
  for (HYPRE_Int i = 0; i <= n; ++i) outer[i] = I[i];
  for (HYPRE_Int i = 0; i < n; ++i) {
    for (HYPRE_Int e = I[i]; e < I[i + 1]; ++e) {  // insertion sort of the row
      HYPRE_Int k = e;
      for (; k > I[i] && inner[k - 1] > J[e]; --k) {
        inner[k] = inner[k - 1];
        val[k] = val[k - 1];
      }
      inner[k] = J[e];
      val[k] = a[e];
    }
  }
  return out;
}

/// Our threaded cycle over the levels of the set-up BoomerAMG hierarchy in h, which it then
/// releases: the coarse levels and interpolations are copied, the solver destroyed, and only
/// then the finest matrix copied out of the IJ matrix, so that at no time are three copies of
/// the finest matrix held.
void take_threaded_cycle(AmgHierarchy::Impl& h) {
  auto* data = reinterpret_cast<hypre_ParAMGData*>(h.amg.s);
  const int levels = hypre_ParAMGDataNumLevels(data);
  hypre_ParCSRMatrix** A = hypre_ParAMGDataAArray(data);
  hypre_ParCSRMatrix** P = hypre_ParAMGDataPArray(data);
  std::vector<RowMatrix> As(1), Ps;
  for (int l = 1; l < levels; ++l) As.push_back(from_hypre(A[l]));
  for (int l = 0; l + 1 < levels; ++l) Ps.push_back(from_hypre(P[l]));
  HYPRE_BoomerAMGDestroy(h.amg.s);  // level 0 is the IJ matrix's, not the solver's
  h.amg.s = nullptr;
  As[0] = from_hypre(h.pA);
  HYPRE_IJMatrixDestroy(h.A.m);
  h.A.m = nullptr;
  h.pA = nullptr;
  h.cycle = std::make_unique<ThreadedVCycle>(std::move(As), std::move(Ps), omp_get_max_threads());
  h.f_own.resize(h.rows);
  h.u_own.resize(h.rows);
}

/// A fresh hierarchy for A, its rows named by row_ids.
std::unique_ptr<AmgHierarchy::Impl> set_up(const RowMatrix& A,
                                          const std::vector<std::int64_t>& row_ids,
                                          const AmgPolicy& policy) {
  auto h = std::make_unique<AmgHierarchy::Impl>();
  h->rows = static_cast<int>(A.rows());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(A.rows());
  const bool own_cycle = policy.light_cycle;
  if (policy.filter > 0) {
    copy_matrix(filtered_for_amg(A, policy.filter), h->A);
  } else {
    copy_matrix(A, h->A);
  }
  copy_vector(zero, h->f);
  copy_vector(zero, h->u);
  check(HYPRE_IJMatrixGetObject(h->A.m, reinterpret_cast<void**>(&h->pA)), "IJMatrixGetObject");
  check(HYPRE_IJVectorGetObject(h->f.v, reinterpret_cast<void**>(&h->pf)), "IJVectorGetObject");
  check(HYPRE_IJVectorGetObject(h->u.v, reinterpret_cast<void**>(&h->pu)), "IJVectorGetObject");
  h->f_data = hypre_VectorData(hypre_ParVectorLocalVector(h->pf));
  h->u_data = hypre_VectorData(hypre_ParVectorLocalVector(h->pu));
  check(HYPRE_BoomerAMGCreate(&h->amg.s), "BoomerAMGCreate");
  configure_amg(h->amg.s, false, policy.light_cycle);
  const HYPRE_Int err = HYPRE_BoomerAMGSetup(h->amg.s, h->pA, h->pf, h->pu);
  if (err != 0) {
    // BoomerAMG's set-up can fail ("Error in argument 1") on a matrix with a positive diagonal
    // and finite entries: in the fine Liu dam break near t = 1.84 s, for the filtered matrix
    // and the matrix itself alike. The hierarchy of the matrix itself is tried, then the
    // diagonal alone preconditions the solve. The solve checks its true residual either way,
    // so only the speed of that step changes.
    HYPRE_ClearAllErrors();
    if (policy.filter > 0) {
      AmgPolicy unfiltered = policy;
      unfiltered.filter = 0;
      return set_up(A, row_ids, unfiltered);
    }
    auto jacobi = std::make_unique<AmgHierarchy::Impl>();
    jacobi->rows = static_cast<int>(A.rows());
    jacobi->jacobi_only = true;
    return jacobi;
  }
  if (own_cycle) take_threaded_cycle(*h);
  const std::int64_t max_id =
      row_ids.empty() ? -1 : *std::max_element(row_ids.begin(), row_ids.end());
  h->row_of_id.assign(static_cast<std::size_t>(max_id + 1), -1);
  for (std::size_t k = 0; k < row_ids.size(); ++k)
    h->row_of_id[static_cast<std::size_t>(row_ids[k])] = static_cast<std::int32_t>(k);
  return h;
}

/// Today's rows against the hierarchy's: z = S^T M S r on matched rows, r / A_kk on the others.
struct MatchedPreconditioner {
  const AmgHierarchy::Impl& h;
  std::vector<std::int32_t> row;  ///< today's row -> the hierarchy's row, -1 if unmatched
  Eigen::VectorXd dinv;           ///< 1 / A_kk of today's matrix

  MatchedPreconditioner(const AmgHierarchy::Impl& hier, const RowMatrix& A,
                        const std::vector<std::int64_t>& row_ids)
      : h(hier), row(row_ids.size(), -1), dinv(A.rows()) {
    for (std::size_t k = 0; k < row_ids.size(); ++k) {
      const auto id = static_cast<std::size_t>(row_ids[k]);
      if (id < h.row_of_id.size()) row[k] = h.row_of_id[id];
    }
    const Eigen::VectorXd d = A.diagonal();
    for (Eigen::Index k = 0; k < A.rows(); ++k) dinv[k] = d[k] != 0.0 ? 1.0 / d[k] : 1.0;
  }

  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
    if (h.jacobi_only) {
      z = dinv.cwiseProduct(r);
      return;
    }
    if (h.cycle) {
      h.f_own.setZero();
      const auto n = static_cast<Eigen::Index>(row.size());
      for (Eigen::Index k = 0; k < n; ++k)
        if (row[static_cast<std::size_t>(k)] >= 0) h.f_own[row[static_cast<std::size_t>(k)]] = r[k];
      h.cycle->apply(h.f_own, h.u_own);
      for (Eigen::Index k = 0; k < n; ++k) {
        const std::int32_t o = row[static_cast<std::size_t>(k)];
        z[k] = o >= 0 ? h.u_own[o] : dinv[k] * r[k];
      }
      return;
    }
    std::fill(h.f_data, h.f_data + h.rows, 0.0);
    std::fill(h.u_data, h.u_data + h.rows, 0.0);
    const auto n = static_cast<Eigen::Index>(row.size());
    for (Eigen::Index k = 0; k < n; ++k)
      if (row[static_cast<std::size_t>(k)] >= 0) h.f_data[row[static_cast<std::size_t>(k)]] = r[k];
    check(HYPRE_BoomerAMGSolve(h.amg.s, h.pA, h.pf, h.pu), "BoomerAMGSolve");
    for (Eigen::Index k = 0; k < n; ++k) {
      const std::int32_t o = row[static_cast<std::size_t>(k)];
      z[k] = o >= 0 ? h.u_data[o] : dinv[k] * r[k];
    }
  }
};

struct PcgOutcome {
  int iterations = 0;
  bool converged = false;  ///< the recursive residual reached the tolerance
};

/// Preconditioned conjugate gradients (Hestenes & Stiefel 1952; Saad 2003, alg. 9.1) from the
/// guess in x, stopping when |r|_2 <= tol |b|_2 on the recursive residual.
PcgOutcome pcg(const RowMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x, double tol,
               int max_iterations, const MatchedPreconditioner& M) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXd r(n), z(n), p(n), q(n);
  multiply(A, x, q);
  r = b - q;
  const double b_norm = b.norm();
  const double threshold = tol * b_norm;
  PcgOutcome out;
  if (r.norm() <= threshold) {
    out.converged = true;
    return out;
  }
  M.apply(r, z);
  p = z;
  double rz = r.dot(z);
  while (out.iterations < max_iterations) {
    multiply(A, p, q);
    const double pq = p.dot(q);
    if (!(pq > 0.0) || !(rz > 0.0)) break;  // breakdown: not positive definite here
    const double alpha = rz / pq;
    x += alpha * p;
    r -= alpha * q;
    ++out.iterations;
    const double rn = r.norm();
    if (rn <= threshold) {
      out.converged = true;
      break;
    }
    if (!(rn < 1e6 * b_norm)) break;  // diverging (or not finite): give up at once
    M.apply(r, z);
    const double rz_new = r.dot(z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  return out;
}

}  // namespace

AmgResult solve_boomeramg(const RowMatrix& A_in, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                          const AmgOptions& opt, const std::vector<std::int64_t>& row_ids,
                          AmgHierarchy& hier) {
  const Eigen::Index n = A_in.rows();
  const bool ids_dense =
      static_cast<Eigen::Index>(row_ids.size()) == n &&
      (row_ids.empty() ||
       (*std::min_element(row_ids.begin(), row_ids.end()) >= 0 &&
        *std::max_element(row_ids.begin(), row_ids.end()) < 16 * n + 1024));
  if (!opt.symmetric || opt.singular || n == 0 || !ids_dense) {
    hier.reset();
    ++hier.solves_;
    ++hier.setups_;
    return solve_boomeramg(A_in, b, x, opt);
  }
  RowMatrix compressed;
  if (!A_in.isCompressed()) {
    compressed = A_in;
    compressed.makeCompressed();
  }
  const auto& A = A_in.isCompressed() ? A_in : compressed;
  if (x.size() != n) x = Eigen::VectorXd::Zero(n);
  ensure_started();
  ++hier.solves_;
  AmgResult res;
  const double bn = b.norm();
  const Eigen::VectorXd x0 = x;
  // The hierarchy is kept over solves while it serves (its rows matched by particle id) and
  // set up afresh when there is none (the first solve, after reset()), or when the last solve
  // on it needed more than twice the iterations of its fresh one plus two. Every rule reads
  // only the solves since the last reset(), which the solver calls on a fixed schedule of steps
  // (ProjectionSolver), so that a run resumed from a checkpoint at such a step repeats the
  // straight one bit for bit (docs/decisions/0012-ppe-linear-solver.md).
  auto& h = hier.impl_;
  auto run_pcg = [&](int budget) {
    const auto t_match = std::chrono::steady_clock::now();
    const MatchedPreconditioner M(*h, A, row_ids);
    res.setup_seconds += seconds_since(t_match);
    const auto t1 = std::chrono::steady_clock::now();
    int its = 0;
    // The true residual decides; a recursive one just below the tolerance is continued.
    for (int attempt = 0; attempt < 4 && its < budget; ++attempt) {
      const PcgOutcome o = pcg(A, b, x, opt.tolerance, budget - its, M);
      its += o.iterations;
      res.residual = r_norm_of(A, b, x, false) / (bn > 0 ? bn : 1.0);
      res.converged = std::isfinite(res.residual) && x.allFinite() && res.residual <= opt.tolerance;
      if (res.converged || !o.converged) break;
    }
    res.iterations += its;
    res.solve_seconds += seconds_since(t1);
    return its;
  };
  auto renew = [&]() {
    const auto t_setup = std::chrono::steady_clock::now();
    h.reset();  // the old hierarchy goes before the new one is built (peak memory)
    h = set_up(A, row_ids, hier.policy_);
    ++hier.setups_;
    res.setup_seconds += seconds_since(t_setup);
  };
  const int fresh_budget = std::min(opt.max_iterations, kRowIdPassBudget);
  if (h && !hier.renew_due_) {
    res.fresh_hierarchy = false;
    const int its = run_pcg(std::min(fresh_budget, std::max(50, 4 * hier.fresh_iterations_)));
    hier.renew_due_ = its > 2 * hier.fresh_iterations_ + 2;
    if (res.converged) return res;
    x = x0;  // the kept hierarchy did not serve: a fresh one from the initial guess
  }
  renew();
  res.fresh_hierarchy = true;
  hier.fresh_iterations_ = run_pcg(fresh_budget);
  hier.renew_due_ = false;
  if (res.converged) return res;
  h.reset();
  x = x0;
  // It did not serve: the fresh solve of hypre's PCG, with its GMRES fallback for the slightly
  // non-symmetric Shao & Lo operator, from the initial guess, with the whole budget.
  const AmgResult last = solve_boomeramg(A, b, x, opt);
  res.iterations += last.iterations;
  res.residual = last.residual;
  res.converged = last.converged;
  res.setup_seconds += last.setup_seconds;
  res.solve_seconds += last.solve_seconds;
  ++hier.setups_;
  return res;
}

}  // namespace porosph
