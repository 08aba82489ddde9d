// Failures on purpose (docs/reliability.md): each instability stops the run with a message
// naming the step, the time, the particle id, its position and the quantity; geometry that
// cannot be filled is refused with its specific message before anything runs. The same
// failures through the command line (exit codes, diagnostic files) are in
// tests/python/test_cli_reliability.py.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "../test_support_sim.hpp"
#include "porosph/app/footprint.hpp"
#include "porosph/app/runner.hpp"
#include "porosph/app/simulation.hpp"
#include "porosph/core/error.hpp"
#include "porosph/io/case_loader.hpp"
#include "porosph/io/checkpoint.hpp"
#include "porosph/solver/time_step.hpp"

namespace porosph {
namespace {

namespace fs = std::filesystem;

const std::string kTank = test::tiny_tank_yaml("{directory: out, interval: 0.01}");

/// kTank with `from` replaced by `to` (exactly once).
std::string tank_with(const std::string& from, const std::string& to) {
  return test::replace_once(kTank, from, to);
}

class Failures : public test::OneThreadTest {};

/// Steps until the run fails; returns the message (fails the test if it does not).
std::string instability_of(Simulation& sim, int max_steps = 50) {
  return test::message_of<InstabilityError>(
      [&] {
        for (int s = 0; s < max_steps; ++s) sim.step(1.0);
      },
      "no InstabilityError in " + std::to_string(max_steps) + " steps");
}

void expect_has(const std::string& msg, const std::string& part) {
  EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' missing from: " << msg;
}

/// The fluid slot of the particle with id `pid`.
std::size_t slot_of(const ParticleStore& ps, std::int64_t pid) {
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.id[i] == pid) return i;
  ADD_FAILURE() << "no particle id " << pid;
  return 0;
}

/// An interior fluid particle (away from walls and the surface): id of the one nearest (0.05, 0.02).
std::int64_t interior_id(const ParticleStore& ps) {
  std::size_t best = 0;
  Real d = 1e9;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    const Real di = norm(ps.r[i] - Vec2{{0.05, 0.02}});
    if (di < d) d = di, best = i;
  }
  return ps.id[best];
}

TEST_F(Failures, NaNVelocityIsNamed) {
  Simulation sim(test::case_from_yaml(kTank));
  sim.step(1.0);
  const std::int64_t pid = interior_id(sim.particles());
  sim.particles().u[slot_of(sim.particles(), pid)][1] = std::numeric_limits<Real>::quiet_NaN();
  const std::string msg = instability_of(sim);
  expect_has(msg, "step 2 from t = ");
  expect_has(msg, "non-finite");
  expect_has(msg, "particle id ");
  expect_has(msg, "at (");
}

TEST_F(Failures, HugeBodyForceStopsAtTheTimeStepLimit) {
  Simulation sim(test::case_from_yaml(tank_with("gravity: [0, -9.81]", "gravity: [0, -1.0e160]")));
  const std::string msg = instability_of(sim);
  expect_has(msg, "step 1 from t = 0 s");
  expect_has(msg, "fell below numerics.dt_min");
  expect_has(msg, "|g| = inf m/s^2");
  expect_has(msg, "fastest particle id ");
}

// The escape: a body force of 1e5 m/s^2 upwards throws the water out of the open tank top and
// the domain (y > 0.15 m) after ~1.4 ms. (A downward 1e6 m/s^2 used to do it only through the
// closed-system pressure-level instability fixed in projection.cpp, docs/porous.md §8.)
TEST_F(Failures, ParticleLeavingTheDomainIsNamed) {
  Simulation sim(test::case_from_yaml(tank_with("gravity: [0, -9.81]", "gravity: [0, 1.0e5]")));
  const std::string msg = instability_of(sim, 200);
  expect_has(msg, "from t = ");
  expect_has(msg, "left the domain at (");
  expect_has(msg, "particle id ");
  expect_has(msg, "m/s");
}

