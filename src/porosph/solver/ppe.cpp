#include "porosph/solver/ppe.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "porosph/solver/hypre_amg.hpp"
#include "porosph/solver/parallel_cg.hpp"

namespace porosph {

PpeResult PpeSolver::solve(PpeSystem& sys, Eigen::VectorXd& x,
                           const std::vector<std::int64_t>* row_ids) {
  return solve(sys.A, sys.rhs, sys.singular, nullptr, true, x, row_ids);
}

PpeResult PpeSolver::solve(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A,
                           Eigen::VectorXd& rhs, bool singular, const Eigen::VectorXd* weights,
                           bool symmetric, Eigen::VectorXd& x,
                           const std::vector<std::int64_t>* row_ids) {
  const auto n = A.rows();
  if (n == 0) return PpeResult{0, 0.0, true, {}};
  if (x.size() != n) x = Eigen::VectorXd::Zero(n);
  if (singular) {
    if (weights) {
      rhs.array() -= weights->dot(rhs) / weights->sum();
    } else {
      rhs.array() -= rhs.mean();
    }
  }
  if (!rhs.allFinite()) return PpeResult{0, std::numeric_limits<Real>::quiet_NaN(), false, {}};
  // A right-hand side at round-off level of the operator (uniform flow in a periodic box) has
  // no meaningful relative tolerance: the pressure does not change, unless the initial guess
  // is no solution at all. A non-singular system then has x = 0 (up to round-off): kept is
  // whichever of the guess and 0 leaves the smaller residual (the hydrostatic split starts
  // from p' = p - p_h with p = 0 at t = 0, a guess of -p_h, where its right-hand side is only
  // round-off, as with the local level of numerics.ppe.split_level).
  if (rhs.norm() <= 1e-13 * A.norm() * std::max(1.0, x.lpNorm<Eigen::Infinity>())) {
    if (rhs.squaredNorm() == 0.0 || (!singular && (rhs - A * x).norm() > rhs.norm())) x.setZero();
    return PpeResult{0, 0.0, true, {}};
  }
  PpeResult res;
  if (kind_ == PpeSolverKind::amg_pcg) {
    AmgOptions opt;
    opt.tolerance = tol_;
    opt.max_iterations = max_it_;
    opt.symmetric = symmetric;
    opt.singular = singular;
    // hypre's errors (a set-up it cannot do) make the solve fail as one that does not converge:
    // the step then stops as unstable, with the state at failure written.
    try {
      const AmgResult a = row_ids ? solve_boomeramg(A, rhs, x, opt, *row_ids, amg_)
                                  : solve_boomeramg(A, rhs, x, opt);
      res = PpeResult{a.iterations, a.residual, a.converged, {}};
    } catch (const std::runtime_error& e) {
      res = PpeResult{0, std::numeric_limits<Real>::infinity(), false, e.what()};
    }
  } else {
    const CgResult c = cg_jacobi(A, rhs, x, tol_, max_it_);
    res = PpeResult{c.iterations, c.residual, c.converged, {}};
  }
  if (singular) x.array() -= x.minCoeff();
  return res;
}

}  // namespace porosph

namespace porosph {

namespace {

/// Unknowns: interior fluid particles, and wall particles with a fluid neighbour.
std::vector<std::uint8_t> find_unknowns(const PpeAssembly& in) {
  const ParticleStore& ps = in.ps;
  std::vector<std::uint8_t> unknown(ps.size(), 0);
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] == ParticleKind::fluid) {
      unknown[i] = ps.surface[i] ? 0 : 1;
      return;
    }
    bool touches_fluid = false;
    for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD&, Real) {
      touches_fluid = touches_fluid || ps.kind[j] == ParticleKind::fluid;
    });
    unknown[i] = touches_fluid ? 1 : 0;
  });
  return unknown;
}

void number_rows(const std::vector<std::uint8_t>& unknown, PpeSystem& sys) {
  sys.row_of.assign(unknown.size(), -1);
  sys.particle_of_row.clear();
  for (std::size_t i = 0; i < unknown.size(); ++i) {
    if (!unknown[i]) continue;
    sys.row_of[i] = static_cast<std::int32_t>(sys.particle_of_row.size());
    sys.particle_of_row.push_back(i);
  }
}

}  // namespace

void assemble_ppe_system(const PpeAssembly& in, PpeSystem& sys) {
  const ParticleStore& ps = in.ps;
  const std::vector<std::uint8_t> unknown = find_unknowns(in);
  number_rows(unknown, sys);
  const std::size_t rows = sys.particle_of_row.size();

  // A neighbour takes part if it is an unknown or a Dirichlet (free-surface fluid) particle;
  // walls without fluid neighbours are left out.
  auto takes_part = [&](std::size_t j) { return unknown[j] || ps.kind[j] == ParticleKind::fluid; };

  std::vector<Eigen::Index> start(rows + 1, 0);
  for_each_particle(rows, [&](std::size_t row) {
    Eigen::Index c = 1;
    for_each_neighbor(in.ctx, sys.particle_of_row[row],
                      [&](std::size_t j, const VecD&, Real) { c += unknown[j]; });
    start[row + 1] = c;
  });
  for (std::size_t r = 1; r <= rows; ++r) start[r] += start[r - 1];

  auto& A = sys.A;
  const auto n_rows = static_cast<Eigen::Index>(rows);
  A.resize(n_rows, n_rows);
  A.resizeNonZeros(start.back());
  std::copy(start.begin(), start.end(), A.outerIndexPtr());
  sys.rhs.resize(n_rows);
  std::vector<std::uint8_t> has_dirichlet(rows, 0);

  // The divergence source (the paper's walls) is chosen here, once, not in the pair loop.
  auto assemble_rows = [&](auto with_divergence) {
    constexpr bool kDivergence = decltype(with_divergence)::value;
    visit_kernel(in.kernel, [&](const auto& k) {
      for_each_particle(rows, [&](std::size_t row) {
        const std::size_t i = sys.particle_of_row[row];
        auto* cols = A.innerIndexPtr() + start[row];
        auto* vals = A.valuePtr() + start[row];
        int e = 0;
        Real diag = 0, rhs = 0, div = 0;
        for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
          const Real F = k.F(r, s);
          if constexpr (kDivergence) div += divergence_pair_walls(ps, i, j, r_ij, F);
          if (!takes_part(j)) return;
          const Real c =
              ppe_laplacian_shao_lo2003_coeff(ps.m[j], ps.rho[i], ps.rho[j], F, r * r, in.eta2);
          diag -= c;
          if (unknown[j]) {
            cols[e] = sys.row_of[j];
            vals[e] = c;
            ++e;
          } else {
            rhs -= c * ps.p[j];
            has_dirichlet[row] = 1;
          }
        });
        cols[e] = static_cast<int>(row);
        vals[e] = diag;
        ++e;
        sort_row_by_column(cols, vals, e);
        Real b = in.source[i];
        if constexpr (kDivergence) {
          const Real div_u = div / ps.rho[i];
          const Real w = ps.kind[i] == ParticleKind::wall ? 1.0 : in.divergence->fluid_weight;
          b += (w == 1.0 ? div_u : w * div_u) / in.divergence->dt;
        }
        sys.rhs[static_cast<Eigen::Index>(row)] = rhs - b;
      });
    });
  };
  if (in.divergence != nullptr) {
    assemble_rows(std::true_type{});
  } else {
    assemble_rows(std::false_type{});
  }
  sys.singular = rows > 0 &&
                 std::none_of(has_dirichlet.begin(), has_dirichlet.end(), [](auto v) { return v; });
}

}  // namespace porosph
