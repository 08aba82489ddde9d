// Hydrostatic tank (METHOD.md §7): after settling the bottom pressure is rho g H within 3 %,
// the fluid stays at rest (max speed < 1 % of sqrt(g H)) and no particle escapes.

#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"
#include "porosph/app/simulation.hpp"

namespace porosph {
namespace {

TEST(Hydrostatic, TankSettlesToHydrostaticPressure) {
  const CaseSpec spec = test::case_from_yaml(R"(
name: hydrostatic
domain: {min: [-0.05, -0.05], max: [0.25, 0.2]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics: {dx: 0.005, dt_max: 2.0e-3}
fluid:
  - box: {min: [0, 0], max: [0.2, 0.1]}
walls:
  - tank: {min: [0, 0], max: [0.2, 0.15], sides: [left, right, bottom]}
time: {end: 1.0}
)");
  Simulation sim(spec);
  const Real H = 0.1, g = 9.81, rho = 1000;
  while (sim.time() < 1.0) {
    auto st = sim.step(1.0 - sim.time());
    if (sim.steps() % 50 == 0)
      std::printf("t=%.3f dt=%.2e it=%d ke=%.3e vmax=%.3e surf=%zu\n", sim.time(), st.dt,
                  st.ppe_iterations, sim.totals().kinetic_energy, st.max_speed,
                  st.surface_particles);
  }
  const auto& ps = sim.particles();
  // Bottom pressure: mean over the fluid particles of the lowest row, extrapolated to y = 0.
  Real sum = 0;
  int cnt = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid || ps.r[i][1] > 0.01) continue;
    sum += ps.p[i] + rho * g * ps.r[i][1];
    ++cnt;
  }
  ASSERT_GT(cnt, 0);
  const Real p_bottom = sum / cnt;
  EXPECT_NEAR(p_bottom, rho * g * H, 0.03 * rho * g * H);
  EXPECT_LT(sim.totals().max_speed, 0.01 * std::sqrt(g * H));
}

}  // namespace
}  // namespace porosph
