#pragma once
// CaseSpec: the plain, validated description of a simulation case.
//
// Produced by io/case_loader from a YAML file; consumed by app/ to build a Simulation. It holds
// no YAML and no particles. Every field corresponds to one documented key of docs/case-format.md
// (key path in the comment) and carries its default here, so a default-constructed member is the
// documented default.

#include <array>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "porosph/core/options.hpp"
#include "porosph/core/types.hpp"

namespace porosph {

/// Axis-aligned rectangle [lo, hi].
struct BoxShape {
  Vec2 lo;
  Vec2 hi;
};

/// Simple (non-self-intersecting) polygon, vertices in order, closed implicitly.
struct PolygonShape {
  std::vector<Vec2> vertices;
};

using Shape = std::variant<BoxShape, PolygonShape>;

/// Where in the case file a value came from, for error messages raised after loading.
struct SourceRef {
  std::string path;  ///< key path, e.g. "fluid[1]"
  int line = 0;      ///< 1-based line in the case file (0: not from a file)
};

enum class InitialVelocityKind { uniform, taylor_green, standing_wave };

/// fluid[i].initial_velocity
struct InitialVelocitySpec {
  InitialVelocityKind kind = InitialVelocityKind::uniform;
  Vec2 value{};            ///< uniform: velocity [m/s]
  Real amplitude = 1.0;    ///< taylor_green: U [m/s]
  Real wavelength = 1.0;   ///< taylor_green: L [m] (u = -U cos(2 pi x/L) sin(2 pi y/L))
  /// standing_wave: the bed level y_b [m] of the linear standing wave's velocity at the
  /// instant its surface is flat, u = A sin(k x) cosh(k (y - y_b)),
  /// v = -A cos(k x) sinh(k (y - y_b)), k = 2 pi / wavelength, A = amplitude.
  Real bed = 0.0;
};

/// fluid[i]: a region filled with fluid particles on the dx lattice.
struct FluidRegionSpec {
  Shape shape;
  InitialVelocitySpec initial_velocity;
  SourceRef where;
};

enum class WallKind { solid, tank };

/// walls[i]: either a solid region filled with wall particles, or a rectangular tank whose
/// walls (wall_layers thick) are laid outside the rectangle on the chosen sides.
struct WallRegionSpec {
  WallKind kind = WallKind::solid;
  Shape shape;              ///< solid: the region; tank: a BoxShape, the inner (wet) rectangle
  bool left = true;         ///< tank only: which sides have walls
  bool right = true;
  bool bottom = true;
  bool top = false;
  WallSlip slip = WallSlip::no_slip;  ///< walls[i].slip: the tangential condition of the wall
  SourceRef where;
};

enum class PorousClosure {
  /// Kp, Cf from d50 and n (Wu et al. 2020 eq. 12 in the corrected form of METHOD.md §2).
  wu2020,
  /// Kp and Cf given directly.
  direct,
  /// Engelund / van Gent style coefficients alpha, beta with d50 and n (olaFlow convention).
  engelund,
};

/// porous[i]: a porous zone of porosity n.
struct PorousZoneSpec {
  Shape shape;
  Real porosity = 1.0;      ///< n in (0, 1]
  PorousClosure closure = PorousClosure::wu2020;
  Real d50 = 0.0;           ///< median stone size [m] (wu2020, engelund)
  Real kp = 0.0;            ///< permeability [m^2] (direct)
  Real cf = 0.0;            ///< Forchheimer coefficient [-] (direct)
  Real alpha = 1000.0;      ///< engelund linear coefficient [-]
  Real beta = 1.1;          ///< engelund quadratic coefficient [-]
  SourceRef where;
};

/// domain: the bounding box of every particle; along a periodic axis it is also the period.
struct DomainSpec {
  Vec2 lo{};
  Vec2 hi{};
  std::array<bool, 2> periodic{false, false};
};

/// physics
struct PhysicsSpec {
  Vec2 gravity{0.0, -9.81};  ///< body acceleration [m/s^2]
  Real slope = 0.0;          ///< channel slope S [-]; gravity is rotated by atan(S) toward +x
  Real density = 1000.0;     ///< rho0 [kg/m^3]
  Real viscosity = 1.0e-6;   ///< kinematic viscosity nu [m^2/s]
  TurbulenceKind turbulence = TurbulenceKind::laminar;  ///< physics.turbulence.model
  Real smagorinsky_cs = 0.12;  ///< physics.turbulence.cs, Smagorinsky constant Cs [-]
};


/// numerics.ppe
struct PpeSpec {
  PpeSolverKind solver = PpeSolverKind::amg_pcg;
  Real tolerance = 1.0e-5;   ///< relative residual |b - Ax| / |b|
  int max_iterations = 5000;
  SourceRef where;  ///< the numerics.ppe map (for the checks against other sections)
};

/// numerics.shifting (Lind et al. 2012 Fickian shifting)
struct ShiftingSpec {
  bool enabled = false;
  Real coefficient = 2.0;    ///< A in D = A h |u|_max dt
};

/// numerics.damping: velocity damping during an initial settling phase (a still start from a
/// lattice; after DualSPHysics' and SPHinXsys' initial relaxation).
struct DampingSpec {
  Real duration = 0.0;    ///< damping acts for t < duration [s]; 0: off
  Real timescale = 0.02;  ///< u relaxes to 0 as exp(-t / timescale) while active [s]
};

/// numerics.packing: the relaxation of the particles near a porous interface before t = 0
/// (physics/packing.hpp, docs/porous.md §4.1).
struct PackingSpec {
  bool enabled = true;
  Real tolerance = 0.03;     ///< stop when every band particle has |rho* / (n rho0) - 1| <= this
  int max_iterations = 2000; ///< descent steps at most
};

/// numerics
struct NumericsSpec {
  Real dx = 0.0;                    ///< initial particle spacing [m] (required)
  Real h_over_dx = 1.3;             ///< smoothing length h / dx
  KernelKind kernel = KernelKind::cubic_spline;
  HScalingKind h_scaling = HScalingKind::none;  ///< numerics.h_scaling
  PorosityReferenceKind porosity_reference = PorosityReferenceKind::point;  ///< numerics.porosity_reference
  Real cfl = 0.2;                   ///< C in dt <= C h / u_max
  Real dt_max = 1.0e-3;             ///< upper bound of dt [s]
  Real dt_min = 1.0e-9;             ///< a step below this stops the run as unstable [s]
  Real free_surface_threshold = 0.9;///< free surface where rho* < threshold * n rho0
  int wall_layers = 3;              ///< layers of dummy wall particles in a tank wall
  SchemeKind scheme = SchemeKind::production;  ///< numerics.scheme
  PpeSpec ppe;
  ShiftingSpec shifting;
  DampingSpec damping;
  PackingSpec packing;
  SourceRef dx_where;  ///< numerics.dx in the case file (messages about what dx gives)
};

/// output.grid: a regular grid of nodes min + (i, j) * spacing, i < nx, j < ny, onto which the
/// fields are interpolated at every output time (app/grid_output.hpp).
struct GridSpec {
  Vec2 lo{};          ///< output.grid.min, the first node [m]
  Vec2 hi{};          ///< output.grid.max [m]; the last node is the last multiple within it
  Real spacing = 0;   ///< node spacing [m]
  int nx = 0;         ///< nodes along x, floor((max - min) / spacing) + 1 (set by the loader)
  int ny = 0;         ///< nodes along y
  SourceRef where;
};

/// output
struct OutputSpec {
  std::string directory = "output";  ///< relative paths resolve against the working directory
  Real interval = 0.1;               ///< simulated time between particle snapshots [s]
  bool vtk = true;                   ///< write .vtp/.pvd particle snapshots
  Real checkpoint_interval = 0;      ///< simulated time between checkpoints [s]; 0: none periodic
  std::optional<GridSpec> grid;      ///< output.grid; absent: no gridded fields
  SourceRef interval_where;          ///< output.interval in the case file (or the output map)
};

/// probes.points[i]: one sampling point.
struct ProbePointSpec {
  std::string name;  ///< column prefix in probes/points.csv
  Vec2 at{};         ///< position [m], inside the domain
  SourceRef where;
};

/// probes.sections[i]: a vertical line of `count` equally spaced points from y_min to y_max.
struct ProbeSectionSpec {
  std::string name;  ///< file name probes/<name>.csv
  Real x = 0.0;      ///< abscissa of the line [m]
  Real y_min = 0.0;  ///< lowest point [m]
  Real y_max = 0.0;  ///< highest point [m], > y_min
  int count = 2;     ///< number of points, >= 2 (both ends included)
  SourceRef where;
};

/// probes.averaging: the time window of the mean and RMS profiles.
struct AveragingSpec {
  Real start = 0.0;  ///< [s]
  Real end = 0.0;    ///< [s], > start
};

/// probes: SPH-interpolated samples of U, V, p and n at points and along vertical sections.
struct ProbesSpec {
  Real interval = 0.0;  ///< simulated time between samples [s]; resolved to output.interval
                        ///< by the loader when not given
  std::vector<ProbePointSpec> points;
  std::vector<ProbeSectionSpec> sections;
  std::optional<AveragingSpec> averaging;  ///< absent: every sample of the run is averaged
  [[nodiscard]] bool any() const { return !points.empty() || !sections.empty(); }
};

/// flow.damping_zone.profile
enum class InflowProfile { uniform, log_law, power_law };

/// flow.damping_zone.drive_proportional: the velocity whose error the drive's proportional term
/// reads (docs/decisions/0008-discharge-drive.md).
enum class DriveProportional { inflow, channel };

/// flow.damping_zone: the relaxation zone of a periodic flume (physics/damping_zone.hpp,
/// docs/decisions/0005-damping-zone.md).
struct DampingZoneSpec {
  Real x_min = 0;        ///< [m] (required)
  Real x_max = 0;        ///< [m] (required), > x_min
  Real velocity = 0;     ///< U0, depth-averaged target velocity [m/s] (required)
  InflowProfile profile = InflowProfile::uniform;
  Real tau = 0.1;        ///< relaxation time [s]
  Real bed = 0;          ///< bed elevation [m]
  Real depth = 0;        ///< water depth of the target profile [m]; 0: unset (uniform only)
  Real roughness = 0.001;     ///< Nikuradse ks [m] (log_law)
  Real exponent = 1.0 / 7.0;  ///< p of the power law [-] (power_law)
  Real spin_up = 0;      ///< inflow statistics of summary.json over t >= spin_up [s]
  Real drive_time = 0;   ///< time scale T of the discharge drive [s]; 0: no drive
  Real drive_max = 1.0;  ///< largest |f| of the discharge drive [m/s^2]
  DriveProportional drive_proportional = DriveProportional::inflow;
  SourceRef where;
};

/// flow
struct FlowSpec {
  std::optional<DampingZoneSpec> damping_zone;
};

/// time
struct TimeSpec {
  Real end = 1.0;  ///< simulated end time [s]
  SourceRef end_where;  ///< time.end in the case file (messages about what it gives)
};

struct CaseSpec {
  std::string name = "case";
  std::string source_file;           ///< the YAML file it came from (for messages)
  DomainSpec domain;
  PhysicsSpec physics;
  NumericsSpec numerics;
  std::vector<FluidRegionSpec> fluid;
  std::vector<WallRegionSpec> walls;
  std::vector<PorousZoneSpec> porous;
  OutputSpec output;
  ProbesSpec probes;
  FlowSpec flow;
  TimeSpec time;
};

}  // namespace porosph