TEST_F(Failures, DensityOutsideTheBandIsNamed) {
  Simulation sim(test::case_from_yaml(kTank));
  const std::int64_t pid = interior_id(sim.particles());
  sim.particles().m[slot_of(sim.particles(), pid)] *= 10;  // rho* ~ 3 rho0 around it
  const std::string msg = instability_of(sim);
  expect_has(msg, "step 1 from t = 0 s");
  expect_has(msg, "density out of the sane band: particle id ");
  expect_has(msg, "rho* = ");
  expect_has(msg, "band [0.2, 1.5] n rho0");
}

TEST_F(Failures, PpeCapIsNamed) {
  Simulation sim(test::case_from_yaml(tank_with("numerics: {dx: 0.01}",
                                                "numerics: {dx: 0.01, ppe: {max_iterations: 1}}")));
  const std::string msg = instability_of(sim);
  expect_has(msg, "step 1 from t = 0 s");
  expect_has(msg, "did not converge");
  expect_has(msg, "numerics.ppe.max_iterations 1");
  expect_has(msg, "largest residual");
  expect_has(msg, "at particle id ");
}

TEST_F(Failures, RunKeepsTheFailedStateAndTheLastGoodCheckpoint) {
  const fs::path out = fs::path(POROSPH_BINARY_DIR) / "test_reliability_tmp" / "unstable";
  fs::remove_all(out);
  CaseSpec spec = test::case_from_yaml(tank_with("gravity: [0, -9.81]", "gravity: [0, 1.0e5]"));
  spec.output.checkpoint_interval = 2e-4;
  try {
    run_case(spec, test::quiet_run(out));
    ADD_FAILURE() << "the run did not fail";
  } catch (const InstabilityError& e) {
    expect_has(e.what(), "left the domain");
    expect_has(e.what(), "diagnostic_last.vtp");
    expect_has(e.what(), "last good checkpoint");
  }
  EXPECT_TRUE(fs::is_regular_file(out / "vtk" / "diagnostic_last.vtp"));
  const Checkpoint failed = read_checkpoint(out / kDiagnosticCheckpointFile);
  const Checkpoint good = read_checkpoint(out / kCheckpointFile);
  EXPECT_LT(good.steps, failed.steps + 1);
  EXPECT_LE(good.time, failed.time);
  bool all_inside = true;
  for (const auto& r : good.particles.r)
    all_inside = all_inside && r[1] < 0.15 && r[1] > -0.05;
  EXPECT_TRUE(all_inside) << "the last good checkpoint holds an escaped particle";
}

// --- geometry that cannot be filled ------------------------------------------------------

/// The message of the InputError that building a Simulation of `yaml` throws.
std::string input_error_of(const std::string& yaml) {
  return test::message_of<InputError>([&] { Simulation sim(test::case_from_yaml(yaml)); },
                                      "accepted:\n" + yaml);
}

// A step towards a time that must be landed on is never a sliver (time_step.hpp): the whole
// remainder where it fits, the stable step where half a step or more is left, else two halves.
TEST(StepTowards, NeverLeavesASliverBeforeTheTarget) {
  const Real dt = 6.2e-4;
  EXPECT_DOUBLE_EQ(step_towards(dt, 10 * dt), dt);
  EXPECT_DOUBLE_EQ(step_towards(dt, 1.5 * dt), dt);  // leaves half a step
  EXPECT_DOUBLE_EQ(step_towards(dt, dt + 2e-7), 0.5 * (dt + 2e-7));
  EXPECT_DOUBLE_EQ(step_towards(dt, 0.3 * dt), 0.3 * dt);
  EXPECT_DOUBLE_EQ(step_towards(dt, dt * (1 + 1e-12)), dt * (1 + 1e-12));  // round-off: one step
  // Walk to the target from every offset: no step under half the stable one, landing exactly.
  for (int k = 1; k <= 400; ++k) {
    const Real target = 3.0 * dt + 1e-3 * k * dt;
    Real t = 0, shortest = dt;
    int steps = 0;
    while (t < target && steps < 100) {
      const Real s = step_towards(dt, target - t);
      shortest = std::min(shortest, s);
      t += s;
      ++steps;
    }
    EXPECT_NEAR(t, target, 1e-15) << k;
    EXPECT_GE(shortest, 0.5 * dt * (1 - 1e-12)) << k;
  }
}

