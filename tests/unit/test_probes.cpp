// Tests of app/probes: interpolation of a linear field, section geometry, mean and RMS, and the
// validation of the probes keys of a case file.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../test_support_sim.hpp"
#include "porosph/app/probes.hpp"
#include "porosph/core/error.hpp"
#include "porosph/io/case_loader.hpp"

using namespace porosph;

namespace {

Real linear(const VecD& r) { return 2.0 + 3.0 * r[0] - 5.0 * r[1]; }

/// Fluid particles on a dx lattice of [0, 1]^2 carrying f = 2 + 3x - 5y in U, p and -f in V.
ParticleStore linear_lattice(Real dx, Real rho0) {
  const auto velocity = [](const VecD& r) { return VecD{{linear(r), -linear(r)}}; };
  const auto porosity = [](const VecD& r) { return 0.5 + 0.1 * r[0]; };
  return test::unit_square_lattice(dx, rho0, velocity, linear, porosity);
}

TEST(Probes, LinearCorrectedReproducesALinearField) {
  const Real dx = 0.02;
  const ParticleStore ps = linear_lattice(dx, 1000.0);
  for (const Kernel& k : {Kernel{CubicSpline(1.3 * dx)}, Kernel{WendlandC2(1.3 * dx)}}) {
    const ProbeSampler sampler(ps, k, test::square_domain(), 1000.0);
    for (const Vec2 x : {Vec2{{0.3137, 0.4521}}, Vec2{{0.5, 0.5}}, Vec2{{0.711, 0.2093}},
                         Vec2{{0.123, 0.877}}}) {
      const ProbeSample s = sampler.at(x, ProbeInterpolation::linear_corrected);
      EXPECT_NEAR(s.u, linear(x), 1e-6) << x[0] << ", " << x[1];
      EXPECT_NEAR(s.v, -linear(x), 1e-6);
      EXPECT_NEAR(s.p, linear(x), 1e-6);
      EXPECT_NEAR(s.n, 0.5 + 0.1 * x[0], 1e-6);
    }
  }
}

TEST(Probes, ShepardIsCloseAndConstantExact) {
  const Real dx = 0.02;
  const ParticleStore ps = linear_lattice(dx, 1000.0);
  const ProbeSampler sampler(ps, Kernel{CubicSpline(1.3 * dx)}, test::square_domain(), 1000.0);
  const Vec2 x{{0.3137, 0.4521}};
  const ProbeSample s = sampler.at(x, ProbeInterpolation::shepard);
  // Zeroth-order: off-lattice the error is O(dx |grad f|), not exact.
  EXPECT_NEAR(s.u, linear(x), 5.0 * dx);
}

TEST(Probes, DryPointHasNoValue) {
  const Real dx = 0.02;
  const ParticleStore ps = linear_lattice(dx, 1000.0);
  Periodicity per = test::square_domain();
  per.hi = VecD{{2, 2}};  // the fluid fills [0, 1]^2 of a larger domain
  const ProbeSampler sampler(ps, Kernel{CubicSpline(1.3 * dx)}, per, 1000.0);
  EXPECT_TRUE(std::isnan(sampler.at(Vec2{{1.5, 1.5}}, ProbeInterpolation::linear_corrected).u));
  EXPECT_FALSE(std::isnan(sampler.at(Vec2{{0.5, 0.5}}, ProbeInterpolation::linear_corrected).u));
}

TEST(Probes, SectionPointsSpanTheLine) {
  ProbeSectionSpec s;
  s.x = 2.915;
  s.y_min = 0.01;
  s.y_max = 0.31;
  s.count = 7;
  const auto pts = section_points(s);
  ASSERT_EQ(pts.size(), 7u);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_DOUBLE_EQ(pts[i][0], 2.915);
    EXPECT_NEAR(pts[i][1], 0.01 + 0.05 * static_cast<Real>(i), 1e-12);
  }
}

