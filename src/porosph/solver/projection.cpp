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
#include "porosph/physics/turbulence.hpp"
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

/// Right-hand side b_i of div(grad p / rho)_i = b_i, its density part here and its divergence
/// part added by the assembly in its own pass over the neighbours (ppe.hpp, FusedDivergence).
/// Fluid: the density-invariant source of Shao & Lo (2003), paper eq. 16,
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

/// "quantity (x, y)" of the first non-finite persistent field of slot i, or "".
std::string non_finite_field(const ParticleStore& ps, std::size_t i) {
  auto bad = [](const VecD& v) { return !std::isfinite(v[0]) || !std::isfinite(v[1]); };
  if (bad(ps.r[i])) return fmt::format("position r = ({}, {}) m", ps.r[i][0], ps.r[i][1]);
  if (bad(ps.u[i])) return fmt::format("velocity u = ({}, {}) m/s", ps.u[i][0], ps.u[i][1]);
  if (!std::isfinite(ps.p[i])) return fmt::format("pressure p = {} Pa", ps.p[i]);
  if (!std::isfinite(ps.rho[i])) return fmt::format("density rho* = {} kg/m^3", ps.rho[i]);
  return "";
}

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
        return msg + fmt::format("; non-finite {} on particle id {} (at ({:.6g}, {:.6g}) at the "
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
  return msg + fmt::format("; largest residual {:.3e} at particle id {} at ({:.6g}, {:.6g}), "
                           "rho* = {:.6g} kg/m^3, p = {:.6g} Pa",
                           r[worst], ps.id[i], ps.r[i][0], ps.r[i][1], ps.rho[i], x[worst]);
}

/// Why the stable time step fell below dt_min: a non-finite field, or the fastest particle and
/// the force bound that set it.
std::string dt_limit_message(const ParticleStore& ps, const SolverParams& p, Real max_accel,
                             Real dt) {
  std::string msg = fmt::format("time step {:.3e} s fell below numerics.dt_min {:.3e} s", dt,
                                p.dt_min);
  std::size_t fastest = ps.size();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    const std::string bad = non_finite_field(ps, i);
    if (!bad.empty())
      return msg + fmt::format(": particle id {} has a non-finite {}", ps.id[i], bad);
    if (fastest == ps.size() || norm(ps.u[i]) > norm(ps.u[fastest])) fastest = i;
  }
  msg += fmt::format(": body force |g| = {:.4g} m/s^2, largest acceleration of the last step "
                     "{:.4g} m/s^2",
                     norm(p.gravity), max_accel);
  if (fastest < ps.size())
    msg += fmt::format(", fastest particle id {} at ({:.6g}, {:.6g}) with speed {:.4g} m/s",
                       ps.id[fastest], ps.r[fastest][0], ps.r[fastest][1], norm(ps.u[fastest]));
  return msg;
}

}  // namespace

ProjectionSolver::ProjectionSolver(SolverParams params)
    : p_(std::move(params)),
      kernel_(p_.make_kernel()),
      skin_(0.5 * p_.h),
      grid_(p_.periodicity, kernel_support(kernel_) * p_.max_h_scale() + skin_),
      ppe_solver_(p_.ppe_solver, p_.ppe_tolerance, p_.ppe_max_iterations),
      projection_(p_.ppe_solver, p_.ppe_tolerance, p_.ppe_max_iterations) {
}

Real ProjectionSolver::next_dt(const ParticleStore& ps) const {
  const Real u_max = max_over_fluid(ps, [&](std::size_t i) { return norm(ps.u[i]); });
  const Real f_max = std::max(norm(p_.gravity), max_accel_);
  return stable_time_step(TimeStepLimits{p_.cfl, p_.h, p_.nu + max_nu_t_, p_.dt_max}, u_max,
                          f_max);
}

void ProjectionSolver::build_pairs(const ParticleStore& ps) {
  ScopedPhase timer(timers_, Phase::neighbors);
  pairs_.build(skin_context(ps));
}

void ProjectionSolver::resume_or_build_pairs(const ParticleStore& ps) {
  if (!pairs_.resume(skin_context(ps))) build_pairs(ps);
}

void ProjectionSolver::release_pairs(const ParticleStore& ps) { pairs_.release(skin_context(ps)); }

void ProjectionSolver::rebuild_neighbors(ParticleStore& ps) {
  release_pairs(ps);
  ScopedPhase timer(timers_, Phase::neighbors);
  ps.permute(cell_sorted_order(grid_, ps.r));
  nl_.build(grid_, p_.periodicity, ps.r, list_radius());
  r_at_build_ = ps.r;
}

