#include "porosph/solver/parallel_cg.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace porosph {

namespace {

/// Unknowns per block of a dot product: the unit of work of a thread and of summation order.
constexpr Eigen::Index kBlock = 2048;
/// Below this many unknowns one thread: an iteration costs microseconds, the three barriers of
/// a parallel iteration about as much (the small dam break took longer on 2 threads than on 1).
constexpr Eigen::Index kParallelMin = 8 * kBlock;

/// Sum of the block partial sums in block order (every thread computes the same value).
double block_sum(const std::vector<double>& part) {
  double s = 0;
  for (const double v : part) s += v;
  return s;
}

}  // namespace

CgResult cg_jacobi(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A_in,
                   const Eigen::VectorXd& b, Eigen::VectorXd& x, Real tol, int max_iterations) {
  Eigen::SparseMatrix<double, Eigen::RowMajor> compressed;
  const auto* Ap = &A_in;
  if (!A_in.isCompressed()) {
    compressed = A_in;
    compressed.makeCompressed();
    Ap = &compressed;
  }
  const auto& A = *Ap;
  const Eigen::Index n = A.rows();
  const Eigen::Index nb = (n + kBlock - 1) / kBlock;
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();

  Eigen::VectorXd r(n), p(n), q(n), dinv(n);
  std::vector<double> part1(static_cast<std::size_t>(nb)), part2(part1), part3(part1);
  CgResult res;

  auto rows_of = [&](Eigen::Index blk) {
    return std::pair{blk * kBlock, std::min(n, (blk + 1) * kBlock)};
  };

#pragma omp parallel if (n >= kParallelMin)
  {
    // Set-up: the inverse diagonal (1 where it is missing or zero, as Eigen's
    // DiagonalPreconditioner), r = b - A x, |b|^2 and |r|^2.
#pragma omp for schedule(static)
    for (Eigen::Index blk = 0; blk < nb; ++blk) {
      const auto [lo, hi] = rows_of(blk);
      double bb = 0, rr = 0;
      for (Eigen::Index i = lo; i < hi; ++i) {
        double d = 0, ax = 0;
        for (int e = outer[i]; e < outer[i + 1]; ++e) {
          ax += val[e] * x[inner[e]];
          if (inner[e] == i) d = val[e];
        }
        dinv[i] = d != 0.0 ? 1.0 / d : 1.0;
        r[i] = b[i] - ax;
        bb += b[i] * b[i];
        rr += r[i] * r[i];
      }
      part1[static_cast<std::size_t>(blk)] = bb;
      part2[static_cast<std::size_t>(blk)] = rr;
    }
    const double b2 = block_sum(part1);
    double r2 = block_sum(part2);
    const double threshold =
        std::max(tol * tol * b2, std::numeric_limits<double>::min());
    int it = 0;
    if (b2 == 0.0) {
#pragma omp for schedule(static)
      for (Eigen::Index i = 0; i < n; ++i) x[i] = 0.0;
    } else if (r2 >= threshold) {
      // p = M^-1 r, (r, z).
#pragma omp for schedule(static)
      for (Eigen::Index blk = 0; blk < nb; ++blk) {
        const auto [lo, hi] = rows_of(blk);
        double rz = 0;
        for (Eigen::Index i = lo; i < hi; ++i) {
          p[i] = dinv[i] * r[i];
          rz += r[i] * p[i];
        }
        part3[static_cast<std::size_t>(blk)] = rz;
      }
      double rz = block_sum(part3);
      while (it < max_iterations) {
        // q = A p and (p, q).
#pragma omp for schedule(static)
        for (Eigen::Index blk = 0; blk < nb; ++blk) {
          const auto [lo, hi] = rows_of(blk);
          double pq = 0;
          for (Eigen::Index i = lo; i < hi; ++i) {
            double s = 0;
            for (int e = outer[i]; e < outer[i + 1]; ++e) s += val[e] * p[inner[e]];
            q[i] = s;
            pq += p[i] * s;
          }
          part1[static_cast<std::size_t>(blk)] = pq;
        }
        const double alpha = rz / block_sum(part1);
        // x += alpha p, r -= alpha q, |r|^2 and (r, M^-1 r).
#pragma omp for schedule(static)
        for (Eigen::Index blk = 0; blk < nb; ++blk) {
          const auto [lo, hi] = rows_of(blk);
          double rr = 0, rz_new = 0;
          for (Eigen::Index i = lo; i < hi; ++i) {
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
            rr += r[i] * r[i];
            rz_new += r[i] * (dinv[i] * r[i]);
          }
          part2[static_cast<std::size_t>(blk)] = rr;
          part3[static_cast<std::size_t>(blk)] = rz_new;
        }
        r2 = block_sum(part2);
        if (r2 < threshold) break;
        const double rz_old = rz;
        rz = block_sum(part3);
        const double beta = rz / rz_old;
        // p = M^-1 r + beta p.
#pragma omp for schedule(static)
        for (Eigen::Index i = 0; i < n; ++i) p[i] = dinv[i] * r[i] + beta * p[i];
        ++it;
      }
    }
    if (omp_get_thread_num() == 0) {
      res.iterations = it;
      res.residual = b2 == 0.0 ? 0.0 : std::sqrt(r2 / b2);
      res.converged = res.residual <= tol;
    }
  }
  return res;
}

}  // namespace porosph
