// Tests of io/case_loader and io/case_keys: a full case parses to the expected values, defaults
// are the documented ones, case_to_yaml round-trips, every malformed case is rejected with a
// message naming the file, line and key path, and the registry, the loader and
// docs/case-format.md agree.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <variant>
#include <vector>

#include "../test_support.hpp"
#include "porosph/core/error.hpp"
#include "porosph/io/case_keys.hpp"
#include "porosph/io/case_loader.hpp"

namespace porosph {
namespace {

const char* const kFullCase = R"(name: dambreak
domain: {min: [-0.03, -0.03], max: [0.62, 0.5], periodic: [false, true]}
physics: {gravity: [0, -9.81], slope: 0.01, density: 998.2, viscosity: 1.0e-6}
numerics:
  dx: 0.005
  h_over_dx: 1.5
  kernel: wendland_c2
  cfl: 0.25
  dt_max: 5.0e-4
  dt_min: 1.0e-8
  free_surface_threshold: 0.85
  wall_layers: 4
  scheme: wu2020
  ppe: {solver: cg_jacobi, tolerance: 1.0e-7, max_iterations: 500}
  shifting: {enabled: true, coefficient: 1.5}
fluid:
  - box: {min: [0, 0], max: [0.146, 0.292]}
    initial_velocity: {type: uniform, value: [0.1, -0.2]}
  - polygon: [[0.2, 0], [0.3, 0], [0.25, 0.1]]
    initial_velocity: {type: taylor_green, amplitude: 2, wavelength: 0.5}
walls:
  - tank: {min: [0, 0], max: [0.584, 0.45], sides: [left, right, bottom]}
  - box: {min: [0.4, 0], max: [0.42, 0.05]}
    slip: free_slip
  - polygon: [[0.45, 0], [0.5, 0], [0.5, 0.05]]
porous:
  - box: {min: [0.3, 0], max: [0.35, 0.37]}
    porosity: 0.49
    closure: wu2020
    d50: 0.0159
  - polygon: [[0.36, 0], [0.4, 0], [0.4, 0.1]]
    porosity: 0.4
    closure: direct
    kp: 1.0e-8
    cf: 0.5
  - box: {min: [0.45, 0.1], max: [0.5, 0.2]}
    porosity: 0.45
    closure: engelund
    d50: 0.01
    alpha: 800
    beta: 1.2
output: {directory: output/dambreak, interval: 0.01, vtk: false,
         grid: {min: [0, 0], max: [0.5, 0.3], spacing: 0.01}}
time: {end: 1.5}
probes:
  interval: 0.02
  points:
    - {name: gauge1, at: [0.3, 0.1]}
  sections:
    - {name: x0.33, x: 0.33, y_min: 0.0, y_max: 0.3, count: 16}
  averaging: {start: 0.5, end: 1.5}
)";

// A periodic flume with a damping zone (flow.*, which needs a periodic x axis), and the
// smallest such case (its zone's keys other than the required ones take their defaults). The
// flume takes the drive's proportional term on the channel and the kernel reference porosity
// (the resolved case names each only when not the default).
const char* const kFlumeCase = R"(numerics:
  dx: 0.01
  porosity_reference: kernel
  ppe: {tolerance: 1.0e-6}
domain: {min: [0, -0.03], max: [2, 0.5], periodic: [true, false]}
fluid: [{box: {min: [0, 0], max: [2, 0.2]}}]
flow:
  damping_zone: {x_min: 1.5, x_max: 2, velocity: 0.1, profile: log_law, tau: 0.2, bed: 0,
                 depth: 0.2, roughness: 0.002, exponent: 0.2, spin_up: 5,
                 drive_time: 2, drive_proportional: channel}
time: {end: 1}
)";
const char* const kMinimalFlumeCase = R"(numerics: {dx: 0.01}
domain: {min: [0, -0.03], max: [2, 0.5], periodic: [true, false]}
fluid: [{box: {min: [0, 0], max: [2, 0.2]}}]
flow: {damping_zone: {x_min: 1.5, x_max: 2, velocity: 0.1}}
time: {end: 1}
)";

// The smallest valid case: everything else takes its default.
const char* const kMinimalCase = test::kMinimalCaseYaml;

TEST(CaseLoader, FullCaseParsesToTheGivenValues) {
  const CaseSpec s = load_case_from_string(kFullCase, "full.yaml");
  EXPECT_EQ(s.name, "dambreak");
  EXPECT_EQ(s.source_file, "full.yaml");
  EXPECT_DOUBLE_EQ(s.domain.lo[0], -0.03);
  EXPECT_DOUBLE_EQ(s.domain.hi[0], 0.62);
  EXPECT_FALSE(s.domain.periodic[0]);
  EXPECT_TRUE(s.domain.periodic[1]);
  EXPECT_DOUBLE_EQ(s.physics.gravity[1], -9.81);
  EXPECT_DOUBLE_EQ(s.physics.slope, 0.01);
  EXPECT_DOUBLE_EQ(s.physics.density, 998.2);
  EXPECT_DOUBLE_EQ(s.numerics.dx, 0.005);
  EXPECT_DOUBLE_EQ(s.numerics.h_over_dx, 1.5);
  EXPECT_EQ(s.numerics.kernel, KernelKind::wendland_c2);
  EXPECT_EQ(s.numerics.wall_layers, 4);
  EXPECT_EQ(s.numerics.scheme, SchemeKind::wu2020);
  EXPECT_EQ(s.numerics.ppe.solver, PpeSolverKind::cg_jacobi);
  EXPECT_DOUBLE_EQ(s.numerics.ppe.tolerance, 1.0e-7);
  EXPECT_EQ(s.numerics.ppe.max_iterations, 500);
  EXPECT_TRUE(s.numerics.shifting.enabled);
  EXPECT_DOUBLE_EQ(s.numerics.shifting.coefficient, 1.5);
  EXPECT_DOUBLE_EQ(s.output.interval, 0.01);
  EXPECT_FALSE(s.output.vtk);
  EXPECT_EQ(s.output.directory, "output/dambreak");
  EXPECT_DOUBLE_EQ(s.time.end, 1.5);
}