void ProjectionSolver::refresh_neighbors(const ParticleStore& ps) {
  release_pairs(ps);
  nl_.build(grid_, p_.periodicity, ps.r, list_radius());
  r_at_build_ = ps.r;
}

bool ProjectionSolver::neighbors_stale(const ParticleStore& ps) const {
  if (r_at_build_.size() != ps.size()) return true;
  const Real moved = max_over_fluid(
      ps, [&](std::size_t i) { return norm(p_.periodicity.delta(ps.r[i], r_at_build_[i])); });
  return moved > 0.5 * skin_;
}

void ProjectionSolver::ensure_neighbors_current(const ParticleStore& ps) {
  ScopedPhase timer(timers_, Phase::neighbors);
  if (neighbors_stale(ps)) refresh_neighbors(ps);
}

void ProjectionSolver::update_eddy_viscosity(const ParticleStore& ps) {
  const PairContext ctx = pair_context(ps);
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

void ProjectionSolver::predictor(ParticleStore& ps, Real dt) {
  ScopedPhase timer(timers_, Phase::predictor);
  const PairContext ctx = pair_context(ps);
  extrapolate_wall_velocity(kernel_, ctx, ps);
  accel_.assign(ps.size(), VecD{});
  const bool turbulent = p_.turbulence == TurbulenceKind::smagorinsky;
  if (turbulent) update_eddy_viscosity(ps);
  const VecD body = body_force();
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      ps.r0[i] = ps.r[i];
      ps.u0[i] = ps.u[i];
      if (ps.kind[i] != ParticleKind::fluid) return;
      const VecD f = body + viscous_acceleration_morris1997(k, ctx, ps, i, p_.nu, p_.rho0,
                                                            p_.eta2(), turbulent ? &nu_t_ : nullptr);
      accel_[i] = f;
    });
  });
  // Update after all accelerations are known (the viscous term reads neighbours' velocities).
  drag_scale_.assign(ps.size(), 1.0);
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    Real a = 0, b = 0;
    if (ps.zone[i] >= 0) {
      const PorousZone& z = p_.porous_zones[static_cast<std::size_t>(ps.zone[i])];
      a = darcy_coefficient(z, ps.n[i], p_.nu);
      b = forchheimer_coefficient(z, ps.n[i]);
      drag_scale_[i] = 1.0 / (1.0 + dt * (a + b * norm(ps.u0[i])));
    }
    ps.u[i] = semi_implicit_drag(ps.u0[i], accel_[i], dt, a, b);
  });
  // Damping zone of a periodic flume (physics/damping_zone.hpp): the relaxation toward the
  // inflow profile is part of the predicted velocity, so the projection makes it
  // divergence-free. (A loop of its own: the loop above stays as it was without a zone.)
  // The relaxation acts on u_n, not on u*: relaxing u* would also damp this step's gravity
  // increment g dt inside the zone, a rotational forcing (s varies along x) that the projection
  // cannot remove and that stirs the water at the zone's ends
  // (docs/decisions/0005-damping-zone.md).
  if (p_.damping_zone.enabled) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid) return;
      ps.u[i] += relaxed_velocity(p_.damping_zone, ps.r0[i], ps.u0[i], dt) - ps.u0[i];
    });
  }
}

void ProjectionSolver::predict_positions(ParticleStore& ps, Real dt) {
  release_pairs(ps);
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    ps.r[i] = ps.r0[i] + dt * ps.u[i];
    p_.periodicity.wrap(ps.r[i]);
  });
  // The projection works at r*: reference density n(r*) rho0, free surface, gradient factor.
  update_porosity(ps);
}

void ProjectionSolver::update_porosity(ParticleStore& ps) const {
  if (p_.porous_zones.empty()) return;
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    const PorositySample s = porosity_at(p_.porous_zones, ps.r[i], p_.porosity_field);
    ps.n[i] = s.n;
    ps.n_ref[i] = s.n_ref;
    ps.zone[i] = s.zone;
  });
}

void ProjectionSolver::density_and_surface(ParticleStore& ps, StepStats& st) {
  ensure_neighbors_current(ps);
  ScopedPhase timer(timers_, Phase::density);
  const PairContext ctx = pair_context(ps);
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      ps.rho[i] = ps.kind[i] == ParticleKind::fluid ? density_summation(k, ctx, ps.m, i)
                                                    : ps.n[i] * p_.rho0;
    });
  });
  // With porous zones a particle is on the surface only where both rho* and the kernel sum of
  // reference volumes are short (boundary/free_surface.hpp): rho* alone is short inside the water
  // beside a zone's face.
  const bool porous = std::any_of(p_.porous_zones.begin(), p_.porous_zones.end(),
                                  [](const PorousZone& z) { return z.porosity < 1.0; });
  st.surface_particles =
      porous ? mark_free_surface_porous(kernel_, ctx, ps, p_.rho0, p_.free_surface_threshold)
             : mark_free_surface(ps, p_.rho0, p_.free_surface_threshold);
}

