// Dam break: a water column a = 0.146 m wide and 2a high collapses in a tank 4a long. The surge
// front z(t) is compared with Koshizuka & Oka (1996) (shared/validation/dambreak) for
// T* = t sqrt(2 g / a) <= 2 at the coarse resolution of the default case (dx = a / 20): every
// point within 15 % (issues 2, 28). Later points are left out: DualSPHysics 5.4 on the 4 m x 3 m
// case (shared/validation/dambreak §7), which the production scheme follows within 1 %
// (`make validate`, docs/validation.md "Dam break"), is itself 14.7 % ahead of the experiment at
// T* = 2.0 and 16.6 % at 2.2; the default case is 16.8 % ahead at T* = 2.32. The front is the
// largest x of the fluid particles that have another fluid particle within 2 dx (isolated
// droplets ignored), plus dx/2, as in tools/porosph_post.

#include <gtest/gtest.h>

#include <cmath>

#include "../test_support_sim.hpp"
#include "porosph/app/simulation.hpp"
#include "porosph/io/case_loader.hpp"

namespace porosph {
namespace {

Real front_position(const ParticleStore& ps, Real dx) {
  Real front = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid || ps.r[i][0] <= front) continue;
    bool connected = false;
    for (std::size_t j = 0; j < ps.size() && !connected; ++j)
      connected = j != i && ps.kind[j] == ParticleKind::fluid && norm(ps.r[i] - ps.r[j]) <= 2 * dx;
    if (connected) front = ps.r[i][0];
  }
  return front + 0.5 * dx;
}

/// The default case as shipped, and with the PPE solved by hypre BoomerAMG + PCG.
class DamBreak : public ::testing::TestWithParam<PpeSolverKind> {};

TEST_P(DamBreak, SurgeFrontAgainstKoshizukaOka) {
  const auto ref = test::read_csv(
      test::shared_path("validation/dambreak/koshizuka_oka_1996_surge_front.csv"));
  ASSERT_GT(ref.size(), 5u);
  CaseSpec spec = load_case(std::string(POROSPH_SOURCE_DIR) + "/cases/dambreak.yaml");
  spec.numerics.ppe.solver = GetParam();
  const Real a = 0.146, g = 9.81, dx = spec.numerics.dx;
  Simulation sim(spec);
  int compared = 0;
  for (const auto& row : ref) {
    const Real T = row[0], Z_ref = row[1];
    if (T > 2.0) continue;
    const Real t = T / std::sqrt(2 * g / a);
    test::run_until(sim, t);
    const Real Z = front_position(sim.particles(), dx) / a;
    EXPECT_NEAR(Z, Z_ref, 0.15 * Z_ref) << "T* = " << T;
    ++compared;
  }
  EXPECT_GE(compared, 6);
}

INSTANTIATE_TEST_SUITE_P(Solvers, DamBreak,
                         ::testing::Values(PpeSolverKind::cg_jacobi, PpeSolverKind::amg_pcg),
                         [](const auto& param_info) {
                           return param_info.param == PpeSolverKind::amg_pcg ? "amg_pcg" : "cg_jacobi";
                         });

}  // namespace
}  // namespace porosph
