#include "porosph/solver/projection.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "porosph/boundary/free_surface.hpp"
#include "porosph/boundary/walls.hpp"
#include "porosph/core/error.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/physics/shifting.hpp"
#include "porosph/physics/viscosity.hpp"
#include "porosph/solver/time_step.hpp"

namespace porosph {

namespace {

/// Largest value of f(i) over fluid particles (0 if none).
template <class F>
Real max_over_fluid(const ParticleStore& ps, F&& f) {
  Real m = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.kind[i] == ParticleKind::fluid) m = std::max(m, f(i));
  return m;
}

/// Darcy-Forchheimer drag applied semi-implicitly (METHOD.md §2):
/// v* = (v + dt f) / (1 + dt (a + b |v|)), stable however short 1/a is against dt.
VecD semi_implicit_drag(const VecD& v, const VecD& f, Real dt, Real a, Real b) {
  return (v + dt * f) / (1.0 + dt * (a + b * norm(v)));
}

}  // namespace

ProjectionSolver::ProjectionSolver(SolverParams params)
    : p_(std::move(params)),
      kernel_(p_.make_kernel()),
      skin_(0.5 * p_.h),
      grid_(p_.periodicity, kernel_support(kernel_) + skin_),
      ppe_solver_(p_.ppe_solver, p_.ppe_tolerance, p_.ppe_max_iterations) {}

Real ProjectionSolver::next_dt(const ParticleStore& ps) const {
  const Real u_max = max_over_fluid(ps, [&](std::size_t i) { return norm(ps.u[i]); });
  const Real f_max = std::max(norm(p_.gravity), max_accel_);
  return stable_time_step(TimeStepLimits{p_.cfl, p_.h, p_.nu, p_.dt_max}, u_max, f_max);
}

void ProjectionSolver::rebuild_neighbors(ParticleStore& ps) {
  ScopedPhase timer(timers_, Phase::neighbors);
  ps.permute(cell_sorted_order(grid_, ps.r));
  nl_.build(grid_, p_.periodicity, ps.r, kernel_support(kernel_) + skin_);
  r_at_build_ = ps.r;
}

void ProjectionSolver::refresh_neighbors(const ParticleStore& ps) {
  nl_.build(grid_, p_.periodicity, ps.r, kernel_support(kernel_) + skin_);
  r_at_build_ = ps.r;
}

void ProjectionSolver::ensure_neighbors_current(const ParticleStore& ps) {
  const Real moved = max_over_fluid(
      ps, [&](std::size_t i) { return norm(p_.periodicity.delta(ps.r[i], r_at_build_[i])); });
  if (moved > 0.5 * skin_) refresh_neighbors(ps);
}

void ProjectionSolver::predictor(ParticleStore& ps, Real dt) {
  ScopedPhase timer(timers_, Phase::predictor);
  const PairContext ctx = pair_context(ps);
  extrapolate_wall_velocity(kernel_, ctx, ps);
  accel_.assign(ps.size(), VecD{});
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      ps.r0[i] = ps.r[i];
      ps.u0[i] = ps.u[i];
      if (ps.kind[i] != ParticleKind::fluid) return;
      const VecD f =
          p_.gravity + viscous_acceleration_morris1997(k, ctx, ps, i, p_.nu, p_.rho0, p_.eta2());
      accel_[i] = f;
    });
  });
  // Update after all accelerations are known (the viscous term reads neighbours' velocities).
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    Real a = 0, b = 0;
    if (ps.zone[i] >= 0) {
      const PorousZone& z = p_.porous_zones[static_cast<std::size_t>(ps.zone[i])];
      a = darcy_coefficient(z, ps.n[i], p_.nu);
      b = forchheimer_coefficient(z, ps.n[i]);
    }
    ps.u[i] = semi_implicit_drag(ps.u0[i], accel_[i], dt, a, b);
    ps.r[i] = ps.r0[i] + dt * ps.u[i];
    p_.periodicity.wrap(ps.r[i]);
  });
}

void ProjectionSolver::density_and_surface(ParticleStore& ps, StepStats& st) {
  ScopedPhase timer(timers_, Phase::density);
  ensure_neighbors_current(ps);
  const PairContext ctx = pair_context(ps);
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      ps.rho[i] = ps.kind[i] == ParticleKind::fluid ? density_summation(k, ctx, ps.m, i)
                                                    : ps.n[i] * p_.rho0;
    });
  });
  st.surface_particles = mark_free_surface(ps, p_.rho0, p_.free_surface_threshold);
  if (std::getenv("FS_DIVR")) {
    const double thr = std::atof(std::getenv("FS_DIVR"));
    visit_kernel(kernel_, [&](const auto& k) {
      for_each_particle(ps.size(), [&](std::size_t i) {
        if (ps.kind[i] != ParticleKind::fluid) return;
        Real dr = 0;
        for_each_neighbor(ctx, i, [&](std::size_t j, const VecD&, Real r) {
          dr -= ps.m[j] / (ps.n[j] * p_.rho0) * k.F(r) * r * r;
        });
        if (dr < thr) ps.surface[i] = 1;
      });
    });
    st.surface_particles = 0;
    for (auto s : ps.surface) st.surface_particles += s;
  }
}