void ProjectionSolver::assemble_ppe(ParticleStore& ps, Real dt) {
  ScopedPhase timer(timers_, Phase::ppe_assembly);
  const PairContext ctx = pair_context(ps);
  source_.assign(ps.size(), 0.0);
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.surface[i]) {
      ps.p[i] = 0.0;  // the Dirichlet value
      return;
    }
    source_[i] = ppe_density_source(ps, i, dt, p_.rho0);
  });
  // Wall rows take the divergence source; fluid rows the density-invariant one alone.
  const FusedDivergence div{dt, 0.0};
  assemble_ppe_system(PpeAssembly{ps, ctx, kernel_, p_.eta2(), source_, &div}, ppe_);
}

void ProjectionSolver::solve_ppe(ParticleStore& ps, StepStats& st) {
  ScopedPhase timer(timers_, Phase::ppe_solve);
  const auto rows = static_cast<Eigen::Index>(ppe_.particle_of_row.size());
  ppe_x_.resize(rows);
  for (Eigen::Index r = 0; r < rows; ++r) ppe_x_[r] = ps.p[ppe_.particle_of_row[static_cast<std::size_t>(r)]];
  // The particle ids of the rows let the AMG hierarchy serve several steps (AmgHierarchy).
  row_ids_.resize(static_cast<std::size_t>(rows));
  for (std::size_t r = 0; r < row_ids_.size(); ++r) row_ids_[r] = ps.id[ppe_.particle_of_row[r]];
  const PpeResult res = ppe_solver_.solve(ppe_, ppe_x_, &row_ids_);
  st.ppe_iterations = res.iterations;
  st.ppe_residual = res.residual;
  st.ppe_singular = ppe_.singular;
  st.unknowns = static_cast<std::size_t>(rows);
  if (!res.converged)
    throw InstabilityError(
        ppe_failure_message(res, p_, ppe_.A, ppe_.rhs, ppe_x_, ppe_.particle_of_row, ps));
  std::fill(ps.p.begin(), ps.p.end(), 0.0);
  for (Eigen::Index r = 0; r < rows; ++r) ps.p[ppe_.particle_of_row[static_cast<std::size_t>(r)]] = ppe_x_[r];
  extrapolate_wall_pressure(kernel_, pair_context(ps), ps, p_.rho0, body_force());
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
      for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
        g += grad_p_symmetric_pair(ps.m[j], p_i, rho_i, ps.p[j], ps.rho[j], k.F(r, s), r_ij);
      });
      // The sums above give grad p / (n rho0); the pore water feels grad p / rho0
      // (docs/porous.md §5): scale by n_i (exactly 1 in clear water).
      grad[i] = ps.n[i] * g;
    });
  });
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    // Pressure implicit with the drag: v = (v + dt (f - grad p / rho0)) / (1 + dt (a + b|v|)).
    ps.u[i] -= (dt * drag_scale_[i]) * grad[i];
    ps.grad_p[i] = ps.rho[i] * grad[i] / ps.n[i];
  });
  advance_positions(ps, dt);
}

void ProjectionSolver::advance_positions(ParticleStore& ps, Real dt) {
  // The production scheme evaluates the projection at r_n, so its pressure is a force of the
  // positions at the start of the step: r_{n+1} = r_n + dt u_{n+1} makes the step symplectic
  // Euler, which keeps an oscillation's energy; the paper's mean of u_n and u_{n+1} with that
  // force is the explicit Taylor step, whose standing wave grows 6-8 % a period at dt = 0.004 s
  // (docs/decisions/0010).
  const Real w0 = p_.scheme == SchemeKind::production ? 0.0 : 0.5;
  release_pairs(ps);
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    accel_[i] = (ps.u[i] - ps.u0[i]) / dt;
    ps.r[i] = ps.r0[i] + dt * (w0 * ps.u0[i] + (1.0 - w0) * ps.u[i]);
    p_.periodicity.wrap(ps.r[i]);
  });
  max_accel_ = max_over_fluid(ps, [&](std::size_t i) { return norm(accel_[i]); });
}

