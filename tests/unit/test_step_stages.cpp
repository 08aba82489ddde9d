// The step as stages chosen once from the case (solver/stages.hpp, docs/architecture.md): the
// sequence follows the scheme and the options (each stage's phase timer runs or stays at zero),
// the position update is the scheme's (production: r_n + dt u_{n+1}; wu2020: the paper's mean of
// u_n and u_{n+1}, eq. 19), and a case without a damping zone has no drive to carry.

#include <gtest/gtest.h>

#include <string>

#include "../test_support_sim.hpp"
#include "porosph/app/simulation.hpp"

namespace porosph {
namespace {

/// The tiny open tank of test_support_sim.hpp with `numerics` in place of its dx-only map.
std::string tank(const std::string& numerics) {
  return test::replace_once(test::tiny_tank_yaml("{directory: out, interval: 0.01}"),
                            "numerics: {dx: 0.01}", "numerics: " + numerics);
}

double phase(const Simulation& sim, Phase p) { return sim.solver().timers().seconds(p); }

class StepStages : public test::OneThreadTest {};

TEST_F(StepStages, TheSequenceFollowsTheSchemeAndTheOptions) {
  struct Variant {
    std::string numerics;
    bool paper_assembly;  // the wu2020 stage assembles the Shao & Lo system itself
    bool shifting;
  };
  const Variant variants[] = {
      {"{dx: 0.01}", false, true},
      {"{dx: 0.01, shifting: {enabled: false}}", false, false},
      {"{dx: 0.01, scheme: wu2020, shifting: {enabled: true}}", true, true},
      {"{dx: 0.01, scheme: wu2020, shifting: {enabled: false}}", true, false},
  };
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.numerics);
    Simulation sim(test::case_from_yaml(tank(v.numerics)));
    for (int k = 0; k < 3; ++k) sim.step(1.0);
    EXPECT_GT(phase(sim, Phase::predictor), 0.0);
    EXPECT_GT(phase(sim, Phase::density), 0.0);
    EXPECT_GT(phase(sim, Phase::ppe_solve), 0.0);
    EXPECT_GT(phase(sim, Phase::corrector), 0.0);
    EXPECT_GT(phase(sim, Phase::diagnostics), 0.0);
    if (v.paper_assembly) {
      EXPECT_GT(phase(sim, Phase::ppe_assembly), 0.0);
    } else {
      EXPECT_EQ(phase(sim, Phase::ppe_assembly), 0.0);
    }
    if (v.shifting) {
      EXPECT_GT(phase(sim, Phase::shifting), 0.0);
    } else {
      EXPECT_EQ(phase(sim, Phase::shifting), 0.0);
    }
  }
}

/// Without shifting, the step's last move of the particles is the scheme's position update:
/// r = r_n + dt ((1 - w) u_{n+1} + w u_n), to the bit.
void expect_position_update(const std::string& numerics, Real w) {
  Simulation sim(test::case_from_yaml(tank(numerics)));
  sim.step(1.0);  // the water starts at rest: take the second step, where u_n != 0
  const StepStats st = sim.step(1.0);
  const ParticleStore& ps = sim.particles();
  std::size_t fluid = 0, moving = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    ++fluid;
    if (norm(ps.u[i] - ps.u0[i]) > 0) ++moving;
    const VecD expected = ps.r0[i] + st.dt * (w * ps.u0[i] + (1.0 - w) * ps.u[i]);
    EXPECT_EQ(ps.r[i][0], expected[0]) << "particle id " << ps.id[i];
    EXPECT_EQ(ps.r[i][1], expected[1]) << "particle id " << ps.id[i];
  }
  EXPECT_EQ(fluid, 50u);
  EXPECT_GT(moving, 0u);  // the step changed the velocities: the weights are told apart
}

TEST_F(StepStages, ProductionMovesTheParticlesWithTheNewVelocity) {
  expect_position_update("{dx: 0.01, shifting: {enabled: false}}", 0.0);
}

TEST_F(StepStages, Wu2020MovesTheParticlesWithTheMeanVelocity) {
  expect_position_update("{dx: 0.01, scheme: wu2020, shifting: {enabled: false}}", 0.5);
}

TEST_F(StepStages, ATankHasNoDischargeDriveToCarry) {
  Simulation sim(test::case_from_yaml(tank("{dx: 0.01}")));
  sim.solver().set_drive(DischargeDrive{0.5, 0.1});
  EXPECT_EQ(sim.solver().drive().force, 0.0);
  EXPECT_EQ(sim.solver().drive().integral, 0.0);
}

}  // namespace
}  // namespace porosph
