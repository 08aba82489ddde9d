#include "porosph/solver/amg_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace porosph {

namespace {

using RowMatrix = ThreadedVCycle::RowMatrix;

/// The thread blocks of an n-row level: equal row counts.
std::vector<Eigen::Index> blocks_of(Eigen::Index n, int threads) {
  const Eigen::Index nb = n >= ThreadedVCycle::kThreadedRows ? std::max(1, threads) : 1;
  std::vector<Eigen::Index> start(static_cast<std::size_t>(nb) + 1);
  for (Eigen::Index b = 0; b <= nb; ++b) start[static_cast<std::size_t>(b)] = n * b / nb;
  return start;
}

}  // namespace

void multiply_rows(const ThreadedVCycle::RowMatrix& M, const Eigen::VectorXd& x,
                   Eigen::VectorXd& y, Eigen::Index parallel_rows) {
  const int* outer = M.outerIndexPtr();
  const int* inner = M.innerIndexPtr();
  const double* val = M.valuePtr();
  const Eigen::Index n = M.rows();
#pragma omp parallel for schedule(static) if (n >= parallel_rows)
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = 0;
    for (int e = outer[i]; e < outer[i + 1]; ++e) s += val[e] * x[inner[e]];
    y[i] = s;
  }
}

ThreadedVCycle::ThreadedVCycle(std::vector<RowMatrix> A, std::vector<RowMatrix> P, int threads) {
  if (A.empty() || P.size() + 1 != A.size())
    throw std::invalid_argument("ThreadedVCycle: needs one interpolation fewer than levels");
  levels_.resize(A.size());
  for (std::size_t l = 0; l < A.size(); ++l) {
    Level& lv = levels_[l];
    lv.A = std::move(A[l]);
    lv.A.makeCompressed();
    const Eigen::Index n = lv.A.rows();
    if (l + 1 < A.size()) {
      lv.P = std::move(P[l]);
      lv.P.makeCompressed();
      if (lv.P.rows() != n || lv.P.cols() != A[l + 1].rows())
        throw std::invalid_argument("ThreadedVCycle: an interpolation does not fit its levels");
      lv.R = lv.P.transpose();
      lv.R.makeCompressed();
    }
    lv.block_start = blocks_of(n, threads);
    lv.d_inv.resize(n);
    const int* outer = lv.A.outerIndexPtr();
    const int* inner = lv.A.innerIndexPtr();
    const double* val = lv.A.valuePtr();
    for (std::size_t b = 0; b + 1 < lv.block_start.size(); ++b) {
      const Eigen::Index lo = lv.block_start[b], hi = lv.block_start[b + 1];
      for (Eigen::Index i = lo; i < hi; ++i) {
        double d = 0, off_block = 0;
        for (int e = outer[i]; e < outer[i + 1]; ++e) {
          if (inner[e] == i) {
            d += val[e];
          } else if (inner[e] < lo || inner[e] >= hi) {
            off_block += std::abs(val[e]);
          }
        }
        // A row without a positive diagonal (the filtered matrix of an isolated particle can
        // lump every entry away) is left out of the smoothing, as hypre's relaxation does.
        lv.d_inv[i] = d > 0 ? 1.0 / (d + off_block) : 0.0;
      }
    }
    lv.f.resize(n);
    lv.u.resize(n);
    lv.r.resize(n);
    lv.u_old.resize(n);
  }
  const RowMatrix& Ac = levels_.back().A;
  coarse_direct_ = Ac.rows() <= kDirectRows;
  if (coarse_direct_) coarse_.compute(Eigen::MatrixXd(Ac));
}

void ThreadedVCycle::apply(const Eigen::VectorXd& f, Eigen::VectorXd& u) const {
  const Level& top = levels_.front();
  top.f = f;
  cycle(0);
  u = top.u;
}

/// One Gauss-Seidel sweep on lv.u against lv.f: inside a block in row order (forward) or
/// reverse row order (backward) with the newest values; across blocks with the values from
/// before the sweep.
void ThreadedVCycle::sweep(const Level& lv, bool forward) const {
  const int* outer = lv.A.outerIndexPtr();
  const int* inner = lv.A.innerIndexPtr();
  const double* val = lv.A.valuePtr();
  const auto nb = static_cast<Eigen::Index>(lv.block_start.size()) - 1;
  if (nb > 1) lv.u_old = lv.u;
  double* u = lv.u.data();
  const double* u_old = lv.u_old.data();
  const double* f = lv.f.data();
  const double* d_inv = lv.d_inv.data();
#pragma omp parallel for schedule(static, 1) if (nb > 1)
  for (Eigen::Index b = 0; b < nb; ++b) {
    const Eigen::Index lo = lv.block_start[static_cast<std::size_t>(b)];
    const Eigen::Index hi = lv.block_start[static_cast<std::size_t>(b) + 1];
    auto relax = [&](Eigen::Index i) {
      double s = f[i];
      for (int e = outer[i]; e < outer[i + 1]; ++e) {
        const int j = inner[e];
        s -= val[e] * (j >= lo && j < hi ? u[j] : u_old[j]);
      }
      u[i] += s * d_inv[i];
    };
    if (forward) {
      for (Eigen::Index i = lo; i < hi; ++i) relax(i);
    } else {
      for (Eigen::Index i = hi - 1; i >= lo; --i) relax(i);
    }
  }
}

void ThreadedVCycle::cycle(std::size_t l) const {
  const Level& lv = levels_[l];
  if (l + 1 == levels_.size()) {
    if (coarse_direct_) {
      lv.u = coarse_.solve(lv.f);
    } else {
      lv.u.setZero();
      sweep(lv, true);
      sweep(lv, false);
    }
    return;
  }
  lv.u.setZero();
  sweep(lv, true);
  multiply_rows(lv.A, lv.u, lv.r, kThreadedRows);
  lv.r = lv.f - lv.r;
  const Level& next = levels_[l + 1];
  multiply_rows(lv.R, lv.r, next.f, kThreadedRows);
  cycle(l + 1);
  multiply_rows(lv.P, next.u, lv.r, kThreadedRows);
  lv.u += lv.r;
  sweep(lv, false);
}

}  // namespace porosph
