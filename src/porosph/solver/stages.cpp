#include "porosph/solver/stages.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "porosph/boundary/free_surface.hpp"
#include "porosph/boundary/walls.hpp"
#include "porosph/core/error.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/physics/shifting.hpp"
#include "porosph/physics/turbulence.hpp"
#include "porosph/physics/viscosity.hpp"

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

/// Velocity divergence (div u)_i with walls at rest, at the current positions
/// (divergence_pair_walls, ppe.hpp).
template <class K>
Real divergence_at(const K& k, const PairContext& ctx, const ParticleStore& ps, std::size_t i) {
  Real div = 0;
  for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
    div += divergence_pair_walls(ps, i, j, r_ij, k.F(r, s));
  });
  return div / ps.rho[i];
}

/// Right-hand side b_i of the paper's div(grad p / rho)_i = b_i, its density part here and its
/// divergence part added by the assembly in its own pass over the neighbours (ppe.hpp,
/// FusedDivergence). Fluid: the density-invariant source of Shao & Lo (2003), paper eq. 16,
/// (n rho0 - rho*) / (n rho0 dt^2). Wall: div u* / dt with the wall at rest. The
/// no-penetration jump of u* across the wall is shared by the fluid and the wall particles of
/// each pair; without the wall half the projection would remove only half of the normal
/// velocity (docs/decisions/0001-walls.md).
Real ppe_density_source(const ParticleStore& ps, std::size_t i, Real dt, Real rho0) {
  if (ps.kind[i] == ParticleKind::wall) return 0.0;
  const Real rho_ref = ps.n_ref[i] * rho0;
  return (rho_ref - ps.rho[i]) / (rho_ref * dt * dt);
}

/// The sane band of the summation density rho* of a fluid particle, as multiples of n rho0
/// (docs/reliability.md): above 1.5 particles have been driven into one another or into a wall
/// (a compressed lattice of spacing dx/sqrt(1.5) ~ 0.8 dx; the PPE keeps rho* within a few per
/// cent of n rho0 in a healthy run); below 0.2, on a particle not on the free surface, the
/// particle has lost its neighbours without being flagged (only possible when
/// numerics.free_surface_threshold < 0.2).
constexpr Real kDensityBandLow = 0.2;
constexpr Real kDensityBandHigh = 1.5;

/// The failure of a PPE solve: the residual, the cap, and the particle with the largest
/// residual |b - A x| (the worst unknown), with its predicted position and density.
std::string ppe_failure_message(const PpeResult& res, const SolverParams& p,
                                const Eigen::SparseMatrix<double, Eigen::RowMajor>& A,
                                const Eigen::VectorXd& b, const Eigen::VectorXd& x,
                                const std::vector<std::size_t>& slot_of_row,
                                const ParticleStore& ps) {
  std::string msg = fmt::format(
      "pressure Poisson equation did not converge: relative residual {:.3e} after {} "
      "iterations (numerics.ppe.tolerance {:.1e}, numerics.ppe.max_iterations {})",
      res.residual, res.iterations, p.ppe_tolerance, p.ppe_max_iterations);
  if (!res.failure.empty()) msg += "; " + res.failure;
  if (!std::isfinite(res.residual) && res.failure.empty()) {
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const std::string bad = ps.kind[i] == ParticleKind::fluid ? non_finite_field(ps, i) : "";
      if (!bad.empty())
        return msg + fmt::format(
                         "; non-finite {} on particle id {} (at ({:.6g}, {:.6g}) at the "
                         "start of the step)",
                         bad, ps.id[i], ps.r0[i][0], ps.r0[i][1]);
    }
  }
  if (A.rows() == 0 || A.rows() != b.size() || A.cols() != x.size()) return msg;
  const Eigen::VectorXd r = b - A * x;
  Eigen::Index worst = 0;
  for (Eigen::Index k = 0; k < r.size(); ++k) {
    if (!std::isfinite(r[k])) {
      worst = k;
      break;
    }
    if (std::abs(r[k]) > std::abs(r[worst])) worst = k;
  }
  const std::size_t i = slot_of_row[static_cast<std::size_t>(worst)];
  return msg + fmt::format(
                   "; largest residual {:.3e} at particle id {} at ({:.6g}, {:.6g}), "
                   "rho* = {:.6g} kg/m^3, p = {:.6g} Pa",
                   r[worst], ps.id[i], ps.r[i][0], ps.r[i][1], ps.rho[i], x[worst]);
}