TEST(Probes, MeanAndRmsOfASyntheticSeries) {
  // Two points; U = 1 + sin-like alternation +-0.5 at y0, constant 2 at y1; V = t.
  const std::vector<Real> ys{0.0, 1.0};
  std::vector<std::vector<Real>> rows;
  for (int k = 0; k <= 10; ++k) {
    const Real t = 0.1 * k;
    rows.push_back({t, 0.0, 1.0 + (k % 2 == 0 ? 0.5 : -0.5), t, 0, 1});
    rows.push_back({t, 1.0, 2.0, t, 0, 1});
  }
  // Window [0.2, 0.5]: k = 2..5 -> U0 = 1.5, 0.5, 1.5, 0.5; V = 0.2..0.5.
  const SectionMean m = section_mean(rows, ys, 0.2, 0.5);
  ASSERT_EQ(m.u_mean.size(), 2u);
  EXPECT_NEAR(m.u_mean[0], 1.0, 1e-12);
  EXPECT_NEAR(m.u_rms[0], 0.5, 1e-12);
  EXPECT_NEAR(m.u_mean[1], 2.0, 1e-12);
  EXPECT_NEAR(m.u_rms[1], 0.0, 1e-12);
  EXPECT_NEAR(m.v_mean[0], 0.35, 1e-12);
  EXPECT_NEAR(m.v_rms[0], std::sqrt(0.0125), 1e-12);
  // A window without samples gives NaN.
  EXPECT_TRUE(std::isnan(section_mean(rows, ys, 5.0, 6.0).u_mean[0]));
}

const std::string kBase = std::string(test::kMinimalCaseYaml) + "output: {interval: 0.05}\n";

TEST(Probes, CaseKeysLoadWithDefaults) {
  const CaseSpec s = load_case_from_string(
      kBase + "probes:\n  points: [{name: a, at: [0.2, 0.2]}]\n"
              "  sections: [{name: s1, x: 0.3, y_min: 0, y_max: 0.5, count: 11}]\n",
      "case.yaml");
  EXPECT_DOUBLE_EQ(s.probes.interval, 0.05);  // output.interval
  ASSERT_EQ(s.probes.points.size(), 1u);
  ASSERT_EQ(s.probes.sections.size(), 1u);
  EXPECT_EQ(s.probes.sections[0].count, 11);
  EXPECT_FALSE(s.probes.averaging.has_value());
  // Round trip through the resolved case.
  const CaseSpec b = load_case_from_string(case_to_yaml(s), "b.yaml");
  EXPECT_EQ(case_to_yaml(b), case_to_yaml(load_case_from_string(case_to_yaml(b), "b.yaml")));
  EXPECT_EQ(b.probes.points[0].name, "a");
  EXPECT_DOUBLE_EQ(b.probes.sections[0].y_max, 0.5);
  EXPECT_DOUBLE_EQ(b.probes.interval, 0.05);
}

TEST(Probes, CaseKeyValidationErrors) {
  const std::vector<test::CaseError> cases{
      {"probes:\n  points:\n    - {name: a, at: [0.1, 0.1]}\n    - {name: a, at: [0.2, 0.2]}\n",
       "case.yaml:9: probes.points[1].name: name 'a' is already used by probes.points[0]"},
      {"probes:\n  sections: [{name: s, x: 0.1, y_min: 0, y_max: 0.5, count: 1}]\n",
       "case.yaml:7: probes.sections[0].count: must be in [2, 100000], got 1"},
      {"probes:\n  sections: [{name: s, x: 0.1, y_min: 0.5, y_max: 0.2, count: 3}]\n",
       "case.yaml:7: probes.sections[0].y_max: must be > y_min (0.5), got 0.2"},
      {"probes:\n  points: [{name: a, at: [1.5, 0.1]}]\n",
       "case.yaml:7: probes.points[0].at: point [1.5, 0.1] is not within domain.min"},
      {"probes:\n  sections: [{name: s, x: 0.1, y_min: 0, y_max: 1.2, count: 3}]\n",
       "case.yaml:7: probes.sections[0]: section end [0.1, 1.2] is not within"},
      {"probes:\n  points: [{name: 'a,b', at: [0.1, 0.1]}]\n",
       "case.yaml:7: probes.points[0].name: 'a,b' may hold only"},
      {"probes:\n  interval: 0\n", "case.yaml:7: probes.interval: must be > 0, got 0"},
      {"probes:\n  averaging: {start: 0.5, end: 0.2}\n",
       "case.yaml:7: probes.averaging.end: must be > probes.averaging.start (0.5), got 0.2"},
      {"probes:\n  pionts: []\n",
       "case.yaml:7: probes.pionts: unknown key; did you mean 'points'?"},
  };
  test::expect_case_errors(kBase, cases);
}

}  // namespace
