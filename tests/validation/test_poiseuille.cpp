// Body-force Poiseuille flow between no-slip plates, periodic in x, with the parameters of
// Morris, Fox & Zhu (1997): L = 1 mm, nu = 1e-6 m^2/s, F = 1e-4 m/s^2. The velocity profile is
// compared with the series solution tabulated in shared/validation/analytical (nondimensional
// u / (F L^2 / nu) against y / L at t* = nu t / L^2) at two transient times and at steady state:
// relative L2 error under 3 %. These are water's viscosity and a channel of 1 mm: the centre
// velocity F L^2 / (8 nu) = 1.25e-5 m/s, Re = 0.0125, 1 s to t* = 1.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "../test_support_sim.hpp"
#include "porosph/app/simulation.hpp"

namespace porosph {
namespace {

constexpr Real kL = 1.0e-3, kNu = 1.0e-6, kF = 1.0e-4;

/// Linear interpolation of column `col` of the table at y/L.
Real table_at(const std::vector<std::vector<double>>& t, std::size_t col, Real y) {
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (y <= t[k][0]) {
      const Real w = (y - t[k - 1][0]) / (t[k][0] - t[k - 1][0]);
      return (1 - w) * t[k - 1][col] + w * t[k][col];
    }
  }
  return t.back()[col];
}

/// The channel with the numerics map `numerics` (YAML flow text).
CaseSpec poiseuille_case(const std::string& numerics) {
  return test::case_from_yaml(R"(
name: poiseuille
domain: {min: [0, -0.0002], max: [0.001, 0.0012], periodic: [true, false]}
physics: {gravity: [1.0e-4, 0], density: 1000, viscosity: 1.0e-6}
numerics: )" + numerics + R"(
fluid:
  - box: {min: [0, 0], max: [0.001, 0.001]}
walls:
  - box: {min: [0, -0.00015], max: [0.001, 0]}
  - box: {min: [0, 0.001], max: [0.001, 0.00115]}
time: {end: 1.0}
)");
}

/// Runs `spec` through the transient and to steady state and expects the relative L2 error of
/// the profile under 3 % at each check time.
void expect_series_profile(const CaseSpec& spec, const std::string& what) {
  const auto table =
      test::read_csv(test::shared_path("validation/analytical/poiseuille_transient_nondim.csv"));
  ASSERT_GT(table.size(), 10u) << "reference table missing";
  // Columns of the table: y/L, then t* = 0.0025 0.005 0.01 0.02 0.05 0.1 0.2 1.
  const std::vector<std::pair<Real, std::size_t>> checks{{0.1, 6}, {0.2, 7}, {1.0, 8}};
  Simulation sim(spec);
  const Real u_scale = kF * kL * kL / kNu;
  for (const auto& [t_star, col] : checks) {
    const Real t = t_star * kL * kL / kNu;
    test::run_until(sim, t);
    const auto& ps = sim.particles();
    Real err2 = 0, ref2 = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (ps.kind[i] != ParticleKind::fluid) continue;
      const Real u_ref = u_scale * table_at(table, col, ps.r[i][1] / kL);
      err2 += std::pow(ps.u[i][0] - u_ref, 2) + std::pow(ps.u[i][1], 2);
      ref2 += u_ref * u_ref;
    }
    std::printf("%s: t* = %.1f, relative L2 error %.4f\n", what.c_str(), t_star,
                std::sqrt(err2 / ref2));
    EXPECT_LT(std::sqrt(err2 / ref2), 0.03) << what << ", t* = " << t_star;
  }
}

// The production scheme, no scheme keys (its default solver, amg_pcg).
TEST(Poiseuille, ProductionSchemeProfileMatchesSeriesSolution) {
  const CaseSpec spec = poiseuille_case("{dx: 5.0e-5, dt_max: 1.0e-2}");
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::production);
  expect_series_profile(spec, "production");
}

// The paper's scheme (numerics.scheme: wu2020: Shao & Lo Laplacian, density-invariant source,
// symmetric gradient, the projection at r*) with either PPE solver.
class PaperScheme : public ::testing::TestWithParam<std::string> {};

TEST_P(PaperScheme, PoiseuilleProfileMatchesSeriesSolution) {
  const CaseSpec spec = poiseuille_case(
      "{dx: 5.0e-5, dt_max: 1.0e-2, scheme: wu2020, ppe: {solver: " + GetParam() + "}}");
  ASSERT_EQ(spec.numerics.scheme, SchemeKind::wu2020);
  expect_series_profile(spec, "wu2020_" + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Solvers, PaperScheme, ::testing::Values("cg_jacobi", "amg_pcg"),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace porosph
