#include "porosph/app/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "porosph/app/geometry.hpp"
#include "porosph/core/error.hpp"

namespace porosph {

namespace {

std::string where(const CaseSpec& spec, const SourceRef& ref) {
  return fmt::format("{}:{}: {}", spec.source_file.empty() ? spec.name : spec.source_file,
                     ref.line, ref.path);
}

VecD initial_velocity(const InitialVelocitySpec& iv, const Vec2& x) {
  if (iv.kind == InitialVelocityKind::uniform) return iv.value;
  const Real k = 2.0 * kPi / iv.wavelength;
  return VecD{{-iv.amplitude * std::cos(k * x[0]) * std::sin(k * x[1]),
               iv.amplitude * std::sin(k * x[0]) * std::cos(k * x[1])}};
}

PorousZone zone_parameters(const PorousZoneSpec& z) {
  switch (z.closure) {
    case PorousClosure::direct:
      return PorousZone{z.porosity, z.kp, z.cf};
    case PorousClosure::engelund:
      return porous_zone_engelund(z.porosity, z.d50, z.alpha, z.beta);
    case PorousClosure::wu2020:
      break;
  }
  return porous_zone_wu2020(z.porosity, z.d50);
}

/// Throws if a fluid particle lies closer than dx/2 to another particle of another region: the
/// case has overlapping fluid regions, or fluid inside a wall.
void check_overlaps(const CaseSpec& spec, const ParticleStore& ps,
                    const std::vector<std::string>& origin, Real dx) {
  Periodicity per;
  per.lo = spec.domain.lo;
  per.hi = spec.domain.hi;
  per.periodic = spec.domain.periodic;
  const Real radius = 0.5 * dx;
  CellGrid grid(Periodicity{per.lo, per.hi, {false, false}}, radius);
  NeighborList nl;
  nl.build(grid, Periodicity{per.lo, per.hi, {false, false}}, ps.r, radius * 0.999);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    for (const auto j : nl.of(i)) {
      const auto ju = static_cast<std::size_t>(j);
      if (origin[ju] == origin[i]) continue;
      throw InputError(fmt::format(
          "{} overlaps {}: particles at ({:.6g}, {:.6g}) and ({:.6g}, {:.6g}) are closer than "
          "dx/2; regions must not overlap",
          origin[i], origin[ju], ps.r[i][0], ps.r[i][1], ps.r[ju][0], ps.r[ju][1]));
    }
  }
}

}  // namespace

SolverParams solver_params_from_case(const CaseSpec& spec) {
  const NumericsSpec& nm = spec.numerics;
  SolverParams p;
  p.rho0 = spec.physics.density;
  p.nu = spec.physics.viscosity;
  p.gravity = tilted_gravity(spec.physics.gravity, spec.physics.slope);
  p.dx = nm.dx;
  p.h = nm.h_over_dx * nm.dx;
  p.kernel = nm.kernel;
  p.cfl = nm.cfl;
  p.dt_max = nm.dt_max;
  p.dt_min = nm.dt_min;
  p.free_surface_threshold = nm.free_surface_threshold;
  p.pressure_gradient = nm.pressure_gradient;
  p.ppe_operator = nm.ppe.op;
  p.ppe_source = nm.ppe.source;
  p.ppe_mixed_weight = nm.ppe.mixed_weight;
  p.ppe_solver = nm.ppe.solver;
  p.ppe_tolerance = nm.ppe.tolerance;
  p.ppe_max_iterations = nm.ppe.max_iterations;
  p.damping_duration = nm.damping.duration;
  p.damping_timescale = nm.damping.timescale;
  p.shifting = nm.shifting.enabled;
  p.shifting_coefficient = nm.shifting.coefficient;
  p.periodicity.lo = spec.domain.lo;
  p.periodicity.hi = spec.domain.hi;
  p.periodicity.periodic = spec.domain.periodic;
  for (const auto& z : spec.porous) p.porous_zones.push_back(zone_parameters(z));
  return p;
}