TEST(CaseLoader, FullCaseRegions) {
  const CaseSpec s = load_case_from_string(kFullCase, "full.yaml");
  ASSERT_EQ(s.fluid.size(), 2u);
  const auto& box = std::get<BoxShape>(s.fluid[0].shape);
  EXPECT_DOUBLE_EQ(box.hi[1], 0.292);
  EXPECT_DOUBLE_EQ(s.fluid[0].initial_velocity.value[1], -0.2);
  EXPECT_EQ(s.fluid[0].where.path, "fluid[0]");
  EXPECT_EQ(s.fluid[0].where.line, 17);
  EXPECT_EQ(s.fluid[1].where.line, 19);
  EXPECT_EQ(std::get<PolygonShape>(s.fluid[1].shape).vertices.size(), 3u);
  EXPECT_EQ(s.fluid[1].initial_velocity.kind, InitialVelocityKind::taylor_green);
  EXPECT_DOUBLE_EQ(s.fluid[1].initial_velocity.wavelength, 0.5);
  ASSERT_EQ(s.walls.size(), 3u);
  EXPECT_EQ(s.walls[0].kind, WallKind::tank);
  EXPECT_TRUE(s.walls[0].left && s.walls[0].right && s.walls[0].bottom);
  EXPECT_FALSE(s.walls[0].top);
  EXPECT_EQ(s.walls[1].kind, WallKind::solid);
  EXPECT_EQ(s.walls[0].slip, WallSlip::no_slip);
  EXPECT_EQ(s.walls[1].slip, WallSlip::free_slip);
  EXPECT_EQ(s.walls[2].slip, WallSlip::no_slip);
  EXPECT_EQ(s.walls[2].where.path, "walls[2]");
  ASSERT_EQ(s.porous.size(), 3u);
  EXPECT_DOUBLE_EQ(s.porous[0].porosity, 0.49);
  EXPECT_DOUBLE_EQ(s.porous[0].d50, 0.0159);
  EXPECT_EQ(s.porous[1].closure, PorousClosure::direct);
  EXPECT_DOUBLE_EQ(s.porous[1].kp, 1.0e-8);
  EXPECT_DOUBLE_EQ(s.porous[1].cf, 0.5);
  EXPECT_EQ(s.porous[2].closure, PorousClosure::engelund);
  EXPECT_DOUBLE_EQ(s.porous[2].alpha, 800.0);
  EXPECT_EQ(s.porous[2].where.line, 36);
}

TEST(CaseLoader, DefaultsWhenKeysAreAbsent) {
  const CaseSpec s = load_case_from_string(kMinimalCase, "min.yaml");
  const CaseSpec d;  // the documented defaults
  EXPECT_EQ(s.name, "case");
  EXPECT_DOUBLE_EQ(s.physics.gravity[1], -9.81);
  EXPECT_DOUBLE_EQ(s.physics.density, 1000.0);
  EXPECT_DOUBLE_EQ(s.physics.viscosity, 1.0e-6);
  EXPECT_DOUBLE_EQ(s.numerics.h_over_dx, 1.3);
  EXPECT_EQ(s.numerics.kernel, KernelKind::cubic_spline);
  EXPECT_DOUBLE_EQ(s.numerics.cfl, d.numerics.cfl);
  EXPECT_DOUBLE_EQ(s.numerics.dt_max, 1.0e-3);
  EXPECT_DOUBLE_EQ(s.numerics.dt_min, 1.0e-9);
  EXPECT_EQ(s.numerics.wall_layers, 3);
  EXPECT_EQ(s.numerics.scheme, SchemeKind::production);
  EXPECT_EQ(s.numerics.ppe.solver, PpeSolverKind::amg_pcg);
  EXPECT_DOUBLE_EQ(s.numerics.ppe.tolerance, 1.0e-5);
  EXPECT_EQ(s.numerics.ppe.max_iterations, 5000);
  EXPECT_TRUE(s.numerics.shifting.enabled);  // part of the production scheme
  EXPECT_EQ(s.output.directory, "output");
  EXPECT_DOUBLE_EQ(s.output.interval, 0.1);
  EXPECT_TRUE(s.output.vtk);
  EXPECT_FALSE(s.domain.periodic[0] || s.domain.periodic[1]);
  EXPECT_TRUE(s.walls.empty());
  EXPECT_TRUE(s.porous.empty());
  EXPECT_EQ(s.fluid[0].initial_velocity.kind, InitialVelocityKind::uniform);
}

TEST(CaseLoader, EmptyWallAndPorousListsAreAccepted) {
  const CaseSpec s =
      load_case_from_string(std::string(kMinimalCase) + "walls: []\nporous: []\n", "x.yaml");
  EXPECT_TRUE(s.walls.empty());
  EXPECT_TRUE(s.porous.empty());
}

TEST(CaseLoader, TankSidesAndEngelundDefaults) {
  const CaseSpec s = load_case_from_string(std::string(kMinimalCase) + R"(walls:
  - tank: {min: [0.1, 0.1], max: [0.9, 0.9], sides: [top]}
  - tank: {min: [0.1, 0.1], max: [0.9, 0.9]}
porous:
  - {box: {min: [0, 0], max: [0.2, 0.2]}, porosity: 0.5, closure: engelund, d50: 0.01}
)",
                                           "x.yaml");
  EXPECT_TRUE(s.walls[0].top);
  EXPECT_FALSE(s.walls[0].left || s.walls[0].right || s.walls[0].bottom);
  EXPECT_TRUE(s.walls[1].left && s.walls[1].right && s.walls[1].bottom && !s.walls[1].top);
  EXPECT_DOUBLE_EQ(s.porous[0].alpha, 1000.0);
  EXPECT_DOUBLE_EQ(s.porous[0].beta, 1.1);
}

// ------------------------------------------------------------------------------------------
// Round trip
// ------------------------------------------------------------------------------------------

void expect_same_shape(const Shape& a, const Shape& b) {
  ASSERT_EQ(a.index(), b.index());
  if (const auto* ba = std::get_if<BoxShape>(&a)) {
    const auto& bb = std::get<BoxShape>(b);
    for (int d = 0; d < 2; ++d) {
      EXPECT_DOUBLE_EQ(ba->lo[d], bb.lo[d]);
      EXPECT_DOUBLE_EQ(ba->hi[d], bb.hi[d]);
    }
    return;
  }
  const auto& va = std::get<PolygonShape>(a).vertices;
  const auto& vb = std::get<PolygonShape>(b).vertices;
  ASSERT_EQ(va.size(), vb.size());
  for (std::size_t i = 0; i < va.size(); ++i) {
    EXPECT_DOUBLE_EQ(va[i][0], vb[i][0]);
    EXPECT_DOUBLE_EQ(va[i][1], vb[i][1]);
  }
}

void expect_same_head(const CaseSpec& a, const CaseSpec& b) {
  EXPECT_EQ(a.name, b.name);
  for (int d = 0; d < 2; ++d) {
    EXPECT_DOUBLE_EQ(a.domain.lo[d], b.domain.lo[d]);
    EXPECT_DOUBLE_EQ(a.domain.hi[d], b.domain.hi[d]);
    EXPECT_EQ(a.domain.periodic[static_cast<std::size_t>(d)],
              b.domain.periodic[static_cast<std::size_t>(d)]);
    EXPECT_DOUBLE_EQ(a.physics.gravity[d], b.physics.gravity[d]);
  }
  EXPECT_DOUBLE_EQ(a.physics.slope, b.physics.slope);
  EXPECT_DOUBLE_EQ(a.physics.density, b.physics.density);
  EXPECT_DOUBLE_EQ(a.physics.viscosity, b.physics.viscosity);
  EXPECT_EQ(a.output.directory, b.output.directory);
  EXPECT_DOUBLE_EQ(a.output.interval, b.output.interval);
  EXPECT_EQ(a.output.vtk, b.output.vtk);
  EXPECT_DOUBLE_EQ(a.output.checkpoint_interval, b.output.checkpoint_interval);
  EXPECT_DOUBLE_EQ(a.time.end, b.time.end);
}