void ProjectionSolver::assemble_ppe(const ParticleStore& ps, Real dt) {
  ScopedPhase timer(timers_, Phase::ppe_assembly);
  const std::size_t n = ps.size();
  const PairContext ctx = pair_context(ps);
  const Real eta2 = p_.eta2();

  // Unknowns: interior fluid, and walls that have a fluid neighbour.
  std::vector<std::uint8_t> unknown(n, 0);
  for_each_particle(n, [&](std::size_t i) {
    if (ps.kind[i] == ParticleKind::fluid) {
      unknown[i] = ps.surface[i] ? 0 : 1;
      return;
    }
    bool touches_fluid = false;
    for_each_neighbor(ctx, i, [&](std::size_t j, const VecD&, Real) {
      touches_fluid = touches_fluid || ps.kind[j] == ParticleKind::fluid;
    });
    unknown[i] = touches_fluid ? 1 : 0;
  });
  ppe_.row_of.assign(n, -1);
  ppe_.particle_of_row.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (!unknown[i]) continue;
    ppe_.row_of[i] = static_cast<std::int32_t>(ppe_.particle_of_row.size());
    ppe_.particle_of_row.push_back(i);
  }
  const auto rows = static_cast<Eigen::Index>(ppe_.particle_of_row.size());

  // A neighbour takes part if it is an unknown or a Dirichlet (free-surface fluid) particle.
  auto takes_part = [&](std::size_t j) {
    return unknown[j] || ps.kind[j] == ParticleKind::fluid;
  };
  std::vector<Eigen::Index> nnz(static_cast<std::size_t>(rows) + 1, 0);
  for_each_particle(static_cast<std::size_t>(rows), [&](std::size_t row) {
    const std::size_t i = ppe_.particle_of_row[row];
    Eigen::Index c = 1;
    for_each_neighbor(ctx, i, [&](std::size_t j, const VecD&, Real) { c += unknown[j]; });
    nnz[row + 1] = c;
  });
  for (std::size_t r = 1; r < nnz.size(); ++r) nnz[r] += nnz[r - 1];

  auto& A = ppe_.A;
  A.resize(rows, rows);
  A.resizeNonZeros(nnz.back());
  std::copy(nnz.begin(), nnz.end(), A.outerIndexPtr());
  ppe_.rhs.resize(rows);
  std::vector<std::uint8_t> has_dirichlet(static_cast<std::size_t>(rows), 0);

  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(static_cast<std::size_t>(rows), [&](std::size_t row) {
      const std::size_t i = ppe_.particle_of_row[row];
      const bool wall = ps.kind[i] == ParticleKind::wall;
      auto* cols = A.innerIndexPtr() + nnz[row];
      auto* vals = A.valuePtr() + nnz[row];
      std::vector<std::pair<int, double>> entries;
      entries.reserve(static_cast<std::size_t>(nnz[row + 1] - nnz[row]));
      Real diag = 0, wall_source = 0, div = 0;
      for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r) {
        if (!takes_part(j)) return;
        const Real F = k.F(r);
        const Real c = ppe_laplacian_shao_lo2003_coeff(ps.m[j], ps.rho[i], ps.rho[j], F, r * r, eta2);
        diag -= c;
        if (unknown[j]) {
          entries.emplace_back(ppe_.row_of[j], c);
        } else {
          has_dirichlet[row] = 1;
        }
        if (wall) wall_source += c * dot(p_.gravity, r_ij);
        const VecD u_j = ps.kind[j] == ParticleKind::fluid ? ps.u[j] : VecD{};
        div += divergence_pair(ps.m[j], ps.u[i] - u_j, F, r_ij);
      });
      entries.emplace_back(static_cast<int>(row), diag);
      std::sort(entries.begin(), entries.end());
      for (std::size_t e = 0; e < entries.size(); ++e) {
        cols[e] = entries[e].first;
        vals[e] = entries[e].second;
      }
      if (wall) {
        ppe_.rhs[static_cast<Eigen::Index>(row)] = -p_.rho0 * wall_source;
        return;
      }
      const Real rho_ref = ps.n[i] * p_.rho0;
      const Real b_density = (rho_ref - ps.rho[i]) / (rho_ref * dt * dt);
      const Real b_divergence = div / ps.rho[i] / dt;
      Real b = b_density;
      if (p_.ppe_source == PpeSourceKind::divergence) b = b_divergence;
      if (p_.ppe_source == PpeSourceKind::mixed)
        b = p_.ppe_mixed_weight * b_density + (1.0 - p_.ppe_mixed_weight) * b_divergence;
      ppe_.rhs[static_cast<Eigen::Index>(row)] = -b;
    });
  });
  ppe_.singular =
      rows > 0 && std::none_of(has_dirichlet.begin(), has_dirichlet.end(), [](auto v) { return v; });
}