ParticleStore particles_from_case(const CaseSpec& spec) {
  const Real dx = spec.numerics.dx;
  const Real mass = spec.physics.density * dx * dx;
  ParticleStore ps;
  std::vector<std::string> origin;
  std::int64_t next_id = 0;
  Periodicity per{spec.domain.lo, spec.domain.hi, spec.domain.periodic};

  auto add = [&](const Vec2& x, const VecD& u, ParticleKind k, const std::string& from,
                 const SourceRef& ref) {
    if (!per.inside(x) || (per.periodic[0] && (x[0] < per.lo[0] || x[0] >= per.hi[0])) ||
        (per.periodic[1] && (x[1] < per.lo[1] || x[1] >= per.hi[1])))
      throw InputError(fmt::format("{}: particle at ({:.6g}, {:.6g}) lies outside the domain",
                                   where(spec, ref), x[0], x[1]));
    ps.push_back(x, u, mass, k, next_id++);
    origin.push_back(from);
  };

  for (std::size_t w = 0; w < spec.walls.size(); ++w) {
    const auto& ws = spec.walls[w];
    const auto pts = wall_particles(ws, dx, spec.numerics.wall_layers);
    if (pts.empty())
      throw InputError(fmt::format("{}: region holds no wall particle at dx = {:.6g}",
                                   where(spec, ws.where), dx));
    for (const auto& wp : pts) {
      add(wp.x, VecD{}, ParticleKind::wall, ws.where.path, ws.where);
      ps.normal.back() = wp.normal;
    }
  }
  for (std::size_t f = 0; f < spec.fluid.size(); ++f) {
    const auto& fs = spec.fluid[f];
    const auto pts = fill_shape(fs.shape, dx);
    if (pts.empty())
      throw InputError(fmt::format("{}: region holds no fluid particle at dx = {:.6g}",
                                   where(spec, fs.where), dx));
    for (const auto& x : pts)
      add(x, initial_velocity(fs.initial_velocity, x), ParticleKind::fluid, fs.where.path,
          fs.where);
  }
  if (ps.count(ParticleKind::fluid) == 0)
    throw InputError(fmt::format("{}: the case has no fluid particles", spec.source_file));
  check_overlaps(spec, ps, origin, dx);
  return ps;
}

Simulation::Simulation(const CaseSpec& spec)
    : spec_(spec), ps_(particles_from_case(spec)), solver_(solver_params_from_case(spec)) {}

StepStats Simulation::step(Real dt_cap) {
  StepStats st;
  try {
    st = solver_.step(ps_, dt_cap, time_);
  } catch (const InstabilityError& e) {
    // The solver names the particle and the quantity; the run's clock is known here.
    throw InstabilityError(
        fmt::format("step {} from t = {:.9g} s: {}", steps_ + 1, time_, e.what()));
  }
  time_ += st.dt;
  ++steps_;
  return st;
}

void Simulation::restore(ParticleStore ps, Real time, std::int64_t steps, Real max_accel) {
  if (ps.size() != ps_.size() || ps.count(ParticleKind::fluid) != ps_.count(ParticleKind::fluid))
    throw InputError(fmt::format(
        "saved state has {} particles ({} fluid) but case '{}' builds {} ({} fluid)", ps.size(),
        ps.count(ParticleKind::fluid), spec_.name, ps_.size(), ps_.count(ParticleKind::fluid)));
  ps_ = std::move(ps);
  time_ = time;
  steps_ = steps;
  solver_.set_max_accel(max_accel);
}

FluidTotals Simulation::totals() const {
  FluidTotals t;
  const Real rho0 = spec_.physics.density;
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    if (ps_.kind[i] != ParticleKind::fluid) continue;
    const Real s2 = norm2(ps_.u[i]);
    t.kinetic_energy += 0.5 * ps_.m[i] * s2;
    t.volume += ps_.n[i] * ps_.m[i] / std::max(ps_.rho[i], ps_.n[i] * rho0);
    t.max_speed = std::max(t.max_speed, std::sqrt(s2));
  }
  return t;
}

}  // namespace porosph