void ProjectionSolver::diagnostics(ParticleStore& ps, StepStats& st) {
  ensure_neighbors_current(ps);
  // The positions are those of the next step's start: its stages at r_n take the list back.
  build_pairs(ps);
  const PairContext ctx = pair_context(ps);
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
      throw InstabilityError(fmt::format(
          "particle id {} left the domain at ({:.6g}, {:.6g}) with speed {:.4g} m/s", ps.id[i],
          ps.r[i][0], ps.r[i][1], norm(ps.u[i])));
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

StepStats ProjectionSolver::step(ParticleStore& ps, Real dt_cap, Real time) {
  try {
    return p_.scheme == SchemeKind::production ? step_production(ps, dt_cap, time)
                                               : step_wu2020(ps, dt_cap, time);
  } catch (...) {
    pairs_.drop();  // a step that failed midway leaves no list live for whoever goes on
    throw;
  }
}

Real ProjectionSolver::begin_step(ParticleStore& ps, Real dt_cap) {
  // The list (built with a skin) serves until a particle has moved half the skin; the store is
  // re-sorted by cell at each rebuild.
  if (rebuild_due_ || neighbors_stale(ps)) rebuild_neighbors(ps);
  rebuild_due_ = false;
  const Real dt_stable = next_dt(ps);
  if (!(dt_stable >= p_.dt_min))
    throw InstabilityError(dt_limit_message(ps, p_, max_accel_, dt_stable));
  const Real dt = step_towards(dt_stable, dt_cap);
  update_porosity(ps);  // n(r_n) for the drag of the predictor
  // Positions, neighbour list and porosities stay as they are now until the positions move.
  resume_or_build_pairs(ps);
  predictor(ps, dt);
  return dt;
}

StepStats ProjectionSolver::step_production(ParticleStore& ps, Real dt_cap, Real time) {
  StepStats st;
  const Real dt = begin_step(ps, dt_cap);
  st.dt = dt;
  density_and_surface(ps, st);
  {
    ScopedPhase timer(timers_, Phase::ppe_solve);
    const PairContext ctx = pair_context(ps);
    const ProjectionResult res = projection_.project(
        ps, ProjectionInput{ctx, kernel_, dt, p_.rho0, p_.dx, p_.nonperiodic_gravity(),
                            drag_scale_, p_.porosity_field.kernel_reference != nullptr});
    st.ppe_iterations = res.solve.iterations;
    st.ppe_residual = res.solve.residual;
    st.ppe_singular = res.singular;
    st.unknowns = res.unknowns;
    if (!res.solve.converged)
      throw InstabilityError(ppe_failure_message(res.solve, p_, projection_.matrix(),
                                                 projection_.rhs(), projection_.solution(),
                                                 projection_.slot_of_row(), ps));
  }
  {
    ScopedPhase timer(timers_, Phase::corrector);
    advance_positions(ps, dt);
  }
  finish_step(ps, dt, time, st);
  return st;
}

StepStats ProjectionSolver::step_wu2020(ParticleStore& ps, Real dt_cap, Real time) {
  StepStats st;
  const Real dt = begin_step(ps, dt_cap);
  st.dt = dt;
  predict_positions(ps, dt);
  density_and_surface(ps, st);
  assemble_ppe(ps, dt);
  solve_ppe(ps, st);
  corrector(ps, dt);
  finish_step(ps, dt, time, st);
  return st;
}

void ProjectionSolver::finish_step(ParticleStore& ps, Real dt, Real time, StepStats& st) {
  if (p_.shifting) {
    ensure_neighbors_current(ps);
    const Real u_max = max_over_fluid(ps, [&](std::size_t i) { return norm(ps.u[i]); });
    const ShiftingParams sp{p_.dx, p_.shifting_coefficient * p_.h * u_max * dt, 0.2, p_.rho0};
    // The shift's two pair loops run at r_{n+1} on a list of their own, released before
    // the particles move.
    build_pairs(ps);
    const Shift shift = shifting_lind2012(kernel_, pair_context(ps), ps, sp);
    release_pairs(ps);
    st.max_shift = apply_shift(shift, p_.periodicity, ps);
  }
  if (time < p_.damping_duration) {
    const Real factor = std::exp(-dt / p_.damping_timescale);
    for_each_particle(ps.size(), [&](std::size_t i) { ps.u[i] *= factor; });
  }
  diagnostics(ps, st);
  if (p_.damping_zone.enabled) {
    st.inflow = sample_inflow(p_.damping_zone, ps, p_.periodicity, 2.0 * p_.dx);
    st.drive = drive_.force;
    if (st.inflow.count > 0) {
      const Real u_channel =
          p_.damping_zone.drive_on_channel ? channel_mean_velocity(ps) : st.inflow.u_mean;
      drive_.update(p_.damping_zone, st.inflow.u_mean, u_channel, dt);
    }
  }
  pairs_.suspend(skin_context(ps));
}

}  // namespace porosph