// The solver takes it: a cap just over its stable step gives two halves, not a step and a sliver.
TEST_F(Failures, StepJustShortOfATimeIsSplitInTwo) {
  Simulation sim(test::case_from_yaml(kTank));
  const Real dt0 = sim.step(1.0).dt;
  const Real cap = dt0 * (1 + 1e-4);
  const StepStats a = sim.step(cap);
  EXPECT_NEAR(a.dt, 0.5 * cap, 0.05 * cap);
  const StepStats b = sim.step(cap - a.dt);
  EXPECT_DOUBLE_EQ(a.dt + b.dt, cap);
}

TEST(Geometry, RegionThinnerThanTheSpacingIsRefused) {
  const std::string msg = input_error_of(
      tank_with("box: {min: [0, 0], max: [0.1, 0.05]}", "box: {min: [0, 0], max: [0.1, 0.004]}"));
  expect_has(msg, "test-case.yaml:6: fluid[0]");
  expect_has(msg, "region holds no fluid particle at dx = 0.01");
}

TEST(Geometry, ZeroAreaWallBoxIsRefused) {
  const std::string msg = input_error_of(
      tank_with("bottom]}\n", "bottom]}\n  - box: {min: [0.12, 0], max: [0.1204, 0.1]}\n"));
  expect_has(msg, "walls[1]");
  expect_has(msg, "region holds no wall particle");
}

TEST(Geometry, WallsOverlappingFluidAreRefused) {
  const std::string msg = input_error_of(
      tank_with("bottom]}\n", "bottom]}\n  - box: {min: [0.02, 0.0], max: [0.05, 0.03]}\n"));
  expect_has(msg, "fluid[0] overlaps walls[1]");
  expect_has(msg, "closer than dx/2; regions must not overlap");
}

TEST(Geometry, FluidOutsideTheDomainIsRefused) {
  const std::string msg = input_error_of(
      tank_with("box: {min: [0, 0], max: [0.1, 0.05]}", "box: {min: [0, 0], max: [0.1, 0.2]}"));
  expect_has(msg, "fluid[0]");
  expect_has(msg, "lies outside the domain");
}

// ------------------------------------------------------------------------------------------
// The estimate before filling (app/footprint.hpp) against the particles built
// ------------------------------------------------------------------------------------------

/// Fluid: a slanted triangle with a box zone in it, a non-convex L with a convex (triangular)
/// zone in it; walls: a tank and a slanted solid pentagon. Every combination the estimate
/// computes exactly or from areas.
const char* const kPolygonCase = R"(name: polygons
domain: {min: [-0.1, -0.1], max: [2.1, 2.1]}
numerics: {dx: 0.01, packing: {enabled: false}}
time: {end: 0.1}
fluid:
  - polygon: [[0.05, 0.05], [0.95, 0.1], [0.1, 0.9]]
  - polygon: [[1.05, 0.05], [1.95, 0.05], [1.95, 0.4], [1.4, 0.4], [1.4, 0.95], [1.05, 0.95]]
walls:
  - tank: {min: [0, 0], max: [2, 2], sides: [left, right, bottom]}
  - polygon: [[0.3, 1.2], [0.8, 1.1], [0.9, 1.5], [0.55, 1.8], [0.2, 1.55]]
