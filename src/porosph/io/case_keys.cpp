#include "porosph/io/case_keys.hpp"

#include <cctype>

namespace porosph {

namespace {

// Shared entries of a shape (box or polygon) under `base`, e.g. "fluid[]".
void add_shape_keys(std::vector<CaseKeyDoc>& k, const std::string& base, const std::string& what) {
  k.push_back({base + ".box", "map", "-", "-",
               "Axis-aligned rectangle " + what + "; give either box or polygon.", ""});
  k.push_back(
      {base + ".box.min", "[real, real]", "m", "required", "Lower-left corner of the box.", ""});
  k.push_back({base + ".box.max", "[real, real]", "m", "required", "Upper-right corner of the box.",
               "> box.min on each axis"});
  k.push_back({base + ".polygon", "list of [real, real]", "m", "-",
               "Simple polygon " + what + ", vertices in order, closed implicitly.",
               "3 to 10000 vertices, non-zero area, simple (no vertex twice, no edges crossing "
               "or touching)"});
}

std::vector<CaseKeyDoc> top_keys() {
  return {
      {"name", "string", "-", "case", "Case name, used in log messages and output file names.",
       "non-empty"},
      {"domain", "map", "-", "required",
       "Bounding box of every particle (the period along a "
       "periodic axis).",
       ""},
      {"domain.min", "[real, real]", "m", "required", "Lower-left corner of the domain.", ""},
      {"domain.max", "[real, real]", "m", "required", "Upper-right corner of the domain.",
       "> domain.min on each axis"},
      {"domain.periodic", "[bool, bool]", "-", "[false, false]",
       "Whether the x and y axes are periodic with period max - min.", ""},
      {"physics", "map", "-", "-", "Physical constants of the fluid and body force.", ""},
      {"physics.gravity", "[real, real]", "m/s^2", "[0, -9.81]", "Body acceleration.", ""},
      {"physics.slope", "real", "-", "0",
       "Channel slope S; gravity is rotated by atan(S) toward +x.", ""},
      {"physics.density", "real", "kg/m^3", "1000", "Reference density rho0 of the fluid.", "> 0"},
      {"physics.viscosity", "real", "m^2/s", "1e-06", "Kinematic viscosity nu.", ">= 0"},
      {"physics.turbulence", "map", "-", "-", "Turbulence closure.", ""},
      {"physics.turbulence.model", "choice", "-", "laminar",
       "laminar, or smagorinsky: sub-particle-scale eddy viscosity nu_t = (Cs dx)^2 |S| "
       "(Shao & Gotoh 2005).",
       "laminar, smagorinsky"},
      {"physics.turbulence.cs", "real", "-", "0.12", "Smagorinsky constant Cs.", "[0, 1]"},
  };
}

std::vector<CaseKeyDoc> numerics_keys() {
  return {
      {"numerics", "map", "-", "required", "Discretisation and solver settings.", ""},
      {"numerics.dx", "real", "m", "required", "Initial particle spacing.", "> 0"},
      {"numerics.h_over_dx", "real", "-", "1.3", "Smoothing length h as a multiple of dx.",
       "[1, 2.5]"},
      {"numerics.kernel", "choice", "-", "cubic_spline", "Smoothing kernel.",
       "cubic_spline, wendland_c2"},
      {"numerics.h_scaling", "choice", "-", "none",
       "Smoothing length per particle: none (h everywhere) or porosity (h n^-1/2, so that h over "
       "the local spacing dx n^-1/2 is the same in a porous zone as in clear water; a pair takes "
       "the mean factor; docs/porous.md §11).",
       "none, porosity"},
      {"numerics.porosity_reference", "choice", "-", "point",
       "What the summation density rho* is compared with in porous zones (PPE density source, "
       "free surface, sane band, packing, volume): point (n(x_i) rho0) or kernel (the kernel "
       "average of n, which is what rho* of particles at number density n / dx^2 sums to across "
       "an interface layer narrower than the kernel; docs/porous.md §12).",
       "point, kernel"},
      {"numerics.cfl", "real", "-", "0.2", "Courant number C in dt <= C h / u_max.", "(0, 1]"},
      {"numerics.dt_max", "real", "s", "0.001", "Upper bound of the time step.", "> 0"},
      {"numerics.dt_min", "real", "s", "1e-09",
       "A step below this stops the run as unstable; must be less than numerics.dt_max.", "> 0"},
      {"numerics.free_surface_threshold", "real", "-", "0.9",
       "A particle is on the free surface where rho* < threshold * n * rho0.", "(0, 1)"},
      {"numerics.wall_layers", "integer", "-", "3",
       "Layers of dummy wall particles in a tank wall; at least the kernel support of the "
       "fluid beside it, 2 h - dx / 2 (h scaled in a porous zone with h_scaling: porosity).",
       "[1, 10]"},
      {"numerics.scheme", "choice", "-", "production",
       "The pressure, wall and free-surface scheme: production, the default "
       "(docs/decisions/0010-production-scheme.md); wu2020, the paper's own as it states it "
       "(Shao & Lo Laplacian, density-invariant source, symmetric gradient, the projection at "
       "r*), to compare with. The keys of the earlier variants (numerics.pressure_gradient, "
       "numerics.ppe.operator, source, mixed_weight, reference, hydrostatic_split, "
       "split_level, split_layer) are removed (docs/decisions/0014-one-scheme.md).",
       "production, wu2020"},
      {"numerics.ppe", "map", "-", "-", "Pressure Poisson equation.", ""},
      {"numerics.ppe.solver", "choice", "-", "amg_pcg",
       "Linear solver and preconditioner: hypre BoomerAMG, a fresh hierarchy every step, as the "
       "preconditioner of PCG (GMRES for a non-symmetric system), or CG with Jacobi, a check "
       "that needs no hypre set-up (docs/decisions/0012-ppe-linear-solver.md).",
       "amg_pcg, cg_jacobi"},
      {"numerics.ppe.tolerance", "real", "-", "1e-05",
       "Relative residual |b - Ax| / |b| at which the solve stops.", "(0, 1)"},
      {"numerics.ppe.max_iterations", "integer", "-", "5000",
       "Iteration limit of the linear solver.", ">= 1"},
      {"numerics.damping", "map", "-", "-",
       "Velocity damping during an initial settling phase.", ""},
      {"numerics.damping.duration", "real", "s", "0",
       "Damping acts while t < duration; 0 switches it off.", ">= 0"},
      {"numerics.damping.timescale", "real", "s", "0.02",
       "While active, velocities decay as exp(-t / timescale).", "> 0"},
      {"numerics.shifting", "map", "-", "-", "Fickian particle shifting (Lind et al. 2012).", ""},
      {"numerics.shifting.enabled", "bool", "-", "true",
       "Whether particles are shifted. The default is true with numerics.scheme production (its "
       "shifting is part of the scheme) and false with wu2020.", ""},
      {"numerics.shifting.coefficient", "real", "-", "2",
       "A in the shifting diffusivity D = A h |u|_max dt (ignored when disabled).", ">= 0"},
      {"numerics.packing", "map", "-", "-",
       "Relaxation of the fluid particles near a porous interface before t = 0, until rho* "
       "follows n(x) rho0 (docs/porous.md section 4.1).",
       ""},
      {"numerics.packing.enabled", "bool", "-", "true",
       "Whether the interface band is relaxed; it is left as placed when already within "
       "tolerance, and in a case without a porous zone.",
       ""},
      {"numerics.packing.tolerance", "real", "-", "0.03",
       "Stop when every band particle has |rho* / (n rho0) - 1| at most this.", "(0, 0.5]"},
      {"numerics.packing.max_iterations", "integer", "-", "2000",
       "Descent steps at most; the run starts (with a warning) from the best state reached.",
       "[1, 100000]"},
  };
}

void add_fluid_keys(std::vector<CaseKeyDoc>& k) {
  k.push_back({"fluid", "list of maps", "-", "required",
               "Regions filled with fluid particles on the dx lattice.", "at least one item"});
  add_shape_keys(k, "fluid[]", "filled with fluid");
  k.push_back({"fluid[].initial_velocity", "map", "-", "{type: uniform, value: [0, 0]}",
               "Initial velocity field of the region.", ""});
  k.push_back({"fluid[].initial_velocity.type", "choice", "-", "uniform",
               "Kind of initial velocity field: uniform; taylor_green; standing_wave, the "
               "linear standing wave's velocity when its surface is flat.",
               "uniform, taylor_green, standing_wave"});
  k.push_back({"fluid[].initial_velocity.value", "[real, real]", "m/s", "[0, 0]",
               "Velocity of a uniform field (type uniform only).", ""});
  k.push_back({"fluid[].initial_velocity.amplitude", "real", "m/s", "1",
               "U in u = -U cos(2 pi x/L) sin(2 pi y/L) (type taylor_green) or A of the "
               "standing wave.", ""});
  k.push_back({"fluid[].initial_velocity.wavelength", "real", "m", "1",
               "L of the Taylor-Green field or the standing wave's wavelength (types "
               "taylor_green, standing_wave).", "> 0"});
  k.push_back({"fluid[].initial_velocity.bed", "real", "m", "0",
               "Bed level y_b of the standing wave: u = A sin(k x) cosh(k (y - y_b)), "
               "v = -A cos(k x) sinh(k (y - y_b)), k = 2 pi / wavelength, A = amplitude (type "
               "standing_wave only).", ""});
}

void add_wall_keys(std::vector<CaseKeyDoc>& k) {
  k.push_back({"walls", "list of maps", "-", "[]",
               "Wall particles: tanks, or solid regions filled with wall particles.", ""});
  k.push_back({"walls[].tank", "map", "-", "-",
               "A rectangular tank whose walls (numerics.wall_layers thick) are laid outside the "
               "rectangle; give one of tank, box, polygon.",
               ""});
  k.push_back({"walls[].tank.min", "[real, real]", "m", "required",
               "Lower-left corner of the inner (wet) rectangle.", ""});
  k.push_back({"walls[].tank.max", "[real, real]", "m", "required",
               "Upper-right corner of the inner (wet) rectangle.", "> tank.min on each axis"});
  k.push_back({"walls[].tank.sides", "list of strings", "-", "[left, right, bottom]",
               "Sides of the rectangle that get a wall.",
               "non-empty, each once, of left, right, bottom, top"});
  add_shape_keys(k, "walls[]", "filled with wall particles");
  k.push_back({"walls[].slip", "choice", "-", "no_slip",
               "Tangential condition of the wall: no_slip, the fluid's velocity vanishes at the "
               "wall; free_slip, the wall exerts no tangential shear on the fluid. Either way "
               "no fluid passes through it.",
               "no_slip, free_slip"});
}

void add_porous_keys(std::vector<CaseKeyDoc>& k) {
  k.push_back({"porous", "list of maps", "-", "[]",
               "Porous zones; overlapping zones must have identical parameters.", ""});
  add_shape_keys(k, "porous[]", "of the zone");
  k.push_back({"porous[].porosity", "real", "-", "1", "Porosity n of the zone.", "(0, 1]"});
  k.push_back({"porous[].closure", "choice", "-", "wu2020",
               "How the Darcy-Forchheimer coefficients are obtained.", "wu2020, direct, engelund"});
  k.push_back({"porous[].d50", "real", "m", "required by wu2020, engelund",
               "Median stone size (closures wu2020 and engelund only).", "> 0"});
  k.push_back({"porous[].kp", "real", "m^2", "required by direct",
               "Permeability Kp (closure direct only).", "> 0"});
  k.push_back({"porous[].cf", "real", "-", "required by direct",
               "Forchheimer coefficient Cf (closure direct only).", ">= 0"});
  k.push_back({"porous[].alpha", "real", "-", "1000",
               "Engelund linear coefficient alpha (closure engelund only).", ">= 0"});
  k.push_back({"porous[].beta", "real", "-", "1.1",
               "Engelund quadratic coefficient beta (closure engelund only).", ">= 0"});
}

std::vector<CaseKeyDoc> output_time_keys() {
  return {
      {"output", "map", "-", "-", "What is written and where.", ""},
      {"output.directory", "string", "-", "output",
       "Output folder; a relative path resolves against the working directory.", "non-empty"},
      {"output.interval", "real", "s", "0.1", "Simulated time between particle snapshots.", "> 0"},
      {"output.vtk", "bool", "-", "true", "Whether .vtp/.pvd particle snapshots are written.", ""},
      {"output.checkpoint_interval", "real", "s", "0",
       "Simulated time between restart checkpoints (0: only at the end, on SIGINT/SIGTERM and on "
       "instability).",
       ">= 0"},
      {"output.grid", "map", "-", "-",
       "Regular grid onto which U, V, vorticity, p and n are interpolated at every output time "
       "(grid/*.vti, grid.pvd) and the mean U, V over probes.averaging (grid/mean.vti, "
       "grid/mean.csv).",
       ""},
      {"output.grid.min", "[real, real]", "m", "required", "First (lower-left) node of the grid.",
       "inside the domain"},
      {"output.grid.max", "[real, real]", "m", "required",
       "Upper-right limit; the last node is the last multiple of spacing from min within it.",
       "inside the domain, > min on each axis"},
      {"output.grid.spacing", "real", "m", "required", "Distance between neighbouring nodes.",
       "> 0"},
      {"time", "map", "-", "required", "Simulated time span.", ""},
      {"time.end", "real", "s", "required", "Simulated end time.", "> 0"},
  };
}

std::vector<CaseKeyDoc> probe_keys() {
  return {
      {"probes", "map", "-", "-",
       "SPH-interpolated samples of U, V, p and porosity n, written under probes/ in the output "
       "folder.",
       ""},
      {"probes.interval", "real", "s", "output.interval", "Simulated time between samples.",
       "> 0"},
      {"probes.points", "list of maps", "-", "[]", "Single sampling points (probes/points.csv).",
       "names unique"},
      {"probes.points[].name", "string", "-", "required",
       "Name of the point, the prefix of its columns name_U, name_V, name_p, name_n.",
       "non-empty, no comma, quote or space"},
      {"probes.points[].at", "[real, real]", "m", "required", "Position of the point.",
       "inside the domain"},
      {"probes.sections", "list of maps", "-", "[]",
       "Vertical lines of equally spaced points (probes/<name>.csv and <name>_mean.csv).",
       "names unique"},
      {"probes.sections[].name", "string", "-", "required", "Name of the section, its file name.",
       "non-empty, letters, digits, '_', '-', '.'"},
      {"probes.sections[].x", "real", "m", "required", "Abscissa of the line (inside the domain).",
       ""},
      {"probes.sections[].y_min", "real", "m", "required", "Height of the lowest point (inside the domain).",
       ""},
      {"probes.sections[].y_max", "real", "m", "required", "Height of the highest point (inside the domain, above y_min).",
       ""},
      {"probes.sections[].count", "integer", "-", "required",
       "Number of points, both ends included (each is a row of probes/<name>.csv per sample).",
       "[2, 100000]"},
      {"probes.averaging", "map", "-", "the whole run",
       "Time window of the mean and RMS profiles of the sections.", ""},
      {"probes.averaging.start", "real", "s", "required", "Start of the window.", ">= 0"},
      {"probes.averaging.end", "real", "s", "required", "End of the window.", "> 0"},
  };
}

std::vector<CaseKeyDoc> flow_keys() {
  return {
      {"flow", "map", "-", "-", "Flume forcing of a periodic channel.", ""},
      {"flow.damping_zone", "map", "-", "none",
       "Relaxation zone [x_min, x_max] where u relaxes toward a target inflow profile and v "
       "toward 0 (docs/decisions/0005-damping-zone.md); needs domain.periodic[0].",
       ""},
      {"flow.damping_zone.x_min", "real", "m", "required", "Upstream end of the zone (inside the domain).", ""},
      {"flow.damping_zone.x_max", "real", "m", "required",
       "Downstream end of the zone, where the ramp s reaches 1 (inside the domain, > x_min).", ""},
      {"flow.damping_zone.velocity", "real", "m/s", "required",
       "U0, the depth-averaged target velocity.", ""},
      {"flow.damping_zone.profile", "choice", "-", "uniform",
       "Target profile u_t(z), z = y - bed: uniform U0; log_law U0 ln(z/z0) / (ln(D/z0) - 1) "
       "with z0 = roughness/30; power_law U0 (1 + p) (z/D)^p. Each averages to U0 over the depth.",
       "uniform, log_law, power_law"},
      {"flow.damping_zone.tau", "real", "s", "0.1",
       "Relaxation time: du/dt = (u_t - u) s(x) / tau, s = (1 - cos(pi (x - x_min) / (x_max - "
       "x_min))) / 2.",
       "> 0"},
      {"flow.damping_zone.bed", "real", "m", "0", "Bed elevation y of the target profile (inside the domain).", ""},
      {"flow.damping_zone.depth", "real", "m", "0",
       "Water depth D of the target profile (0: unset; required by log_law, power_law).", ">= 0"},
      {"flow.damping_zone.roughness", "real", "m", "0.001",
       "Nikuradse roughness ks of the log law (log_law only; ks / 30 < depth).", "> 0"},
      {"flow.damping_zone.exponent", "real", "-", "0.14285714285714285",
       "Exponent p of the power law, 1/7 by default (power_law only).", "(0, 1)"},
      {"flow.damping_zone.spin_up", "real", "s", "0",
       "summary.json reports the inflow statistics over t >= spin_up.", ">= 0"},
      {"flow.damping_zone.drive_time", "real", "s", "0",
       "Time scale T of the discharge drive: a body force f along x on all the water, set each "
       "step by f = (2/T) e + (1/T^2) int e dt with e = U0 - (inflow leaving the zone), so that "
       "the zone's inflow is held at U0 whatever the channel's losses "
       "(docs/decisions/0008-discharge-drive.md). 0: no drive, the zone alone.",
       ">= 0"},
      {"flow.damping_zone.drive_max", "real", "m/s^2", "1",
       "Largest |f| of the discharge drive (the integral stops growing while |f| is held there).",
       "> 0"},
      {"flow.damping_zone.drive_proportional", "choice", "-", "inflow",
       "The velocity whose error the drive's proportional term reads: the inflow, or the "
       "channel (the mass-weighted mean U of all the water, on which f acts; it damps a "
       "seiche whose velocity node sits at the zone). The integral term always reads the "
       "inflow (docs/decisions/0008-discharge-drive.md).",
       "inflow, channel"},
  };
}

std::vector<CaseKeyDoc> build_registry() {
  std::vector<CaseKeyDoc> k = top_keys();
  for (auto& d : numerics_keys()) k.push_back(std::move(d));
  add_fluid_keys(k);
  add_wall_keys(k);
  add_porous_keys(k);
  for (auto& d : output_time_keys()) k.push_back(std::move(d));
  for (auto& d : probe_keys()) k.push_back(std::move(d));
  for (auto& d : flow_keys()) k.push_back(std::move(d));
  return k;
}

std::string parent_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? std::string{} : path.substr(0, dot);
}

}  // namespace

const std::vector<CaseKeyDoc>& case_key_docs() {
  static const std::vector<CaseKeyDoc> registry = build_registry();
  return registry;
}

const CaseKeyDoc* find_case_key(const std::string& path) {
  for (const auto& d : case_key_docs()) {
    if (d.path == path) return &d;
  }
  return nullptr;
}

std::vector<std::string> case_key_children(const std::string& parent) {
  std::vector<std::string> names;
  for (const auto& d : case_key_docs()) {
    if (parent_of(d.path) != parent) continue;
    names.push_back(parent.empty() ? d.path : d.path.substr(parent.size() + 1));
  }
  return names;
}

std::string normalize_key_path(const std::string& path) {
  std::string out;
  out.reserve(path.size());
  bool in_index = false;
  for (const char c : path) {
    if (c == '[') {
      in_index = true;
      out += '[';
    } else if (c == ']') {
      in_index = false;
      out += ']';
    } else if (!in_index || !std::isdigit(static_cast<unsigned char>(c))) {
      out += c;
    }
  }
  return out;
}

}  // namespace porosph
