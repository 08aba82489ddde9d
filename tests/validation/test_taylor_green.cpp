// Taylor-Green vortex at Re = 100 in a periodic unit square (U = 1, L = 1, nu = 0.01), particle
// shifting on: the kinetic energy decays as exp(-16 pi^2 nu t / L^2); the measured decay rate
// over t in [0, 1] s must be within 5 % of it (METHOD.md §7, shared/validation/analytical).

#include <gtest/gtest.h>

#include <cmath>

#include "../test_support_sim.hpp"
#include "porosph/app/simulation.hpp"

namespace porosph {
namespace {

TEST(TaylorGreen, KineticEnergyDecayRate) {
  const CaseSpec spec = test::case_from_yaml(R"(
name: taylor_green
domain: {min: [0, 0], max: [1, 1], periodic: [true, true]}
physics: {gravity: [0, 0], density: 1000, viscosity: 0.01}
numerics:
  dx: 0.0125
  dt_max: 1.0e-2
  pressure_gradient: difference
  ppe: {operator: shao_lo, source: divergence}
  shifting: {enabled: true}
fluid:
  - box: {min: [0, 0], max: [1, 1]}
    initial_velocity: {type: taylor_green, amplitude: 1.0, wavelength: 1.0}
time: {end: 1.0}
)");
  Simulation sim(spec);
  const Real ke0 = sim.totals().kinetic_energy;
  test::run_until(sim, 1.0);
  const Real rate = -std::log(sim.totals().kinetic_energy / ke0) / sim.time();
  const Real exact = 16.0 * kPi * kPi * 0.01;
  EXPECT_NEAR(rate, exact, 0.05 * exact);
}

}  // namespace
}  // namespace porosph