/// The stage's pressure solve statistics into the step's.
void record_solve(StepStats& st, const PpeResult& res, bool singular, std::size_t unknowns) {
  st.ppe_iterations = res.iterations;
  st.ppe_residual = res.residual;
  st.ppe_singular = singular;
  st.unknowns = unknowns;
}

}  // namespace

void update_porosity(const SolverParams& p, ParticleStore& ps) {
  if (p.porous_zones.empty()) return;
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    const PorositySample s = porosity_at(p.porous_zones, ps.r[i], p.porosity_field);
    ps.n[i] = s.n;
    ps.n_ref[i] = s.n_ref;
    ps.zone[i] = s.zone;
  });
}

std::string non_finite_field(const ParticleStore& ps, std::size_t i) {
  auto bad = [](const VecD& v) { return !std::isfinite(v[0]) || !std::isfinite(v[1]); };
  if (bad(ps.r[i])) return fmt::format("position r = ({}, {}) m", ps.r[i][0], ps.r[i][1]);
  if (bad(ps.u[i])) return fmt::format("velocity u = ({}, {}) m/s", ps.u[i][0], ps.u[i][1]);
  if (!std::isfinite(ps.p[i])) return fmt::format("pressure p = {} Pa", ps.p[i]);
  if (!std::isfinite(ps.rho[i])) return fmt::format("density rho* = {} kg/m^3", ps.rho[i]);
  return "";
}

// ---------------------------------------------------------------------------------------------
// Predictor

Predictor::Predictor(const SolverParams& p, const Kernel& kernel)
    : p_(p), kernel_(kernel), turbulent_(p.turbulence == TurbulenceKind::smagorinsky) {}

void Predictor::update_eddy_viscosity(const ParticleStore& ps, const PairContext& ctx) {
  nu_t_.assign(ps.size(), 0.0);
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid) return;
      nu_t_[i] = smagorinsky_viscosity(p_.smagorinsky_cs, p_.dx,
                                       strain_rate_magnitude(k, ctx, ps, i, p_.rho0));
    });
  });
  max_nu_t_ = nu_t_.empty() ? 0.0 : *std::max_element(nu_t_.begin(), nu_t_.end());
}

void Predictor::run(StepData& d) {
  ScopedPhase timer(d.timers, Phase::predictor);
  ParticleStore& ps = d.ps;
  const PairContext ctx = d.neighbors.pair_context(ps);
  extrapolate_wall_velocity(kernel_, ctx, ps);
  force_.assign(ps.size(), VecD{});
  if (turbulent_) update_eddy_viscosity(ps, ctx);
  const std::vector<Real>* nu_t = turbulent_ ? &nu_t_ : nullptr;
  const VecD body = d.body;
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      ps.r0[i] = ps.r[i];
      ps.u0[i] = ps.u[i];
      if (ps.kind[i] != ParticleKind::fluid) return;
      force_[i] =
          body + viscous_acceleration_morris1997(k, ctx, ps, i, p_.nu, p_.rho0, p_.eta2(), nu_t);
    });
  });
  // Update after all forces are known (the viscous term reads neighbours' velocities).
  drag_scale_.assign(ps.size(), 1.0);
  const Real dt = d.dt;
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    Real a = 0, b = 0;
    if (ps.zone[i] >= 0) {
      const PorousZone& z = p_.porous_zones[static_cast<std::size_t>(ps.zone[i])];
      a = darcy_coefficient(z, ps.n[i], p_.nu);
      b = forchheimer_coefficient(z, ps.n[i]);
      drag_scale_[i] = 1.0 / (1.0 + dt * (a + b * norm(ps.u0[i])));
    }
    ps.u[i] = semi_implicit_drag(ps.u0[i], force_[i], dt, a, b);
  });
  d.drag_scale = &drag_scale_;
}

