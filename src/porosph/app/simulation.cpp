#include "porosph/app/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

#include "porosph/app/geometry.hpp"
#include "porosph/core/error.hpp"
#include "porosph/core/log.hpp"
#include "porosph/physics/packing.hpp"
#include "porosph/physics/porosity_reference.hpp"

namespace porosph {

namespace {

std::string where(const CaseSpec& spec, const SourceRef& ref) {
  return fmt::format("{}:{}: {}", spec.source_file.empty() ? spec.name : spec.source_file,
                     ref.line, ref.path);
}

VecD initial_velocity(const InitialVelocitySpec& iv, const Vec2& x) {
  if (iv.kind == InitialVelocityKind::uniform) return iv.value;
  const Real k = 2.0 * kPi / iv.wavelength;
  if (iv.kind == InitialVelocityKind::standing_wave) {
    const Real y = x[1] - iv.bed;
    return VecD{{iv.amplitude * std::sin(k * x[0]) * std::cosh(k * y),
                 -iv.amplitude * std::cos(k * x[0]) * std::sinh(k * y)}};
  }
  return VecD{{-iv.amplitude * std::cos(k * x[0]) * std::sin(k * x[1]),
               iv.amplitude * std::sin(k * x[0]) * std::cos(k * x[1])}};
}

PorousOutline outline_of(const Shape& s) {
  if (const auto* b = std::get_if<BoxShape>(&s))
    return PorousOutline{{b->lo, Vec2{{b->hi[0], b->lo[1]}}, b->hi, Vec2{{b->lo[0], b->hi[1]}}}};
  return PorousOutline{std::get<PolygonShape>(s).vertices};
}

}  // namespace

PorousZone zone_parameters(const PorousZoneSpec& z) {
  PorousZone out;
  switch (z.closure) {
    case PorousClosure::direct:
      out = PorousZone{z.porosity, z.kp, z.cf, {}};
      break;
    case PorousClosure::engelund:
      out = porous_zone_engelund(z.porosity, z.d50, z.alpha, z.beta);
      break;
    case PorousClosure::wu2020:
      out = porous_zone_wu2020(z.porosity, z.d50);
      break;
  }
  out.outline = outline_of(z.shape);
  return out;
}

namespace {

/// The case's smoothing kernel at h = h_over_dx dx.
Kernel kernel_of(const CaseSpec& spec) {
  const Real h = spec.numerics.h_over_dx * spec.numerics.dx;
  return spec.numerics.kernel == KernelKind::wendland_c2 ? Kernel{WendlandC2(h)}
                                                         : Kernel{CubicSpline(h)};
}

PorosityFieldParams porosity_field_of(const CaseSpec& spec) {
  // The interface layer is two particle spacings wide, centred on the zone boundary (METHOD.md
  // §2, Wu et al. 2020 §3.3.2).
  PorosityFieldParams fp{spec.numerics.dx, spec.domain.lo, spec.domain.hi, spec.domain.periodic,
                         nullptr};
  if (spec.numerics.porosity_reference == PorosityReferenceKind::kernel && !spec.porous.empty()) {
    std::vector<PorousZone> zones;
    for (const auto& z : spec.porous) zones.push_back(zone_parameters(z));
    const Kernel kernel = kernel_of(spec);
    const Real h = kernel_h(kernel);
    const bool scaled = spec.numerics.h_scaling == HScalingKind::porosity;
    // The particles, the packing and the solver each ask for the field: the tables are built
    // once per set of inputs (seconds at the lowest porosities).
    std::string key = fmt::format("{} {} {} {} {} {} {} {} {} {}", spec.numerics.dx, h,
                                  static_cast<int>(spec.numerics.kernel), scaled, fp.lo[0],
                                  fp.lo[1], fp.hi[0], fp.hi[1], fp.periodic[0], fp.periodic[1]);
    for (const PorousZone& z : zones) {
      key += fmt::format(" | {}", z.porosity);
      for (const Vec2& v : z.outline.vertices) key += fmt::format(" {} {}", v[0], v[1]);
    }
    static std::mutex mutex;
    static std::string last_key;
    static std::shared_ptr<const KernelPorosity> last;
    const std::lock_guard<std::mutex> lock(mutex);
    if (!last || key != last_key) {
      last = std::make_shared<const KernelPorosity>(zones, fp, kernel, spec.numerics.dx, scaled);
      last_key = key;
    }
    fp.kernel_reference = last;
  }
  return fp;
}

/// Fluid particle positions of fluid region `fs` (docs/porous.md §4): outside every porous zone
/// the dx lattice; inside zone z a lattice of spacing ~dx / sqrt(n_z) laid over the overlap of
/// the zone and the region, its spacing fitted per axis so that whole cells fill the overlap's
/// bounding box (a periodic zone then tiles its period). Every particle keeps the mass rho0 dx^2,
/// so the number density is n_z / dx^2 and the summation density n_z rho0.
std::vector<Vec2> fluid_positions(const CaseSpec& spec, const FluidRegionSpec& fs) {
  const Real dx = spec.numerics.dx;
  auto in_zone = [&](const Vec2& x) {
    for (const auto& z : spec.porous)
      if (z.porosity < 1.0 && shape_contains(z.shape, x)) return true;
    return false;
  };
  std::vector<Vec2> pts;
  for (const auto& x : fill_shape(fs.shape, dx))
    if (!in_zone(x)) pts.push_back(x);
  const BoxShape fb = shape_bounds(fs.shape);
  for (std::size_t zi = 0; zi < spec.porous.size(); ++zi) {
    const auto& z = spec.porous[zi];
    if (z.porosity >= 1.0) continue;
    const ZoneLatticeBox zl = zone_lattice_box(fb, shape_bounds(z.shape), dx);
    const BoxShape& box = zl.box;
    if (box.hi[0] <= box.lo[0] || box.hi[1] <= box.lo[1]) continue;
    const bool box_zone = std::holds_alternative<BoxShape>(z.shape);
    const Real s = dx / std::sqrt(z.porosity);
    std::array<long, 2> cells{};
    std::array<Real, 2> step{}, first{};
    for (int k = 0; k < 2; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      const Real len = box.hi[k] - box.lo[k];
      cells[ku] = std::max(1L, std::lround(len / s));
      // A side of the box is a zone face (an interface) where the zone ends inside the region,
      // else a side of the region (a wall, a periodic boundary, the surface).
      const bool face_lo = zl.face_lo[ku], face_hi = zl.face_hi[ku];
      if (!face_lo && !face_hi) {
        // Fitted: whole cells fill the box (a periodic zone tiles its period).
        step[ku] = len / static_cast<Real>(cells[ku]);
        first[ku] = box.lo[k] + 0.5 * step[ku];
      } else {
        // The exact spacing dx / sqrt(n), so that the number density inside is n / dx^2; the
        // rows start s/2 from a region side, or are centred between two faces. The remainder
        // (under s/2 per face) lies at the faces, where the packing relaxes the particles.
        step[ku] = s;
        const Real span = static_cast<Real>(cells[ku]) * s;
        first[ku] = (face_lo && face_hi) ? box.lo[k] + 0.5 * (len - span) + 0.5 * s
                    : face_hi            ? box.lo[k] + 0.5 * s
                                         : box.hi[k] - span + 0.5 * s;
      }
    }
    for (long j = 0; j < cells[1]; ++j) {
      for (long i = 0; i < cells[0]; ++i) {
        const Vec2 x{{first[0] + static_cast<Real>(i) * step[0],
                      first[1] + static_cast<Real>(j) * step[1]}};
        // A box zone's lattice fills its lattice box, which reaches up to dx / 2 beyond a face
        // to meet the region's lattice (zone_lattice_box); a polygon's keeps inside it.
        if (!shape_contains(fs.shape, x) || (!box_zone && !shape_contains(z.shape, x))) continue;
        // A point in the overlap of two zones belongs to the first zone that holds it.
        bool earlier = false;
        for (std::size_t zk = 0; zk < zi; ++zk)
          if (spec.porous[zk].porosity < 1.0 && shape_contains(spec.porous[zk].shape, x))
            earlier = true;
        if (!earlier) pts.push_back(x);
      }
    }
  }
  return pts;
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

/// Relaxes the fluid particles near the porous interfaces (physics/packing.hpp, docs/porous.md
/// §4.1) and re-evaluates the initial velocity of each moved particle at its new position.
void pack_interfaces(const CaseSpec& spec, ParticleStore& ps, const std::vector<int>& region) {
  const PackingSpec& pk = spec.numerics.packing;
  if (!pk.enabled || spec.porous.empty()) return;
  PackingParams pp;
  pp.rho0 = spec.physics.density;
  pp.dx = spec.numerics.dx;
  pp.tolerance = pk.tolerance;
  pp.max_iterations = pk.max_iterations;
  for (const auto& z : spec.porous) pp.zones.push_back(zone_parameters(z));
  pp.field = porosity_field_of(spec);
  pp.per = Periodicity{spec.domain.lo, spec.domain.hi, spec.domain.periodic};
  pp.h_scaling = spec.numerics.h_scaling == HScalingKind::porosity;
  if (pp.h_scaling)
    for (const PorousZone& z : pp.zones)
      pp.max_h_scale = std::max(pp.max_h_scale, 1.0 / std::sqrt(z.porosity));
  const Kernel kernel = kernel_of(spec);
  const std::vector<VecD> r_before = ps.r;
  const PackingReport rep = pack_interface_particles(kernel, ps, pp);
  if (rep.band == 0) return;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (region[i] < 0 || (ps.r[i][0] == r_before[i][0] && ps.r[i][1] == r_before[i][1])) continue;
    ps.u[i] = initial_velocity(spec.fluid[static_cast<std::size_t>(region[i])].initial_velocity,
                               ps.r[i]);
  }
  log_info("interface packing: {} particles in the band, max |rho*/({} rho0) - 1| {:.4f} -> {:.4f} "
           "(rms {:.4f} -> {:.4f}) in {} iterations, largest move {:.3f} dx{}",
           rep.band,
           spec.numerics.porosity_reference == PorosityReferenceKind::kernel ? "n_ref" : "n",
           rep.error_before, rep.error_after, rep.rms_before, rep.rms_after,
           rep.iterations, rep.max_displacement / spec.numerics.dx,
           rep.converged ? ""
                         : fmt::format("; warning: not within numerics.packing.tolerance {}",
                                       pk.tolerance));
}

}  // namespace

SolverParams solver_params_from_case(const CaseSpec& spec) {
  const NumericsSpec& nm = spec.numerics;
  SolverParams p;
  p.rho0 = spec.physics.density;
  p.nu = spec.physics.viscosity;
  p.turbulence = spec.physics.turbulence;
  p.smagorinsky_cs = spec.physics.smagorinsky_cs;
  p.gravity = tilted_gravity(spec.physics.gravity, spec.physics.slope);
  p.dx = nm.dx;
  p.h = nm.h_over_dx * nm.dx;
  p.kernel = nm.kernel;
  p.h_scaling = nm.h_scaling;
  p.cfl = nm.cfl;
  p.dt_max = nm.dt_max;
  p.dt_min = nm.dt_min;
  p.free_surface_threshold = nm.free_surface_threshold;
  p.scheme = nm.scheme;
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
  p.porosity_field = porosity_field_of(spec);
  if (const auto& z = spec.flow.damping_zone) {
    DampingZoneParams& d = p.damping_zone;
    d.enabled = true;
    d.x_min = z->x_min;
    d.x_max = z->x_max;
    d.velocity = z->velocity;
    d.profile = z->profile == InflowProfile::log_law     ? InflowProfileKind::log_law
                : z->profile == InflowProfile::power_law ? InflowProfileKind::power_law
                                                         : InflowProfileKind::uniform;
    d.tau = z->tau;
    d.bed = z->bed;
    d.depth = z->depth;
    d.roughness = z->roughness;
    d.exponent = z->exponent;
    d.drive_time = z->drive_time;
    d.drive_max = z->drive_max;
    d.drive_on_channel = z->drive_proportional == DriveProportional::channel;
  }
  return p;
}

namespace {

/// Runs fill(), turning the allocator's exceptions into an InputError naming the region `ref`
/// (the footprint check refuses cases that would not fit; this is what is left when the machine
/// has less memory than it said).
template <class Fill>
auto guarded(const CaseSpec& spec, const SourceRef& ref, const char* what, Fill fill) {
  try {
    return fill();
  } catch (const std::bad_alloc&) {
    throw InputError(fmt::format("{}: out of memory while {} at dx = {:.6g} m",
                                 where(spec, ref), what, spec.numerics.dx));
  } catch (const std::length_error&) {
    throw InputError(fmt::format("{}: too many particles to hold while {} at dx = {:.6g} m",
                                 where(spec, ref), what, spec.numerics.dx));
  }
}

ParticleStore place_particles(const CaseSpec& spec) {
  const Real dx = spec.numerics.dx;
  const Real mass = spec.physics.density * dx * dx;
  ParticleStore ps;
  std::vector<std::string> origin;
  std::vector<int> region;  // fluid region index of each particle, -1 for walls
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
    region.push_back(-1);
  };

