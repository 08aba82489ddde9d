// Interface packing (physics/packing.hpp, docs/porous.md §4.1): a low-porosity block on the bed
// of a small periodic flume, n = 0.25 (block lattice 2 dx), h = 2 dx, as the 60 m flume of
// cases/flume60_b12_n025.yaml at a fifth of its size. As placed, the particles one dx inside the
// block's faces sum to about 2 n rho0 (the solver's sane band ends at 1.5 n rho0); after the
// packing every fluid particle of the interface layer (|d| < dx) has rho* within 5 % of
// n(x) rho0, every band particle within the packing tolerance, and no two particles are closer
// than half a spacing.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "../test_support.hpp"
#include "porosph/app/simulation.hpp"
#include "porosph/core/error.hpp"
#include "porosph/physics/packing.hpp"

namespace porosph {
namespace {

constexpr Real kDx = 0.02;

std::string block_case(const std::string& packing) {
  return R"(
name: packing_block
domain: {min: [0, -0.08], max: [1.2, 0.9], periodic: [true, false]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics:
  dx: 0.02
  h_over_dx: 2.0
  wall_layers: 4
  dt_max: 0.002
)" + packing +
         R"(
fluid:
  - box: {min: [0, 0], max: [1.2, 0.6]}
walls:
  - tank: {min: [0, 0], max: [1.2, 0.9], sides: [bottom]}
porous:
  - box: {min: [0.48, -0.08], max: [0.72, 0.24]}
    porosity: 0.25
    d50: 0.03
time: {end: 0.01}
)";
}

PackingParams params_of(const CaseSpec& spec) {
  const SolverParams sp = solver_params_from_case(spec);
  PackingParams p;
  p.rho0 = spec.physics.density;
  p.dx = spec.numerics.dx;
  p.zones = sp.porous_zones;
  p.field = sp.porosity_field;
  p.per = sp.periodicity;
  return p;
}

struct LayerStats {
  Real lo = std::numeric_limits<Real>::infinity(), hi = -lo;  ///< range of rho* / (n rho0)
  int count = 0;                                              ///< fluid particles with |d| < width
};

/// rho* / (n(x_i) rho0) over the fluid particles with |d| < width (default: the interface layer).
LayerStats layer_stats(const CaseSpec& spec, ParticleStore ps, Real width = kDx) {
  const SolverParams sp = solver_params_from_case(spec);
  const PackingParams p = params_of(spec);
  const std::vector<Real> e = interface_density_error(sp.make_kernel(), ps, p);
  LayerStats s;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    const Real d = signed_distance(p.zones[0].outline, ps.r[i], p.field);
    if (std::abs(d) >= width) continue;
    s.lo = std::min(s.lo, 1.0 + e[i]);
    s.hi = std::max(s.hi, 1.0 + e[i]);
    ++s.count;
  }
  return s;
}

Real min_fluid_spacing(const ParticleStore& ps, const Periodicity& per) {
  Real best = std::numeric_limits<Real>::infinity();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    for (std::size_t j = 0; j < ps.size(); ++j)
      if (j != i) best = std::min(best, norm(per.delta(ps.r[i], ps.r[j])));
  }
  return best;
}

TEST(InterfacePacking, AsPlacedTheBlockFaceOvershootsTheSaneBand) {
  const CaseSpec spec = test::case_from_yaml(block_case("  packing: {enabled: false}"));
  const LayerStats s = layer_stats(spec, particles_from_case(spec));
  ASSERT_GT(s.count, 20);
  EXPECT_GT(s.hi, 1.5) << "the unrelaxed lattices should overshoot at the face";
  std::printf("as placed, layer |d| < dx: rho*/(n rho0) in [%.4f, %.4f] over %d particles\n", s.lo,
              s.hi, s.count);
}