porous:
  - {box: {min: [0.2, 0.2], max: [0.5, 0.45]}, porosity: 0.4, d50: 0.01}
  - {polygon: [[1.1, 0.1], [1.9, 0.1], [1.1, 0.8]], porosity: 0.3, d50: 0.01}
)";

TEST(Footprint, EstimateIsWithinTwoPercentOfTheParticlesBuilt) {
  const CaseSpec spec = load_case_from_string(kPolygonCase, "polygons.yaml");
  const Footprint f = estimate_footprint(spec);
  const ParticleStore ps = particles_from_case(spec);
  const auto fluid = static_cast<Real>(ps.count(ParticleKind::fluid));
  const auto wall = static_cast<Real>(ps.count(ParticleKind::wall));
  EXPECT_GT(fluid, 5000);  // the case is what it says: two regions of some 3,000 each
  EXPECT_NEAR(f.particles.fluid, fluid, 0.02 * fluid);
  EXPECT_NEAR(f.particles.wall, wall, 0.02 * wall);
  // the memory: 32 MiB, 4000 B per particle, the dx / 2 grid over the domain is smaller
  EXPECT_NEAR(f.bytes, kBaseBytes + kBytesPerParticle * f.particles.total(), 1.0);
  EXPECT_NEAR(f.cells, 440.0 * 440.0, 1.0);
}

TEST(Footprint, TwoNonConvexPolygonsGiveAnUpperBound) {
  // the L's zone is an L too: their overlap is not computed, the zone counts as clear water
  const std::string yaml = test::replace_once(kPolygonCase, "[[1.1, 0.1], [1.9, 0.1], [1.1, 0.8]]",
                                              "[[1.1, 0.1], [1.9, 0.1], [1.9, 0.3], [1.3, 0.3], "
                                              "[1.3, 0.8], [1.1, 0.8]]");
  const CaseSpec spec = load_case_from_string(yaml, "polygons.yaml");
  const Footprint f = estimate_footprint(spec);
  const auto fluid = static_cast<Real>(particles_from_case(spec).count(ParticleKind::fluid));
  // by what the zone's lattice saves: (1 - n) of its 0.26 m^2 / dx^2 = 2,600 points
  EXPECT_NEAR(f.particles.fluid - fluid, 0.7 * 2600, 0.1 * 0.7 * 2600);
}

TEST(Footprint, AbsurdSpacingIsRefusedNamingDxTheEstimateAndTheLimit) {
  const std::string yaml = test::replace_once(kPolygonCase, "dx: 0.01", "dx: 1.0e-7");
  const CaseSpec spec = load_case_from_string(yaml, "polygons.yaml");
  const Footprint f = estimate_footprint(spec);
  // the fluid is areas over dx^2: 1e10 times its count at dx = 0.01, less the lattices'
  // round-off there; the tank's layers are lengths over dx, 1e5 times theirs
  const CaseSpec fine = load_case_from_string(kPolygonCase, "polygons.yaml");
  const Footprint at_fine = estimate_footprint(fine);
  EXPECT_NEAR(f.particles.fluid, 1e10 * at_fine.particles.fluid, 0.02 * 1e10 * at_fine.particles.fluid);
  EXPECT_GT(f.particles.fluid, 1e13);
  ResourceLimits limits;
  limits.max_bytes = 4.0 * (1u << 30);
  const std::string msg = test::message_of<InputError>([&] { check_footprint(spec, f, limits); });
  expect_has(msg, "polygons.yaml:3: numerics.dx: 1e-07 m gives an estimated ");
  expect_has(msg, "more than the limit of 4.0 GiB (--max-memory)");
  // within the memory, the particle limit and the 32-bit indices still hold
  limits.max_bytes = 1e30;
  expect_has(test::message_of<InputError>([&] { check_footprint(spec, f, limits); }),
             "a run can index (32-bit indices)");
  limits.max_particles = 1000;
  expect_has(test::message_of<InputError>(
                 [&] { check_footprint(fine, estimate_footprint(fine), limits); }),
             "more than --max-particles 1,000");
}