void expect_same_numerics(const NumericsSpec& a, const NumericsSpec& b) {
  EXPECT_DOUBLE_EQ(a.dx, b.dx);
  EXPECT_DOUBLE_EQ(a.h_over_dx, b.h_over_dx);
  EXPECT_EQ(a.kernel, b.kernel);
  EXPECT_DOUBLE_EQ(a.cfl, b.cfl);
  EXPECT_DOUBLE_EQ(a.dt_max, b.dt_max);
  EXPECT_DOUBLE_EQ(a.dt_min, b.dt_min);
  EXPECT_DOUBLE_EQ(a.free_surface_threshold, b.free_surface_threshold);
  EXPECT_EQ(a.wall_layers, b.wall_layers);
  EXPECT_EQ(a.scheme, b.scheme);
  EXPECT_EQ(a.ppe.solver, b.ppe.solver);
  EXPECT_DOUBLE_EQ(a.ppe.tolerance, b.ppe.tolerance);
  EXPECT_EQ(a.ppe.max_iterations, b.ppe.max_iterations);
  EXPECT_EQ(a.shifting.enabled, b.shifting.enabled);
  EXPECT_DOUBLE_EQ(a.shifting.coefficient, b.shifting.coefficient);
}

void expect_same_regions(const CaseSpec& a, const CaseSpec& b) {
  ASSERT_EQ(a.fluid.size(), b.fluid.size());
  for (std::size_t i = 0; i < a.fluid.size(); ++i) {
    expect_same_shape(a.fluid[i].shape, b.fluid[i].shape);
    const auto &va = a.fluid[i].initial_velocity, &vb = b.fluid[i].initial_velocity;
    EXPECT_EQ(va.kind, vb.kind);
    EXPECT_DOUBLE_EQ(va.value[0], vb.value[0]);
    EXPECT_DOUBLE_EQ(va.value[1], vb.value[1]);
    EXPECT_DOUBLE_EQ(va.amplitude, vb.amplitude);
    EXPECT_DOUBLE_EQ(va.wavelength, vb.wavelength);
    EXPECT_EQ(a.fluid[i].where.path, b.fluid[i].where.path);
  }
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (std::size_t i = 0; i < a.walls.size(); ++i) {
    const auto &wa = a.walls[i], &wb = b.walls[i];
    EXPECT_EQ(wa.kind, wb.kind);
    expect_same_shape(wa.shape, wb.shape);
    EXPECT_EQ(std::tie(wa.left, wa.right, wa.bottom, wa.top),
              std::tie(wb.left, wb.right, wb.bottom, wb.top));
    EXPECT_EQ(wa.slip, wb.slip);
  }
  ASSERT_EQ(a.porous.size(), b.porous.size());
  for (std::size_t i = 0; i < a.porous.size(); ++i) {
    const auto &za = a.porous[i], &zb = b.porous[i];
    expect_same_shape(za.shape, zb.shape);
    EXPECT_EQ(za.closure, zb.closure);
    EXPECT_DOUBLE_EQ(za.porosity, zb.porosity);
    EXPECT_DOUBLE_EQ(za.d50, zb.d50);
    EXPECT_DOUBLE_EQ(za.kp, zb.kp);
    EXPECT_DOUBLE_EQ(za.cf, zb.cf);
    EXPECT_DOUBLE_EQ(za.alpha, zb.alpha);
    EXPECT_DOUBLE_EQ(za.beta, zb.beta);
  }
}

void expect_round_trip(const std::string& yaml) {
  const CaseSpec a = load_case_from_string(yaml, "a.yaml");
  const std::string text = case_to_yaml(a);
  SCOPED_TRACE(text);
  const CaseSpec b = load_case_from_string(text, "b.yaml");
  expect_same_head(a, b);
  expect_same_numerics(a.numerics, b.numerics);
  expect_same_regions(a, b);
  // The resolved text is a fixed point.
  CaseSpec b_named = b;
  b_named.source_file = a.source_file;
  EXPECT_EQ(case_to_yaml(b_named), text);
}

TEST(CaseLoader, RoundTripFullCase) { expect_round_trip(kFullCase); }

TEST(CaseLoader, RoundTripMinimalCase) { expect_round_trip(kMinimalCase); }

TEST(CaseLoader, RoundTripAwkwardStringsAndNumbers) {
  expect_round_trip(R"(name: "dam: break #1 'q' \"x\""
numerics: {dx: 0.1, dt_max: 0.1234567890123456789}
domain: {min: [-1e-300, 0], max: [1, 0.3]}
fluid: [{box: {min: [0, 0], max: [0.1, 0.1]}}]
output: {directory: "out dir/#x: y"}
time: {end: 3.0000000000000004}
)");
}

// ------------------------------------------------------------------------------------------
// Malformed cases
// ------------------------------------------------------------------------------------------

struct BadCase {
  const char* label;
  const char* yaml;
  const char* path;      ///< key path the message must name
  const char* fragment;  ///< what it must say
  int line;              ///< 0: no line expected in the message
};

std::ostream& operator<<(std::ostream& os, const BadCase& c) { return os << c.label; }

class MalformedCase : public ::testing::TestWithParam<BadCase> {};

TEST_P(MalformedCase, IsRejectedWithPathLineAndReason) {
  const BadCase& c = GetParam();
  const std::string msg = test::case_error_of(c.yaml);
  EXPECT_NE(msg.find(c.path), std::string::npos) << msg;
  EXPECT_NE(msg.find(c.fragment), std::string::npos) << msg;
  if (c.line > 0) {
    EXPECT_EQ(msg.rfind("case.yaml:" + std::to_string(c.line) + ": ", 0), 0u) << msg;
  } else {
    EXPECT_EQ(msg.rfind("case.yaml: ", 0), 0u) << msg;
  }
}

// Lines 1-4 of most cases are the minimal case; the faulty key is on the line given.
#define MIN_NUMERICS "numerics: {dx: 0.01}\n"
#define MIN_DOMAIN "domain: {min: [0, 0], max: [1, 1]}\n"
#define MIN_FLUID "fluid: [{box: {min: [0, 0], max: [0.5, 0.5]}}]\n"
#define MIN_TIME "time: {end: 1}\n"
#define MIN_CASE MIN_NUMERICS MIN_DOMAIN MIN_FLUID MIN_TIME