  for (std::size_t w = 0; w < spec.walls.size(); ++w) {
    const auto& ws = spec.walls[w];
    const auto pts = guarded(spec, ws.where, "placing its wall particles", [&] {
      return wall_particles(ws, dx, spec.numerics.wall_layers, spec.domain);
    });
    if (pts.empty())
      throw InputError(fmt::format("{}: region holds no wall particle at dx = {:.6g}",
                                   where(spec, ws.where), dx));
    for (const auto& wp : pts) {
      add(wp.x, VecD{}, ParticleKind::wall, ws.where.path, ws.where);
      ps.normal.back() = wp.normal;
      ps.slip.back() = ws.slip;
    }
  }
  for (std::size_t f = 0; f < spec.fluid.size(); ++f) {
    const auto& fs = spec.fluid[f];
    const auto pts =
        guarded(spec, fs.where, "placing its fluid particles", [&] { return fluid_positions(spec, fs); });
    if (pts.empty())
      throw InputError(fmt::format("{}: region holds no fluid particle at dx = {:.6g}",
                                   where(spec, fs.where), dx));
    for (const auto& x : pts) {
      add(x, initial_velocity(fs.initial_velocity, x), ParticleKind::fluid, fs.where.path,
          fs.where);
      region.back() = static_cast<int>(f);
    }
  }
  if (!spec.porous.empty()) {
    std::vector<PorousZone> zones;
    for (const auto& z : spec.porous) zones.push_back(zone_parameters(z));
    const PorosityFieldParams fp = porosity_field_of(spec);
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const PorositySample s = porosity_at(zones, ps.r[i], fp);
      ps.n[i] = s.n;
      ps.n_ref[i] = s.n_ref;
      if (ps.kind[i] == ParticleKind::fluid) {
        ps.zone[i] = s.zone;
        continue;
      }
      // A wall inside a zone (the bed under a porous layer) stays on the dx lattice but takes
      // the apparent density n rho0 of the pore water beside it, mass n rho0 dx^2: its volume
      // m / (n rho0) is still dx^2, and the fluid next to it sums to n rho0, not to a mix of
      // rho0 and n rho0 (docs/porous.md §4).
      ps.m[i] = s.n * mass;
    }
  }
  if (ps.count(ParticleKind::fluid) == 0)
    throw InputError(fmt::format("{}: the case has no fluid particles", spec.source_file));
  check_overlaps(spec, ps, origin, dx);
  pack_interfaces(spec, ps, region);
  return ps;
}

}  // namespace