void DampingZoneRelaxation::run(StepData& d) {
  ScopedPhase timer(d.timers, Phase::predictor);
  ParticleStore& ps = d.ps;
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    ps.u[i] += relaxed_velocity(z_, ps.r0[i], ps.u0[i], d.dt) - ps.u0[i];
  });
}

// ---------------------------------------------------------------------------------------------
// Density and free surface

DensityAndSurface::DensityAndSurface(const SolverParams& p, const Kernel& kernel)
    : p_(p),
      kernel_(kernel),
      porous_(std::any_of(p.porous_zones.begin(), p.porous_zones.end(),
                          [](const PorousZone& z) { return z.porosity < 1.0; })) {}

void DensityAndSurface::run(StepData& d) {
  ParticleStore& ps = d.ps;
  d.neighbors.ensure_current(ps);
  ScopedPhase timer(d.timers, Phase::density);
  const PairContext ctx = d.neighbors.pair_context(ps);
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      ps.rho[i] = ps.kind[i] == ParticleKind::fluid ? density_summation(k, ctx, ps.m, i)
                                                    : ps.n[i] * p_.rho0;
    });
  });
  d.stats.surface_particles =
      porous_ ? mark_free_surface_porous(kernel_, ctx, ps, p_.rho0, p_.free_surface_threshold)
              : mark_free_surface(kernel_, ctx, ps, p_.rho0, p_.free_surface_threshold);
}

// ---------------------------------------------------------------------------------------------
// The production scheme's projection

Projection::Projection(const SolverParams& p, const Kernel& kernel)
    : p_(p),
      kernel_(kernel),
      gravity_split_(p.nonperiodic_gravity()),
      kernel_reference_(p.porosity_field.kernel_reference != nullptr),
      projection_(p.ppe_solver, p.ppe_tolerance, p.ppe_max_iterations) {}

void Projection::run(StepData& d) {
  ScopedPhase timer(d.timers, Phase::ppe_solve);
  const PairContext ctx = d.neighbors.pair_context(d.ps);
  const ProjectionResult res =
      projection_.project(d.ps, ProjectionInput{ctx, kernel_, d.dt, p_.rho0, p_.dx, gravity_split_,
                                                *d.drag_scale, kernel_reference_});
  record_solve(d.stats, res.solve, res.singular, res.unknowns);
  if (!res.solve.converged)
    throw InstabilityError(ppe_failure_message(res.solve, p_, projection_.matrix(),
                                               projection_.rhs(), projection_.solution(),
                                               projection_.slot_of_row(), d.ps));
}

// ---------------------------------------------------------------------------------------------
// The paper's scheme: the projection at r*

void PredictPositions::run(StepData& d) {
  ParticleStore& ps = d.ps;
  d.neighbors.release_pairs(ps);
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    ps.r[i] = ps.r0[i] + d.dt * ps.u[i];
    p_.periodicity.wrap(ps.r[i]);
  });
  // The projection works at r*: reference density n(r*) rho0, free surface, gradient factor.
  update_porosity(p_, ps);
}

ShaoLoPressure::ShaoLoPressure(const SolverParams& p, const Kernel& kernel)
    : p_(p), kernel_(kernel), solver_(p.ppe_solver, p.ppe_tolerance, p.ppe_max_iterations) {}

void ShaoLoPressure::run(StepData& d) {
  assemble(d);
  solve(d);
  correct(d);
}