const BadCase kBadCases[] = {
    {"syntax_error", MIN_CASE "physics:\n  density: 1000\n gravity: [0, -9.81]\n",
     "YAML syntax error", "", 7},
    {"syntax_error_at_end", MIN_CASE "physics: {density: [1000\n", "YAML syntax error",
     "end of sequence flow not found", 6},
    {"empty_file", "# only a comment\n", "case.yaml", "the case file is empty", 0},
    {"top_level_list", "- numerics\n- domain\n", "case.yaml", "top level must be a map", 1},
    {"top_level_scalar", "dambreak\n", "case.yaml", "top level must be a map", 1},
    {"removed_ppe_operator",
     "numerics: {dx: 0.01, ppe: {operator: shao_lo}}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.ppe.operator", "removed with the scheme variants it chose", 1},
    {"removed_hydrostatic_split",
     "numerics: {dx: 0.01, ppe: {hydrostatic_split: true, split_level: local}}\n" MIN_DOMAIN
         MIN_FLUID MIN_TIME,
     "numerics.ppe.hydrostatic_split", "numerics.scheme: wu2020", 1},
    {"removed_pressure_gradient",
     "numerics: {dx: 0.01, pressure_gradient: corrected}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.pressure_gradient", "docs/decisions/0014-one-scheme.md", 1},
    {"legacy_scheme", "numerics: {dx: 0.01, scheme: legacy}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.scheme", "unknown choice 'legacy', allowed: production, wu2020", 1},
    {"unknown_top_key", MIN_CASE "nmae: x\n", "nmae", "unknown key; did you mean 'name'?", 5},
    {"unknown_output_key", MIN_CASE "output:\n  directory: out\n  intervl: 0.1\n", "output.intervl",
     "did you mean 'interval'?", 7},
    {"unknown_far_key", MIN_CASE "physics: {xyzzy: 1}\n", "physics.xyzzy",
     "unknown key (known here: gravity, slope, density, viscosity, turbulence)", 5},
    {"unknown_nested_key", MIN_CASE "numerics_: 1\n", "numerics_", "did you mean 'numerics'?", 5},
    {"unknown_region_key",
     MIN_NUMERICS MIN_DOMAIN MIN_TIME
     "fluid:\n  - box: {min: [0, 0], max: [0.5, 0.5], mni: [0, 0]}\n",
     "fluid[0].box.mni", "did you mean 'min'?", 5},
    {"duplicate_key", MIN_CASE "physics:\n  density: 1000\n  density: 999\n", "physics.density",
     "duplicate key", 7},
    {"string_for_number", "numerics: {dx: abc}\n" MIN_DOMAIN MIN_FLUID MIN_TIME, "numerics.dx",
     "expected a number, got 'abc'", 1},
    {"not_finite", "numerics: {dx: .nan}\n" MIN_DOMAIN MIN_FLUID MIN_TIME, "numerics.dx",
     "expected a finite number", 1},
    {"null_number", "numerics:\n  dx:\n  cfl: 0.2\n" MIN_DOMAIN MIN_FLUID MIN_TIME, "numerics.dx",
     "expected a number, got nothing (null)", 2},
    {"null_fluid", MIN_NUMERICS MIN_DOMAIN MIN_TIME "fluid:\n", "fluid",
     "at least one fluid region is required", 4},
    {"fluid_item_not_map", MIN_NUMERICS MIN_DOMAIN MIN_TIME "fluid: [5]\n", "fluid[0]",
     "expected a map, got '5'", 4},
    {"scalar_for_vector", MIN_NUMERICS "domain: {min: 0, max: [1, 1]}\n" MIN_FLUID MIN_TIME,
     "domain.min", "expected a list of 2 numbers [x, y], got '0'", 2},
    {"vector_wrong_length", MIN_CASE "physics:\n  gravity: [0, -9.81, 0]\n", "physics.gravity",
     "got a list of 3 items", 6},
    {"vector_item_not_number", MIN_CASE "physics: {gravity: [0, down]}\n", "physics.gravity[1]",
     "expected a number, got 'down'", 5},
    {"map_for_number", MIN_CASE "physics: {density: {value: 1000}}\n", "physics.density",
     "expected a number, got a map", 5},
    {"section_not_map", MIN_CASE "output: [a, b]\n", "output", "expected a map", 5},
    {"bad_bool", MIN_CASE "output: {vtk: maybe}\n", "output.vtk",
     "expected true or false, got 'maybe'", 5},
    {"bad_periodic",
     MIN_NUMERICS "domain: {min: [0, 0], max: [1, 1], periodic: [true]}\n" MIN_FLUID MIN_TIME,
     "domain.periodic", "expected a list of 2 booleans", 2},
    {"duplicate_section", MIN_CASE "numerics: {dx: 0.02}\n", "numerics", "duplicate key", 5},
    {"missing_dx", "numerics: {cfl: 0.2}\n" MIN_DOMAIN MIN_FLUID MIN_TIME, "numerics.dx",
     "required key is missing", 1},
    {"missing_numerics", MIN_DOMAIN MIN_FLUID MIN_TIME, "numerics.dx", "required key is missing",
     1},
    {"missing_domain_max", MIN_NUMERICS "domain: {min: [0, 0]}\n" MIN_FLUID MIN_TIME, "domain.max",
     "required key is missing", 2},
    {"missing_time_end", MIN_NUMERICS MIN_DOMAIN MIN_FLUID "time: {}\n", "time.end",
     "required key is missing", 4},
    {"missing_fluid", MIN_NUMERICS MIN_DOMAIN MIN_TIME, "fluid", "required key is missing", 1},
    {"no_fluid_regions", MIN_NUMERICS MIN_DOMAIN MIN_TIME "fluid: []\n", "fluid",
     "at least one fluid region is required", 4},
    {"fluid_not_list", MIN_NUMERICS MIN_DOMAIN MIN_TIME "fluid: {box: {}}\n", "fluid",
     "expected a list, got a map", 4},
    {"region_without_shape", MIN_CASE "walls:\n  - {}\n", "walls[0]",
     "a region needs a shape: box or polygon", 6},
    {"region_two_shapes",
     MIN_CASE "porous:\n  - box: {min: [0, 0], max: [1, 1]}\n"
              "    polygon: [[0, 0], [1, 0], [0, 1]]\n",
     "porous[0]", "either box or polygon", 6},
    {"unknown_choice", "numerics: {dx: 0.01, kernel: cubic}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.kernel", "unknown choice 'cubic', allowed: cubic_spline, wendland_c2", 1},
    {"unknown_ppe_solver",
     "numerics:\n  dx: 0.01\n  ppe: {solver: amg_pgc}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.ppe.solver", "allowed: amg_pcg, cg_jacobi; did you mean 'amg_pcg'?", 3},
    {"unknown_closure", MIN_CASE "porous:\n  - {box: {min: [0, 0], max: [1, 1]}, closure: darcy}\n",
     "porous[0].closure", "allowed: wu2020, direct, engelund", 6},
    {"unknown_velocity_type",
     MIN_NUMERICS MIN_DOMAIN MIN_TIME
     "fluid:\n  - box: {min: [0, 0], max: [1, 1]}\n    initial_velocity: {type: vortex}\n",
     "fluid[0].initial_velocity.type", "allowed: uniform, taylor_green", 6},
    {"dx_zero", "numerics: {dx: 0}\n" MIN_DOMAIN MIN_FLUID MIN_TIME, "numerics.dx",
     "must be > 0, got 0", 1},
    {"h_over_dx_high", "numerics: {dx: 0.01, h_over_dx: 3}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.h_over_dx", "must be in [1, 2.5], got 3", 1},
    {"h_over_dx_low", "numerics: {dx: 0.01, h_over_dx: 0.9}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.h_over_dx", "must be in [1, 2.5], got 0.9", 1},
    {"density_negative", MIN_CASE "physics: {density: -1}\n", "physics.density",
     "must be > 0, got -1", 5},
    {"viscosity_negative", MIN_CASE "physics: {viscosity: -1.0e-6}\n", "physics.viscosity",
     "must be >= 0, got -1e-06", 5},
    {"cfl_high", "numerics: {dx: 0.01, cfl: 1.5}\n" MIN_DOMAIN MIN_FLUID MIN_TIME, "numerics.cfl",
     "must be in (0, 1], got 1.5", 1},
    {"cfl_zero", "numerics: {dx: 0.01, cfl: 0}\n" MIN_DOMAIN MIN_FLUID MIN_TIME, "numerics.cfl",
     "must be in (0, 1], got 0", 1},
    {"dt_max_zero", "numerics: {dx: 0.01, dt_max: 0}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.dt_max", "must be > 0, got 0", 1},
    {"dt_min_negative", "numerics: {dx: 0.01, dt_min: -1}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.dt_min", "must be > 0, got -1", 1},
    {"dt_min_above_dt_max",
     "numerics:\n  dx: 0.01\n  dt_max: 1.0e-4\n  dt_min: 1.0e-3\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.dt_min", "must be < numerics.dt_max (0.0001), got 0.001", 4},
    {"free_surface_one",
     "numerics: {dx: 0.01, free_surface_threshold: 1}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.free_surface_threshold", "must be in (0, 1), got 1", 1},
    {"wall_layers_zero", "numerics: {dx: 0.01, wall_layers: 0}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.wall_layers", "must be in [1, 10], got 0", 1},
    {"wall_layers_eleven", "numerics: {dx: 0.01, wall_layers: 11}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.wall_layers", "must be in [1, 10], got 11", 1},
    {"wall_layers_fraction",
     "numerics: {dx: 0.01, wall_layers: 2.5}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.wall_layers", "expected an integer, got '2.5'", 1},
    {"tolerance_one",
     "numerics:\n  dx: 0.01\n  ppe: {tolerance: 1}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.ppe.tolerance", "must be in (0, 1), got 1", 3},
    {"max_iterations_zero",
     "numerics:\n  dx: 0.01\n  ppe: {max_iterations: 0}\n" MIN_DOMAIN MIN_FLUID MIN_TIME,
     "numerics.ppe.max_iterations", "must be >= 1, got 0", 3},
    {"shifting_negative",
     "numerics:\n  dx: 0.01\n  shifting: {enabled: true, coefficient: -1}\n" MIN_DOMAIN MIN_FLUID
         MIN_TIME,
     "numerics.shifting.coefficient", "must be >= 0, got -1", 3},
    {"output_interval_zero", MIN_CASE "output: {interval: 0}\n", "output.interval",
     "must be > 0, got 0", 5},
    {"output_directory_empty", MIN_CASE "output: {directory: \"\"}\n", "output.directory",
     "must not be empty", 5},
    {"time_end_negative", MIN_NUMERICS MIN_DOMAIN MIN_FLUID "time: {end: -1}\n", "time.end",
     "must be > 0, got -1", 4},
    {"domain_inverted", MIN_NUMERICS "domain:\n  min: [0, 0]\n  max: [1, 0]\n" MIN_FLUID MIN_TIME,
     "domain.max", "must be > domain.min on each axis", 4},
    {"box_zero_area",
     MIN_NUMERICS MIN_DOMAIN MIN_TIME "fluid:\n  - box:\n      min: [0, 0]\n      max: [0.5, 0]\n",
     "fluid[0].box.max", "must be > min on each axis (non-zero area)", 7},
    {"polygon_two_vertices", MIN_CASE "walls:\n  - polygon: [[0, 0], [1, 0]]\n", "walls[0].polygon",
     "needs at least 3 vertices, got 2", 6},
    {"polygon_zero_area", MIN_CASE "walls:\n  - polygon: [[0, 0], [0.5, 0.5], [1, 1]]\n",
     "walls[0].polygon", "zero area", 6},
    // A bow-tie (non-zero area, so not caught as degenerate): edge 0 crosses edge 2, whose
    // first vertex is on line 8.
    {"polygon_bow_tie",
     MIN_NUMERICS MIN_DOMAIN MIN_TIME
     "fluid:\n  - polygon:\n    - [0, 0]\n    - [0.4, 0.4]\n    - [0.4, 0]\n    - [0, 0.2]\n",
     "fluid[0].polygon",
     "is not a simple polygon: edges [0]-[1] ([0, 0] to [0.4, 0.4]) and [2]-[3] ([0.4, 0] to "
     "[0, 0.2]) cross at [0.13333333333333333, 0.13333333333333333]",
     8},
    {"polygon_repeated_vertex",
     MIN_CASE "walls:\n  - polygon: [[0.6, 0.6], [0.9, 0.6], [0.75, 0.7], [0.9, 0.9], [0.6, 0.9], "
              "[0.75, 0.7]]\n",
     "walls[0].polygon", "vertex [5] repeats vertex [2] [0.75, 0.7]", 6},
    {"polygon_vertex_on_edge",
     MIN_CASE "porous:\n  - polygon: [[0.6, 0.6], [0.9, 0.6], [0.9, 0.9], [0.75, 0.6], [0.6, 0.9]]\n"
              "    porosity: 0.4\n    d50: 0.01\n",
     "porous[0].polygon",
     "edges [0]-[1] ([0.6, 0.6] to [0.9, 0.6]) and [2]-[3] ([0.9, 0.9] to [0.75, 0.6]) touch at "
     "[0.75, 0.6]",
     6},
    {"polygon_folds_back",
     MIN_CASE "porous:\n  - {polygon: [[0.6, 0.6], [0.9, 0.6], [0.8, 0.6], [0.8, 0.9]], "
              "porosity: 0.4, d50: 0.01}\n",
     "porous[0].polygon", "edges [0]-[1] ([0.6, 0.6] to [0.9, 0.6]) and [1]-[2] ([0.9, 0.6] to "
     "[0.8, 0.6]) overlap up to [0.8, 0.6]", 6},
    {"section_count_huge",
     MIN_CASE "probes: {sections: [{name: s, x: 0.5, y_min: 0.1, y_max: 0.9, count: 1000000}]}\n",
     "probes.sections[0].count", "must be in [2, 100000], got 1000000", 5},
    {"polygon_vertex_bad", MIN_CASE "walls:\n  - polygon: [[0, 0], [1, 0], 7]\n",
     "walls[0].polygon[2]", "expected a list of 2 numbers", 6},
    {"fluid_outside_domain",
     MIN_NUMERICS MIN_DOMAIN MIN_TIME
     "fluid:\n  - box: {min: [0, 0], max: [0.5, 0.5]}\n  - box: {min: [0.5, 0.5], max: [1.5, 1]}\n",
     "fluid[1]", "lies outside the domain: vertex [1.5, 0.5]", 6},
    {"porous_outside_domain",
     MIN_CASE "porous:\n  - {polygon: [[0, 0], [1, 0], [0, -1]], porosity: 0.4, d50: 0.01}\n",
     "porous[0]", "lies outside the domain", 6},
    {"wall_box_outside_domain", MIN_CASE "walls:\n  - box: {min: [-2, 0], max: [0, 1]}\n",
     "walls[0]", "lies outside the domain", 6},
    {"tank_walls_outside_domain", MIN_CASE "walls:\n  - tank: {min: [0, 0], max: [1, 1]}\n",
     "walls[0]", "the left tank wall (0.03 m thick", 6},
    // 2 h - dx/2 = 3.5 dx reaches past 3 layers (0.03 m)
    {"tank_wall_thinner_than_the_support",
     "numerics: {dx: 0.01, h_over_dx: 2.0}\n"
     "domain: {min: [-0.1, -0.1], max: [1.1, 1.1]}\n" MIN_FLUID MIN_TIME
     "walls:\n  - tank: {min: [0, 0], max: [1, 1], sides: [bottom]}\n",
     "walls[0]",
     "the bottom tank wall is 0.03 m thick (3 layers), but the kernel support of the fluid "
     "beside it reaches 0.035 m into it; set numerics.wall_layers to at least 4",
     6},
    // h = 1.3 dx / sqrt(0.25) in the zone on the bed: 2 h - dx/2 = 4.7 dx
    {"tank_wall_thinner_than_the_scaled_support",
     "numerics: {dx: 0.01, h_scaling: porosity}\n"
     "domain: {min: [-0.1, -0.1], max: [1.1, 1.1]}\n" MIN_FLUID MIN_TIME
     "walls:\n  - tank: {min: [0, 0], max: [1, 1], sides: [left, bottom]}\n"
     "porous:\n  - {box: {min: [0.4, -0.03], max: [0.6, 0.2]}, porosity: 0.25, d50: 0.01}\n",
     "walls[0]",
     "the bottom tank wall is 0.03 m thick (3 layers), but the kernel support of the fluid "
     "beside it (h = 1.3 dx / sqrt(n) in porous[0], n = 0.25, with numerics.h_scaling: "
     "porosity) reaches 0.047 m into it; set numerics.wall_layers to at least 5",
     6},
    {"porosity_high",
     MIN_CASE "porous:\n  - box: {min: [0, 0], max: [0.5, 0.5]}\n"
              "    d50: 0.01\n    porosity: 0.4\n  - box: {min: [0.5, 0], max: [1, 0.5]}\n"
              "    porosity: 1.5\n    d50: 0.01\n",
     "porous[1].porosity", "must be in (0, 1], got 1.5", 10},
    {"porosity_zero", MIN_CASE "porous:\n  - {box: {min: [0, 0], max: [1, 1]}, porosity: 0}\n",
     "porous[0].porosity", "must be in (0, 1], got 0", 6},
    {"d50_missing", MIN_CASE "porous:\n  - {box: {min: [0, 0], max: [1, 1]}, porosity: 0.4}\n",
     "porous[0].d50", "required key is missing", 6},
    {"d50_zero", MIN_CASE "porous:\n  - box: {min: [0, 0], max: [1, 1]}\n    d50: 0\n",
     "porous[0].d50", "must be > 0, got 0", 7},
    {"engelund_d50_missing",
     MIN_CASE "porous:\n  - {box: {min: [0, 0], max: [1, 1]}, closure: engelund, alpha: 1}\n",
     "porous[0].d50", "required key is missing", 6},
    {"kp_zero",
     MIN_CASE "porous:\n  - {box: {min: [0, 0], max: [1, 1]}, closure: direct, kp: 0,"
              " cf: 0.1}\n",
     "porous[0].kp", "must be > 0, got 0", 6},
    {"cf_negative",
     MIN_CASE "porous:\n  - {box: {min: [0, 0], max: [1, 1]}, closure: direct,"
              " kp: 1e-8, cf: -0.1}\n",
     "porous[0].cf", "must be >= 0, got -0.1", 6},
    {"kp_with_wu2020",
     MIN_CASE "porous:\n  - box: {min: [0, 0], max: [1, 1]}\n    d50: 0.01\n"
              "    kp: 1e-8\n",
     "porous[0].kp", "not used with closure: wu2020; remove it", 8},
    {"value_with_taylor_green",
     MIN_NUMERICS MIN_DOMAIN MIN_TIME
     "fluid:\n  - box: {min: [0, 0], max: [1, 1]}\n    initial_velocity:\n"
     "      type: taylor_green\n      value: [1, 0]\n",
     "fluid[0].initial_velocity.value", "not used with type: taylor_green", 8},
    {"porous_conflict",
     MIN_CASE "porous:\n"
              "  - {box: {min: [0, 0], max: [0.5, 0.5]}, porosity: 0.4, d50: 0.01}\n"
              "  - {box: {min: [0.6, 0.6], max: [1, 1]}, porosity: 0.4, d50: 0.01}\n"
              "  - {box: {min: [0.4, 0.4], max: [0.55, 0.55]}, porosity: 0.3, d50: 0.01}\n",
     "porous[2]", "conflicting porous zones porous[0] and porous[2] overlap", 8},
    {"tank_sides_empty",
     MIN_CASE "walls:\n  - tank: {min: [0.1, 0.1], max: [0.9, 0.9], sides: []}\n",
     "walls[0].tank.sides", "needs at least one of left, right, bottom, top", 6},
    {"tank_side_unknown",
     MIN_CASE "walls:\n  - tank: {min: [0.1, 0.1], max: [0.9, 0.9], sides: [lft, right]}\n",
     "walls[0].tank.sides[0]",
     "unknown side 'lft', allowed: left, right, bottom, top; did you "
     "mean 'left'?",
     6},
    {"tank_side_twice",
     MIN_CASE "walls:\n  - tank: {min: [0.1, 0.1], max: [0.9, 0.9], sides: [top, top]}\n",
     "walls[0].tank.sides[1]", "listed twice", 6},
    {"wall_slip_unknown",
     MIN_CASE "walls:\n  - tank: {min: [0.1, 0.1], max: [0.9, 0.9]}\n    slip: free-slip\n",
     "walls[0].slip",
     "unknown choice 'free-slip', allowed: no_slip, free_slip; did you mean 'free_slip'?", 7},
    {"wall_slip_not_a_name",
     MIN_CASE "walls:\n  - box: {min: [0.6, 0.6], max: [0.9, 0.9]}\n    slip: [no_slip]\n",
     "walls[0].slip", "expected a name", 7},
    {"slip_inside_tank",
     MIN_CASE "walls:\n  - tank: {min: [0.1, 0.1], max: [0.9, 0.9], slip: free_slip}\n",
     "walls[0].tank.slip", "unknown key", 6},
    {"tank_and_box",
     MIN_CASE "walls:\n  - tank: {min: [0.1, 0.1], max: [0.9, 0.9]}\n"
              "    box: {min: [0, 0], max: [1, 1]}\n",
     "walls[0]", "one of tank, box, polygon", 6},
    {"tank_in_fluid",
     MIN_NUMERICS MIN_DOMAIN MIN_TIME "fluid:\n  - tank: {min: [0.1, 0.1], max: [0.9, 0.9]}\n",
     "fluid[0].tank", "unknown key", 5},
    {"name_empty", MIN_CASE "name: \"\"\n", "name", "must not be empty", 5},
};