ParticleStore particles_from_case(const CaseSpec& spec) {
  return guarded(spec, SourceRef{"numerics.dx", spec.numerics.dx_where.line},
                 "placing the particles", [&] { return place_particles(spec); });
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

void Simulation::restore(ParticleStore ps, Real time, std::int64_t steps, Real max_accel,
                         const DischargeDrive& drive) {
  if (ps.size() != ps_.size() || ps.count(ParticleKind::fluid) != ps_.count(ParticleKind::fluid))
    throw InputError(fmt::format(
        "saved state has {} particles ({} fluid) but case '{}' builds {} ({} fluid)", ps.size(),
        ps.count(ParticleKind::fluid), spec_.name, ps_.size(), ps_.count(ParticleKind::fluid)));
  ps_ = std::move(ps);
  // The checkpoint does not store n_ref (the kernel reference's tables are the case's).
  if (!spec_.porous.empty()) {
    const SolverParams& sp = solver_.params();
    for (std::size_t i = 0; i < ps_.size(); ++i)
      ps_.n_ref[i] = porosity_at(sp.porous_zones, ps_.r[i], sp.porosity_field).n_ref;
  }
  time_ = time;
  steps_ = steps;
  solver_.set_max_accel(max_accel);
  solver_.set_drive(drive);
  solver_.reset_solver_state();
}

void Simulation::start_from(ParticleStore ps, Real time, std::int64_t steps, Real max_accel,
                            const DischargeDrive& drive, const std::string& source) {
  const auto refuse = [&](const std::string& why) {
    throw InputError(fmt::format(
        "cannot start case '{}' from the state of '{}': {} (a run started from another's state "
        "may change the physics, numerics, probes and output, not the particles)",
        spec_.name, source, why));
  };
  if (ps.size() != ps_.size() || ps.count(ParticleKind::fluid) != ps_.count(ParticleKind::fluid))
    refuse(fmt::format("the state has {} particles ({} fluid), the case builds {} ({} fluid)",
                       ps.size(), ps.count(ParticleKind::fluid), ps_.size(),
                       ps_.count(ParticleKind::fluid)));
  std::unordered_map<std::int64_t, std::size_t> slot;
  slot.reserve(ps_.size());
  for (std::size_t j = 0; j < ps_.size(); ++j) slot.emplace(ps_.id[j], j);
  const Real tol = 1e-9 * spec_.numerics.dx;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto it = slot.find(ps.id[i]);
    if (it == slot.end()) refuse(fmt::format("the state's particle id {} is not in the case", ps.id[i]));
    const std::size_t j = it->second;
    const char* kind = ps.kind[i] == ParticleKind::wall ? "wall" : "fluid";
    if (ps.kind[i] != ps_.kind[j])
      refuse(fmt::format("particle id {} is {} in the state, not in the case", ps.id[i], kind));
    if (std::abs(ps.m[i] - ps_.m[j]) > 1e-12 * std::abs(ps_.m[j]))
      refuse(fmt::format("{} particle id {} has mass {:.9g} in the state, {:.9g} in the case "
                         "(another dx, density or porosity)",
                         kind, ps.id[i], ps.m[i], ps_.m[j]));
    // The slip condition is the case's (a boundary condition, not a particle's state).
    ps.slip[i] = ps_.slip[j];
    if (ps.kind[i] != ParticleKind::wall) continue;
    if (norm(ps.r[i] - ps_.r[j]) > tol || norm(ps.normal[i] - ps_.normal[j]) > 1e-9)
      refuse(fmt::format("wall particle id {} is at ({:.9g}, {:.9g}) in the state, ({:.9g}, "
                         "{:.9g}) in the case (other walls)",
                         ps.id[i], ps.r[i][0], ps.r[i][1], ps_.r[j][0], ps_.r[j][1]));
  }
  restore(std::move(ps), time, steps, max_accel, drive);
  if (!spec_.porous.empty()) {
    const SolverParams& sp = solver_.params();
    for (std::size_t i = 0; i < ps_.size(); ++i) {
      if (ps_.kind[i] != ParticleKind::fluid) continue;
      const PorositySample s = porosity_at(sp.porous_zones, ps_.r[i], sp.porosity_field);
      ps_.n[i] = s.n;
      ps_.zone[i] = s.zone;
    }
  }
}

FluidTotals Simulation::totals() const {
  FluidTotals t;
  const Real rho0 = spec_.physics.density;
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    if (ps_.kind[i] != ParticleKind::fluid) continue;
    const Real s2 = norm2(ps_.u[i]);
    t.kinetic_energy += 0.5 * ps_.m[i] * s2;
    t.volume += ps_.n_ref[i] * ps_.m[i] / std::max(ps_.rho[i], ps_.n_ref[i] * rho0);
    t.max_speed = std::max(t.max_speed, std::sqrt(s2));
  }
  return t;
}

}  // namespace porosph