void ShaoLoPressure::assemble(StepData& d) {
  ScopedPhase timer(d.timers, Phase::ppe_assembly);
  ParticleStore& ps = d.ps;
  const PairContext ctx = d.neighbors.pair_context(ps);
  source_.assign(ps.size(), 0.0);
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.surface[i]) {
      ps.p[i] = 0.0;  // the Dirichlet value
      return;
    }
    source_[i] = ppe_density_source(ps, i, d.dt, p_.rho0);
  });
  // Wall rows take the divergence source; fluid rows the density-invariant one alone.
  const FusedDivergence div{d.dt, 0.0};
  assemble_ppe_system(PpeAssembly{ps, ctx, kernel_, p_.eta2(), source_, &div}, ppe_);
}

void ShaoLoPressure::solve(StepData& d) {
  ScopedPhase timer(d.timers, Phase::ppe_solve);
  ParticleStore& ps = d.ps;
  const auto rows = static_cast<Eigen::Index>(ppe_.particle_of_row.size());
  x_.resize(rows);
  for (Eigen::Index r = 0; r < rows; ++r)
    x_[r] = ps.p[ppe_.particle_of_row[static_cast<std::size_t>(r)]];
  // The particle ids of the rows let the AMG hierarchy serve several steps (AmgHierarchy).
  row_ids_.resize(static_cast<std::size_t>(rows));
  for (std::size_t r = 0; r < row_ids_.size(); ++r) row_ids_[r] = ps.id[ppe_.particle_of_row[r]];
  const PpeResult res = solver_.solve(ppe_, x_, &row_ids_);
  record_solve(d.stats, res, ppe_.singular, static_cast<std::size_t>(rows));
  if (!res.converged)
    throw InstabilityError(
        ppe_failure_message(res, p_, ppe_.A, ppe_.rhs, x_, ppe_.particle_of_row, ps));
  std::fill(ps.p.begin(), ps.p.end(), 0.0);
  for (Eigen::Index r = 0; r < rows; ++r)
    ps.p[ppe_.particle_of_row[static_cast<std::size_t>(r)]] = x_[r];
  extrapolate_wall_pressure(kernel_, d.neighbors.pair_context(ps), ps, p_.rho0, d.body);
}

void ShaoLoPressure::correct(StepData& d) {
  ScopedPhase timer(d.timers, Phase::corrector);
  ParticleStore& ps = d.ps;
  const PairContext ctx = d.neighbors.pair_context(ps);
  std::vector<VecD> grad(ps.size());
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid) return;
      VecD g{};
      const Real p_i = ps.p[i], rho_i = ps.rho[i];
      for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
        g += grad_p_symmetric_pair(ps.m[j], p_i, rho_i, ps.p[j], ps.rho[j], k.F(r, s), r_ij);
      });
      // The sums above give grad p / (n rho0); the pore water feels grad p / rho0
      // (docs/porous.md §5): scale by n_i (exactly 1 in clear water).
      grad[i] = ps.n[i] * g;
    });
  });
  const std::vector<Real>& s = *d.drag_scale;
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    // Pressure implicit with the drag: v = (v + dt (f - grad p / rho0)) / (1 + dt (a + b|v|)).
    ps.u[i] -= (d.dt * s[i]) * grad[i];
    ps.grad_p[i] = ps.rho[i] * grad[i] / ps.n[i];
  });
}

// ---------------------------------------------------------------------------------------------
// The stages after the pressure

void AdvancePositions::run(StepData& d) {
  ScopedPhase timer(d.timers, Phase::corrector);
  ParticleStore& ps = d.ps;
  d.neighbors.release_pairs(ps);
  accel_.resize(ps.size());
  const Real dt = d.dt;
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    accel_[i] = (ps.u[i] - ps.u0[i]) / dt;
    ps.r[i] = ps.r0[i] + dt * (w_ * ps.u0[i] + (1.0 - w_) * ps.u[i]);
    per_.wrap(ps.r[i]);
  });
  max_accel_ = max_over_fluid(ps, [&](std::size_t i) { return norm(accel_[i]); });
}