INSTANTIATE_TEST_SUITE_P(CaseLoader, MalformedCase, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& param) {
                           return std::string(param.param.label);
                         });

TEST(CaseLoader, MessageFormatIsFileLineKeyReason) {
  const std::string msg = test::case_error_of(MIN_CASE
                                              "porous:\n  - {box: {min: [0, 0], max: [1, 1]}, "
                                              "porosity: 1.5, d50: 0.01}\n");
  EXPECT_EQ(msg, "case.yaml:6: porous[0].porosity: must be in (0, 1], got 1.5");
}

TEST(CaseLoader, SimpleNonConvexPolygonsAreAccepted) {
  // an L, and a comb whose teeth come within 2e-6 m of each other
  std::string comb = "[[0.1, 0.1], [0.9, 0.1]";
  for (int k = 4; k >= 0; --k) {
    const double x = 0.1 + 0.16 * k;
    comb += fmt::format(", [{}, 0.9], [{}, 0.2]", x + 0.16 - 1e-6, x + 1e-6);
  }
  comb += ", [0.1, 0.9]]";
  const CaseSpec s = load_case_from_string(
      MIN_CASE "walls:\n  - polygon: [[0.6, 0.6], [0.9, 0.6], [0.9, 0.7], [0.7, 0.7], [0.7, 0.9], "
               "[0.6, 0.9]]\n"
               "porous:\n  - {polygon: " + comb + ", porosity: 0.4, d50: 0.01}\n",
      "x.yaml");
  ASSERT_EQ(s.porous.size(), 1u);
  EXPECT_EQ(std::get<PolygonShape>(s.porous[0].shape).vertices.size(), 13u);
}