TEST(InterfacePacking, RelaxedBandFollowsThePorosityField) {
  const CaseSpec spec = test::case_from_yaml(block_case(""));
  ASSERT_TRUE(spec.numerics.packing.enabled) << "on by default";
  const ParticleStore ps = particles_from_case(spec);
  const LayerStats s = layer_stats(spec, ps);
  ASSERT_GT(s.count, 20);
  EXPECT_GT(s.lo, 0.95);
  EXPECT_LT(s.hi, 1.05);
  // And everywhere within two kernel supports (8 dx) of the outline, band or not.
  const LayerStats wide = layer_stats(spec, ps, 8.0 * kDx);
  EXPECT_GT(wide.lo, 0.95);
  EXPECT_LT(wide.hi, 1.05);
  std::printf(
      "layer |d| < dx: rho*/(n rho0) in [%.4f, %.4f] over %d particles; |d| < 8 dx: "
      "[%.4f, %.4f] over %d\n",
      s.lo, s.hi, s.count, wide.lo, wide.hi, wide.count);

  // The packing's own report: every band particle within the default tolerance, 0.03.
  const CaseSpec off = test::case_from_yaml(block_case("  packing: {enabled: false}"));
  ParticleStore lattice = particles_from_case(off);
  PackingParams p = params_of(off);
  const SolverParams sp = solver_params_from_case(off);
  const PackingReport rep = pack_interface_particles(sp.make_kernel(), lattice, p);
  EXPECT_GT(rep.band, 50u);
  EXPECT_GT(rep.error_before, 0.5);
  EXPECT_TRUE(rep.converged);
  EXPECT_LE(rep.error_after, 0.03);
  EXPECT_LT(rep.max_displacement, 2.5 * kDx);
  // The same particles as the case path (which also re-evaluates the initial velocity).
  for (std::size_t i = 0; i < ps.size(); ++i) ASSERT_NEAR(ps.r[i][0], lattice.r[i][0], 1e-12);

  // No clustering: the closest pair is at least half the clear-water spacing.
  const Real closest = min_fluid_spacing(ps, p.per);
  EXPECT_GT(closest, 0.6 * kDx);
  std::printf(
      "band %zu, max |e| %.4f -> %.4f in %d iterations, largest move %.3f dx, closest "
      "pair %.3f dx\n",
      rep.band, rep.error_before, rep.error_after, rep.iterations, rep.max_displacement / kDx,
      closest / kDx);
}

TEST(InterfacePacking, RelaxedBlockTakesItsFirstSteps) {
  const CaseSpec spec = test::case_from_yaml(block_case(""));
  Simulation sim(spec);
  for (int k = 0; k < 3; ++k) EXPECT_NO_THROW(sim.step(spec.numerics.dt_max)) << "step " << k + 1;
}

TEST(InterfacePacking, LatticeWithinToleranceIsLeftAsPlaced) {
  // A clear-water tank with a zone of porosity 1 and one whose lattice matches (n = 0.64 tiles
  // a periodic box): nothing to do, bit-identical positions.
  const CaseSpec spec = test::case_from_yaml(R"(
domain: {min: [0, 0], max: [0.2, 0.2], periodic: [true, true]}
numerics: {dx: 0.01}
fluid: [{box: {min: [0, 0], max: [0.2, 0.2]}}]
porous: [{box: {min: [0, 0], max: [0.2, 0.2]}, porosity: 0.64, closure: direct, kp: 1.0e-8, cf: 0}]
time: {end: 1}
)");
  ParticleStore ps = particles_from_case(spec);
  const ParticleStore before = ps;
  const PackingReport rep =
      pack_interface_particles(solver_params_from_case(spec).make_kernel(), ps, params_of(spec));
  EXPECT_EQ(rep.band, 0u) << "a periodic zone has no interface";
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ASSERT_EQ(ps.r[i][0], before.r[i][0]);
    ASSERT_EQ(ps.r[i][1], before.r[i][1]);
  }
}

TEST(InterfacePacking, KeysAreValidated) {
  auto error_of = [](const std::string& packing) {
    try {
      (void)load_case_from_string(block_case(packing), "case.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(
      error_of("  packing: {tolerance: 0}").find("numerics.packing.tolerance: must be in (0, 0.5]"),
      std::string::npos)
      << error_of("  packing: {tolerance: 0}");
  EXPECT_NE(error_of("  packing: {max_iterations: 0}").find("numerics.packing.max_iterations"),
            std::string::npos);
  EXPECT_NE(error_of("  packing: {enable: true}").find("numerics.packing.enable: unknown key"),
            std::string::npos)
      << error_of("  packing: {enable: true}");
}

}  // namespace
}  // namespace porosph