void ProjectionSolver::solve_ppe(ParticleStore& ps, StepStats& st) {
  ScopedPhase timer(timers_, Phase::ppe_solve);
  const auto rows = static_cast<Eigen::Index>(ppe_.particle_of_row.size());
  ppe_x_.resize(rows);
  for (Eigen::Index r = 0; r < rows; ++r) ppe_x_[r] = ps.p[ppe_.particle_of_row[static_cast<std::size_t>(r)]];
  const PpeResult res = ppe_solver_.solve(ppe_, ppe_x_);
  st.ppe_iterations = res.iterations;
  st.ppe_residual = res.residual;
  st.ppe_singular = ppe_.singular;
  st.unknowns = static_cast<std::size_t>(rows);
  if (!res.converged) {
    throw InstabilityError(fmt::format(
        "pressure Poisson equation did not converge: relative residual {:.3e} after {} "
        "iterations (numerics.ppe.tolerance {:.1e}, numerics.ppe.max_iterations {})",
        res.residual, res.iterations, p_.ppe_tolerance, p_.ppe_max_iterations));
  }
  std::fill(ps.p.begin(), ps.p.end(), 0.0);
  for (Eigen::Index r = 0; r < rows; ++r) ps.p[ppe_.particle_of_row[static_cast<std::size_t>(r)]] = ppe_x_[r];
}

void ProjectionSolver::corrector(ParticleStore& ps, Real dt) {
  ScopedPhase timer(timers_, Phase::corrector);
  const PairContext ctx = pair_context(ps);
  std::vector<VecD> grad(ps.size());
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid) return;
      VecD g{};
      const Real p_i = ps.p[i], rho_i = ps.rho[i];
      for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r) {
        const Real F = k.F(r);
        if (p_.pressure_gradient == PressureGradientKind::symmetric) {
          g += grad_p_symmetric_pair(ps.m[j], p_i, rho_i, ps.p[j], ps.rho[j], F, r_ij);
        } else {
          g += grad_p_difference_pair(ps.m[j] / ps.rho[j], p_i, ps.p[j], F, r_ij) / rho_i;
        }
      });
      grad[i] = g;
    });
  });
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    ps.u[i] -= dt * grad[i];
    accel_[i] = (ps.u[i] - ps.u0[i]) / dt;
    ps.r[i] = ps.r0[i] + 0.5 * dt * (ps.u0[i] + ps.u[i]);
    p_.periodicity.wrap(ps.r[i]);
  });
  max_accel_ = max_over_fluid(ps, [&](std::size_t i) { return norm(accel_[i]); });
}

void ProjectionSolver::diagnostics(ParticleStore& ps, StepStats& st) {
  ensure_neighbors_current(ps);
  const PairContext ctx = pair_context(ps);
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid) return;
      Real div = 0;
      for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r) {
        const VecD u_j = ps.kind[j] == ParticleKind::fluid ? ps.u[j] : VecD{};
        div += divergence_pair(ps.m[j], ps.u[i] - u_j, k.F(r), r_ij);
      });
      ps.div_u[i] = div / ps.rho[i];
    });
  });
  st.max_speed = max_over_fluid(ps, [&](std::size_t i) { return norm(ps.u[i]); });
  st.max_div_u = max_over_fluid(
      ps, [&](std::size_t i) { return ps.surface[i] ? 0.0 : std::abs(ps.div_u[i]); });
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    const bool finite = std::isfinite(ps.r[i][0]) && std::isfinite(ps.r[i][1]) &&
                        std::isfinite(ps.u[i][0]) && std::isfinite(ps.u[i][1]) &&
                        std::isfinite(ps.p[i]);
    if (!finite)
      throw InstabilityError(fmt::format("non-finite value on particle id {} at ({:.6g}, {:.6g})",
                                         ps.id[i], ps.r0[i][0], ps.r0[i][1]));
    if (!p_.periodicity.inside(ps.r[i]))
      throw InstabilityError(fmt::format(
          "particle id {} left the domain at ({:.6g}, {:.6g}) with speed {:.4g} m/s", ps.id[i],
          ps.r[i][0], ps.r[i][1], norm(ps.u[i])));
  }
}

StepStats ProjectionSolver::step(ParticleStore& ps, Real dt_cap) {
  StepStats st;
  rebuild_neighbors(ps);
  const Real dt_stable = next_dt(ps);
  if (!(dt_stable >= p_.dt_min))
    throw InstabilityError(fmt::format("time step {:.3e} s fell below numerics.dt_min {:.3e} s",
                                       dt_stable, p_.dt_min));
  const Real dt = std::min(dt_stable, dt_cap);
  st.dt = dt;
  predictor(ps, dt);
  density_and_surface(ps, st);
  assemble_ppe(ps, dt);
  solve_ppe(ps, st);
  corrector(ps, dt);
  if (p_.shifting) {
    ensure_neighbors_current(ps);
    const Real u_max = max_over_fluid(ps, [&](std::size_t i) { return norm(ps.u[i]); });
    const ShiftingParams sp{p_.dx, p_.shifting_coefficient * p_.h * u_max * dt, 0.2};
    st.max_shift = apply_shifting_lind2012(kernel_, pair_context(ps), ps, sp);
  }
  diagnostics(ps, st);
  return st;
}

}  // namespace porosph