TEST(CaseLoader, PolygonWithTooManyVerticesIsRefusedBeforeItsChecks) {
  std::string poly = "[";
  for (int k = 0; k < 10001; ++k) {
    const double a = 2 * kPi * k / 10001;
    poly += fmt::format("{}[{}, {}]", k ? ", " : "", 0.5 + 0.4 * std::cos(a), 0.5 + 0.4 * std::sin(a));
  }
  poly += "]";
  const std::string msg = test::case_error_of(MIN_CASE "walls:\n  - polygon: " + poly + "\n");
  EXPECT_EQ(msg, "case.yaml:6: walls[0].polygon: a polygon may have at most 10000 vertices, got "
                 "10001");
}

TEST(CaseLoader, OverlappingZonesWithEqualParametersAreAllowed) {
  const CaseSpec s = load_case_from_string(
      MIN_CASE
      "porous:\n"
      "  - {box: {min: [0, 0], max: [0.5, 0.5]}, porosity: 0.4, d50: 0.01}\n"
      "  - {box: {min: [0.4, 0.4], max: [0.6, 0.6]}, porosity: 0.4, d50: 0.01}\n"
      "  - {box: {min: [0.5, 0], max: [1, 0.4]}, porosity: 0.3, d50: 0.01}\n",
      "x.yaml");
  EXPECT_EQ(s.porous.size(), 3u);  // the third only touches the first along an edge
}

