// Hydrostatic tank (METHOD.md §7): bottom pressure rho g H within 3 %, the water at rest
// (max speed under 1 % of sqrt(g H)) and no particle escaping.
//
// The tests run the production scheme (docs/decisions/0010-production-scheme.md): no scheme
// keys, water's viscosity (nu = 1e-6). Gravity enters its pressure equation as the Laplacian of
// its potential and the renormalised gradient balances it exactly, so water at rest stays at
// rest to round-off at either spacing and with either PPE solver.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "../test_support_sim.hpp"
#include "porosph/app/simulation.hpp"

namespace porosph {
namespace {

constexpr Real kH = 0.1, kG = 9.81, kRho = 1000.0;

std::string tank_case(const std::string& numerics, const std::string& nu) {
  return test::water_tank_yaml("hydrostatic", numerics, nu);
}

struct StillResult {
  Real p_bottom;   ///< pressure extrapolated to y = 0 from the lowest fluid row [Pa]
  Real max_speed;  ///< over the second half of the run [m/s]
  std::size_t fluid_before, fluid_after;
};

StillResult run_tank(const CaseSpec& spec, Real t_end) {
  Simulation sim(spec);
  StillResult res{0, 0, sim.particles().count(ParticleKind::fluid), 0};
  test::run_until(sim, t_end, [&](const Simulation& s, const StepStats&) {
    if (s.time() > 0.5 * t_end) res.max_speed = std::max(res.max_speed, s.totals().max_speed);
  });
  const auto& ps = sim.particles();
  Real sum = 0;
  int cnt = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid || ps.r[i][1] > 0.75 * spec.numerics.dx) continue;
    sum += ps.p[i] + kRho * kG * ps.r[i][1];
    ++cnt;
  }
  res.p_bottom = cnt ? sum / cnt : 0.0;
  res.fluid_after = ps.count(ParticleKind::fluid);
  return res;
}

void expect_at_rest(const StillResult& r, const std::string& what) {
  std::printf(
      "%s: p_bottom / (rho g H) = %.6f, max speed %.3e m/s (%.2e sqrt(gH)), fluid %zu -> "
      "%zu\n",
      what.c_str(), r.p_bottom / (kRho * kG * kH), r.max_speed, r.max_speed / std::sqrt(kG * kH),
      r.fluid_before, r.fluid_after);
  EXPECT_NEAR(r.p_bottom, kRho * kG * kH, 0.03 * kRho * kG * kH) << what;
  EXPECT_LT(r.max_speed, 0.01 * std::sqrt(kG * kH)) << what;
  EXPECT_EQ(r.fluid_after, r.fluid_before) << what;
}

// dx = H / 40.
TEST(Hydrostatic, ProductionSchemeKeepsWaterAtRest) {
  const CaseSpec spec = test::case_from_yaml(tank_case("{dx: 0.0025, dt_max: 2.0e-3}", "1.0e-6"));
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  expect_at_rest(run_tank(spec, 1.0), "dx = H/40");
}

// dx = H / 20, the PPE solved by the scheme's default, hypre BoomerAMG + PCG.
TEST(Hydrostatic, ProductionSchemeCoarse) {
  const CaseSpec spec = test::case_from_yaml(tank_case("{dx: 0.005, dt_max: 2.0e-3}", "1.0e-6"));
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  ASSERT_EQ(spec.numerics.ppe.solver, PpeSolverKind::amg_pcg);
  expect_at_rest(run_tank(spec, 1.0), "dx = H/20, amg_pcg");
}

// The same with the Jacobi-preconditioned CG (numerics.ppe.solver: cg_jacobi).
TEST(Hydrostatic, ProductionSchemeCoarseJacobiCg) {
  const CaseSpec spec = test::case_from_yaml(
      tank_case("{dx: 0.005, dt_max: 2.0e-3, ppe: {solver: cg_jacobi}}", "1.0e-6"));
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  expect_at_rest(run_tank(spec, 1.0), "dx = H/20, cg_jacobi");
}

}  // namespace
}  // namespace porosph