void Shifting::run(StepData& d) {
  ScopedPhase timer(d.timers, Phase::shifting);
  ParticleStore& ps = d.ps;
  d.neighbors.ensure_current(ps);
  const Real u_max = max_over_fluid(ps, [&](std::size_t i) { return norm(ps.u[i]); });
  const ShiftingParams sp{p_.dx, p_.shifting_coefficient * p_.h * u_max * d.dt, 0.2, p_.rho0};
  d.neighbors.build_pairs(ps);
  const Shift shift = shifting_lind2012(kernel_, d.neighbors.pair_context(ps), ps, sp);
  d.neighbors.release_pairs(ps);
  d.stats.max_shift = apply_shift(shift, p_.periodicity, ps);
}

void InitialDamping::run(StepData& d) {
  if (d.time >= duration_) return;
  const Real factor = std::exp(-d.dt / timescale_);
  ParticleStore& ps = d.ps;
  for_each_particle(ps.size(), [&](std::size_t i) { ps.u[i] *= factor; });
}

void Diagnostics::run(StepData& d) {
  ScopedPhase timer(d.timers, Phase::diagnostics);
  ParticleStore& ps = d.ps;
  StepStats& st = d.stats;
  d.neighbors.ensure_current(ps);
  // The positions are those of the next step's start: its stages at r_n take the list back.
  d.neighbors.build_pairs(ps);
  const PairContext ctx = d.neighbors.pair_context(ps);
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] == ParticleKind::fluid) ps.div_u[i] = divergence_at(k, ctx, ps, i);
    });
  });
  st.max_speed = max_over_fluid(ps, [&](std::size_t i) { return norm(ps.u[i]); });
  st.max_div_u = max_over_fluid(
      ps, [&](std::size_t i) { return ps.surface[i] ? 0.0 : std::abs(ps.div_u[i]); });
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    const std::string bad = non_finite_field(ps, i);
    if (!bad.empty())
      throw InstabilityError(fmt::format(
          "non-finite {} on particle id {} (at ({:.6g}, {:.6g}) at the start of the step)", bad,
          ps.id[i], ps.r0[i][0], ps.r0[i][1]));
    if (!p_.periodicity.inside(ps.r[i]))
      throw InstabilityError(
          fmt::format("particle id {} left the domain at ({:.6g}, {:.6g}) with speed {:.4g} m/s",
                      ps.id[i], ps.r[i][0], ps.r[i][1], norm(ps.u[i])));
    const Real rho_ref = ps.n_ref[i] * p_.rho0;
    if (ps.rho[i] > kDensityBandHigh * rho_ref ||
        (!ps.surface[i] && ps.rho[i] < kDensityBandLow * rho_ref)) {
      // With numerics.porosity_reference kernel the band is about n_ref, not n.
      const bool kernel = ps.n_ref[i] != ps.n[i];
      const char* unit = kernel ? "n_ref rho0" : "n rho0";
      throw InstabilityError(fmt::format(
          "density out of the sane band: particle id {} at ({:.6g}, {:.6g}) has rho* = {:.6g} "
          "kg/m^3 = {:.3f} {} (band [{}, {}] {}{}{})",
          ps.id[i], ps.r[i][0], ps.r[i][1], ps.rho[i], ps.rho[i] / rho_ref, unit, kDensityBandLow,
          kDensityBandHigh, unit, ps.surface[i] ? "" : ", not on the free surface",
          kernel ? fmt::format("; n {:.4g}, n_ref {:.4g}", ps.n[i], ps.n_ref[i]) : ""));
    }
  }
}

void DischargeDriveStage::run(StepData& d) {
  ScopedPhase timer(d.timers, Phase::diagnostics);
  StepStats& st = d.stats;
  st.inflow = sample_inflow(z_, d.ps, p_.periodicity, 2.0 * p_.dx);
  st.drive = drive_.force;
  if (st.inflow.count > 0) {
    const Real u_channel = z_.drive_on_channel ? channel_mean_velocity(d.ps) : st.inflow.u_mean;
    drive_.update(z_, st.inflow.u_mean, u_channel, d.dt);
  }
}

}  // namespace porosph