TEST(CaseLoader, TankWallThickEnoughForTheScaledSupportIsAccepted) {
  // h = 1.3 dx / sqrt(0.25): 2 h - dx / 2 = 4.7 dx, so 5 layers hold it; the zone is 0.4 m from
  // the left wall, beyond its support, and the left wall needs only the clear-water 2.1 dx
  const std::string rest =
      "domain: {min: [-0.1, -0.1], max: [1.1, 1.1]}\n" MIN_FLUID MIN_TIME
      "walls:\n  - tank: {min: [0, 0], max: [1, 1], sides: [left, bottom]}\n"
      "porous:\n  - {box: {min: [0.4, -0.05], max: [0.6, 0.2]}, porosity: 0.25, d50: 0.01}\n";
  const CaseSpec s = load_case_from_string(
      "numerics: {dx: 0.01, h_scaling: porosity, wall_layers: 5}\n" + rest, "x.yaml");
  EXPECT_EQ(s.numerics.wall_layers, 5);
  // without h_scaling the zone's particles keep h = 1.3 dx, and 3 layers hold them
  const CaseSpec plain = load_case_from_string("numerics: {dx: 0.01}\n" + rest, "x.yaml");
  EXPECT_EQ(plain.numerics.wall_layers, 3);
  // one layer fewer than needed with the scaling is refused
  EXPECT_NE(test::case_error_of("numerics: {dx: 0.01, h_scaling: porosity, wall_layers: 4}\n" +
                                rest)
                .find("at least 5"),
            std::string::npos);
}

// ------------------------------------------------------------------------------------------
// Files
// ------------------------------------------------------------------------------------------

TEST(CaseLoader, MissingFileNamesThePath) {
  const std::filesystem::path missing = "/nonexistent-porosph/dir/dambreak.yaml";
  try {
    load_case(missing);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(missing.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("cannot read the case file"), std::string::npos) << msg;
    EXPECT_EQ(e.exit_code(), 2);
  }
}

TEST(CaseLoader, LoadsAFileAndNamesItInMessages) {
  const auto dir = std::filesystem::temp_directory_path() / "porosph_test_case_loader";
  std::filesystem::create_directories(dir);
  const auto good = dir / "good.yaml";
  const auto bad = dir / "bad.yaml";
  std::ofstream(good) << kFullCase;
  std::ofstream(bad) << MIN_CASE "physics: {density: 0}\n";
  const CaseSpec s = load_case(good);
  EXPECT_EQ(s.source_file, good.string());
  EXPECT_EQ(s.porous.size(), 3u);
  try {
    load_case(bad);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), bad.string() + ":5: physics.density: must be > 0, got 0");
  }
  std::filesystem::remove_all(dir);
}

// ------------------------------------------------------------------------------------------
// Registry, loader and documentation agree
// ------------------------------------------------------------------------------------------

const std::string kDocPath = POROSPH_SOURCE_DIR "/docs/case-format.md";

TEST(CaseKeys, DocumentationListsEveryKey) {
  const std::string doc = test::read_file(kDocPath);
  ASSERT_FALSE(doc.empty()) << "cannot read " << kDocPath;
  for (const auto& k : case_key_docs()) {
    EXPECT_NE(doc.find("`" + k.path + "`"), std::string::npos) << k.path << " not in " << kDocPath;
  }
}