TEST(Footprint, OverflowingCoordinatesAreBeyondEveryLimit) {
  // box sides of 2e308 overflow to inf, and the porous lattice's difference to NaN: refused,
  // never estimated as 0
  const CaseSpec spec = load_case_from_string(
      "domain: {min: [-1.0e+308, -1.0e+308], max: [1.0e+308, 1.0e+308]}\n"
      "numerics: {dx: 1.0e+300}\ntime: {end: 1}\n"
      "fluid: [{box: {min: [-1.0e+308, -1.0e+308], max: [1.0e+308, 1.0e+308]}}]\n"
      "porous: [{box: {min: [-1.0e+308, -1.0e+308], max: [1.0e+308, 1.0e+308]}, porosity: 0.5, "
      "d50: 0.01}]\n",
      "huge.yaml");
  const Footprint f = estimate_footprint(spec);
  EXPECT_TRUE(std::isinf(f.particles.fluid)) << f.particles.fluid;
  ResourceLimits limits;
  limits.max_bytes = 1e300;
  expect_has(test::message_of<InputError>([&] { check_footprint(spec, f, limits); }),
             "huge.yaml:2: numerics.dx: 1e+300 m gives an estimated inf particles");
}

TEST(Footprint, ThinSlantedPolygonIsRefusedForItsBoundingBox) {
  // 5 m^2 of water in a 1000 m x 1000 m bounding box: 200,000 particles, and 4e10 lattice
  // points to test at dx = 5 mm (minutes); at dx = 5 cm it is 4e8 and goes on to the filling
  const std::string yaml =
      "domain: {min: [0, 0], max: [1000, 1000]}\nnumerics: {dx: 0.005}\ntime: {end: 1}\n"
      "fluid: [{polygon: [[0, 0], [1000, 999.99], [1000, 1000]]}]\n";
  const CaseSpec spec = load_case_from_string(yaml, "thin.yaml");
  const Footprint f = estimate_footprint(spec);
  EXPECT_NEAR(f.particles.fluid, 2e5, 1.0);
  EXPECT_NEAR(f.lattice_tests, 4e10, 1.0);
  expect_has(test::message_of<InputError>([&] { check_footprint(spec, f, ResourceLimits{}); }),
             "thin.yaml:2: numerics.dx: 0.005 m makes the filling test 4e+10 lattice points for "
             "200,000 particles");
  // (the memory limit lifted: the overlap check's dx / 2 cell grid over this domain alone would
  // take 96 GB at dx = 5 cm, and is refused for it otherwise)
  const CaseSpec coarse =
      load_case_from_string(test::replace_once(yaml, "dx: 0.005", "dx: 0.05"), "thin.yaml");
  ResourceLimits lifted;
  lifted.max_bytes = 1e12;
  EXPECT_NO_THROW(check_footprint(coarse, estimate_footprint(coarse), lifted));
  EXPECT_GT(estimate_footprint(coarse).bytes, 80e9);
}

TEST(Footprint, ByteSizesParse) {
  EXPECT_DOUBLE_EQ(parse_byte_size("4G", "--max-memory"), 4.0 * (1u << 30));
  EXPECT_DOUBLE_EQ(parse_byte_size("1.5GiB", "--max-memory"), 1.5 * (1u << 30));
  EXPECT_DOUBLE_EQ(parse_byte_size("512M", "--max-memory"), 512.0 * (1u << 20));
  EXPECT_DOUBLE_EQ(parse_byte_size("2000", "--max-memory"), 2000.0);
  for (const char* bad : {"", "G", "4X", "-1G", "0", "nan", "4 G"})
    expect_has(test::message_of<InputError>([&] { (void)parse_byte_size(bad, "--max-memory"); }),
               "--max-memory: expected a size");
}

}  // namespace
}  // namespace porosph
