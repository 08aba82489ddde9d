// Hydrostatic tank (METHOD.md §7): bottom pressure rho g H within 3 %, the water at rest
// (max speed under 1 % of sqrt(g H)) and no particle escaping.
//
// Two schemes are checked. `StillWaterScheme` is the consistent projection with the
// renormalised gradient: the hydrostatic field is then an exact discrete solution and the
// water stays still to the solver tolerance (docs/decisions/0002-consistent-projection.md).
// `DefaultSchemeViscous` uses the default scheme (symmetric gradient); in inviscid water it
// carries a particle noise of a few per cent of sqrt(g H) that viscosity does not damp in the
// test's time, measured and discussed in docs/validation.md; here a viscous liquid (nu = 1e-2)
// checks that its pressure field is hydrostatic.

#include <gtest/gtest.h>

#include <cmath>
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

TEST(Hydrostatic, StillWaterSchemeKeepsWaterAtRest) {
  const CaseSpec spec =
      test::case_from_yaml(tank_case(test::still_water_numerics("0.0025"), "1.0e-6"));
  const StillResult r = run_tank(spec, 1.0);
  EXPECT_NEAR(r.p_bottom, kRho * kG * kH, 0.03 * kRho * kG * kH);
  EXPECT_LT(r.max_speed, 0.01 * std::sqrt(kG * kH));
  EXPECT_EQ(r.fluid_after, r.fluid_before);
}

TEST(Hydrostatic, DefaultSchemeViscous) {
  const CaseSpec spec = test::case_from_yaml(tank_case("{dx: 0.005, dt_max: 2.0e-3}", "1.0e-2"));
  const StillResult r = run_tank(spec, 1.0);
  EXPECT_NEAR(r.p_bottom, kRho * kG * kH, 0.03 * kRho * kG * kH);
  EXPECT_LT(r.max_speed, 0.01 * std::sqrt(kG * kH));
  EXPECT_EQ(r.fluid_after, r.fluid_before);
}

/// The same check with the PPE solved by hypre BoomerAMG + PCG (numerics.ppe.solver: amg_pcg).
TEST(Hydrostatic, DefaultSchemeViscousAmg) {
  const CaseSpec spec = test::case_from_yaml(
      tank_case("{dx: 0.005, dt_max: 2.0e-3, ppe: {solver: amg_pcg}}", "1.0e-2"));
  const StillResult r = run_tank(spec, 1.0);
  EXPECT_NEAR(r.p_bottom, kRho * kG * kH, 0.03 * kRho * kG * kH);
  EXPECT_LT(r.max_speed, 0.01 * std::sqrt(kG * kH));
  EXPECT_EQ(r.fluid_after, r.fluid_before);
}

}  // namespace
}  // namespace porosph