TEST(CaseKeys, EveryEntryIsComplete) {
  std::set<std::string> seen;
  for (const auto& k : case_key_docs()) {
    EXPECT_TRUE(seen.insert(k.path).second) << "duplicate " << k.path;
    EXPECT_FALSE(k.type.empty()) << k.path;
    EXPECT_FALSE(k.unit.empty()) << k.path;
    EXPECT_FALSE(k.default_value.empty()) << k.path;
    EXPECT_FALSE(k.description.empty()) << k.path;
    const auto dot = k.path.rfind('.');
    if (dot == std::string::npos) continue;
    std::string parent = k.path.substr(0, dot);
    if (parent.ends_with("[]")) parent.resize(parent.size() - 2);
    EXPECT_NE(find_case_key(parent), nullptr) << "no parent for " << k.path;
  }
}

TEST(CaseKeys, LoaderRejectsKeysNotInTheRegistry) {
  ASSERT_EQ(find_case_key("numerics.ppe.preconditioner"), nullptr);
  const std::string msg = test::case_error_of(
      "numerics:\n  dx: 0.01\n  ppe: {preconditioner: jacobi}\n" MIN_DOMAIN MIN_FLUID MIN_TIME);
  EXPECT_NE(msg.find("case.yaml:3: numerics.ppe.preconditioner: unknown key"), std::string::npos)
      << msg;
  // And accepts every child the registry lists under a section (here: physics).
  EXPECT_EQ(case_key_children("physics"),
            (std::vector<std::string>{"gravity", "slope", "density", "viscosity", "turbulence"}));
}

TEST(CaseKeys, NormalizeKeyPath) {
  EXPECT_EQ(normalize_key_path("fluid[12].box.min"), "fluid[].box.min");
  EXPECT_EQ(normalize_key_path("walls[0].polygon[3]"), "walls[].polygon[]");
  EXPECT_EQ(normalize_key_path("numerics.dx"), "numerics.dx");
}

/// Every key path (normalized) of a YAML tree, maps only; list items add "[]".
void collect_paths(const YAML::Node& node, const std::string& path, std::set<std::string>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string p = path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar();
      out.insert(p);
      collect_paths(kv.second, p, out);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) {
      if (item.IsMap()) collect_paths(item, path + "[]", out);
    }
  }
}

TEST(CaseKeys, ResolvedCasesUseEveryRegistryKeyAndNoOther) {
  std::set<std::string> emitted;
  collect_paths(YAML::Load(case_to_yaml(load_case_from_string(kFullCase, "a.yaml"))), "", emitted);
  collect_paths(YAML::Load(case_to_yaml(load_case_from_string(kFlumeCase, "f.yaml"))), "", emitted);
  // A production case (no scheme keys) writes numerics.scheme; the standing wave its bed.
  collect_paths(YAML::Load(case_to_yaml(load_case_from_string(
                    "numerics: {dx: 0.01}\ndomain: {min: [0, 0], max: [1, 1]}\n"
                    "fluid: [{box: {min: [0, 0], max: [0.5, 0.5]}, initial_velocity: {type: "
                    "standing_wave, amplitude: 0.01, wavelength: 1, bed: 0}}]\ntime: {end: 1}\n",
                    "p.yaml"))),
                "", emitted);
  for (const auto& p : emitted) EXPECT_NE(find_case_key(p), nullptr) << p;
  for (const auto& k : case_key_docs()) {
    EXPECT_EQ(emitted.count(k.path), 1u) << k.path << " is never written by case_to_yaml";
  }
}

/// Compares a registry default (YAML text) with the value case_to_yaml wrote.
void expect_same_value(const YAML::Node& expected, const YAML::Node& got, const std::string& p) {
  ASSERT_EQ(expected.Type(), got.Type()) << p;
  if (expected.IsSequence()) {
    ASSERT_EQ(expected.size(), got.size()) << p;
    for (std::size_t i = 0; i < expected.size(); ++i) expect_same_value(expected[i], got[i], p);
    return;
  }
  double a = 0, b = 0;
  if (YAML::convert<double>::decode(expected, a) && YAML::convert<double>::decode(got, b)) {
    EXPECT_DOUBLE_EQ(a, b) << p;
  } else {
    EXPECT_EQ(expected.Scalar(), got.Scalar()) << p;
  }
}

/// The node at dotted `path` below `node` (no list indices).
YAML::Node lookup(const YAML::Node& node, const std::string& path) {
  const auto dot = path.find('.');
  if (dot == std::string::npos) return node[path];
  return lookup(node[path.substr(0, dot)], path.substr(dot + 1));
}

TEST(CaseKeys, RegistryDefaultsAreTheCaseSpecDefaults) {
  const YAML::Node minimal = YAML::Load(case_to_yaml(load_case_from_string(kMinimalCase, "m")));
  const YAML::Node flume = YAML::Load(case_to_yaml(load_case_from_string(kMinimalFlumeCase, "f")));
  int checked = 0;
  for (const auto& k : case_key_docs()) {
    // flow.* exists only in a periodic flume.
    const YAML::Node& resolved = k.path.rfind("flow.", 0) == 0 ? flume : minimal;
    if (k.type == "map" || k.default_value == "required" || k.path.find('[') != std::string::npos ||
        k.path.find('.') == std::string::npos) {
      continue;
    }
    // The resolved case leaves the drive's default sensor out (checkpoints of earlier cases
    // resume); FlumeKeysParse checks that default on the spec.
    if (k.path == "flow.damping_zone.drive_proportional") {
      EXPECT_FALSE(lookup(resolved, k.path)) << k.path;
      continue;
    }
    if (k.path == "numerics.porosity_reference") {
      EXPECT_FALSE(resolved["numerics"]["porosity_reference"]) << k.path;
      EXPECT_EQ(k.default_value, "point");
      EXPECT_EQ(load_case_from_string(kMinimalCase, "m").numerics.porosity_reference,
                PorosityReferenceKind::point);
      continue;
    }
    // A default that names another key (probes.interval: output.interval) is that key's value.
    const bool names_key =
        k.default_value.find('.') != std::string::npos && find_case_key(k.default_value);
    const YAML::Node expected = names_key
                                    ? lookup(resolved, k.default_value)
                                    : YAML::Load(k.default_value);
    expect_same_value(expected, lookup(resolved, k.path), k.path);
    ++checked;
  }
  EXPECT_GT(checked, 20);
  EXPECT_EQ(minimal["name"].Scalar(), find_case_key("name")->default_value);
}

/// The complete example of docs/case-format.md is a valid case.
TEST(CaseKeys, DocumentedExampleLoads) {
  const std::string doc = test::read_file(kDocPath);
  const auto heading = doc.find("## Complete example");
  ASSERT_NE(heading, std::string::npos);
  const auto start = doc.find("```yaml\n", heading);
  ASSERT_NE(start, std::string::npos);
  const auto end = doc.find("```", start + 8);
  const CaseSpec s = load_case_from_string(doc.substr(start + 8, end - start - 8), "doc-example");
  EXPECT_EQ(s.name, "dambreak");
  EXPECT_GE(s.fluid.size(), 1u);
}

}  // namespace
}  // namespace porosph
