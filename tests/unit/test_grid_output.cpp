// Tests of app/grid_output (case key output.grid): interpolation of a linear field onto the
// grid, finite-difference vorticity, the running mean and its resume state, the .vti and CSV
// files, and the validation of the output.grid keys.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "../test_support_sim.hpp"
#include "porosph/app/grid_output.hpp"
#include "porosph/core/error.hpp"
#include "porosph/io/case_loader.hpp"

using namespace porosph;
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Real linear(const VecD& r) { return 2.0 + 3.0 * r[0] - 5.0 * r[1]; }
Real linear_v(const VecD& r) { return -1.0 + 4.0 * r[0] + 0.5 * r[1]; }

/// Fluid particles on a dx lattice of [0, 1]^2 with U = 2 + 3x - 5y, V = -1 + 4x + 0.5y,
/// p = U, n = 0.5 + 0.1 x; the exact vorticity is dV/dx - dU/dy = 4 + 5 = 9.
ParticleStore linear_lattice(Real dx, Real rho0, Real scale = 1.0) {
  const auto velocity = [&](const VecD& r) {
    return VecD{{scale * linear(r), scale * linear_v(r)}};
  };
  const auto porosity = [](const VecD& r) { return 0.5 + 0.1 * r[0]; };
  return test::unit_square_lattice(dx, rho0, velocity, linear, porosity);
}

GridSpec interior_grid() {
  GridSpec g;
  g.lo = Vec2{{0.1037, 0.0921}};  // off the particle lattice
  g.hi = Vec2{{0.9, 0.9}};
  g.spacing = 0.0333;
  g.nx = static_cast<int>(std::floor((g.hi[0] - g.lo[0]) / g.spacing + 1e-9)) + 1;
  g.ny = static_cast<int>(std::floor((g.hi[1] - g.lo[1]) / g.spacing + 1e-9)) + 1;
  return g;
}

TEST(GridOutput, InterpolationReproducesALinearField) {
  const Real dx = 0.02;
  const ParticleStore ps = linear_lattice(dx, 1000.0);
  const GridSpec g = interior_grid();
  for (const Kernel& k : {Kernel{CubicSpline(1.3 * dx)}, Kernel{WendlandC2(1.3 * dx)}}) {
    const ProbeSampler sampler(ps, k, test::square_domain(), 1000.0);
    const GridFields f = sample_grid(g, sampler);
    ASSERT_EQ(f.u.size(), static_cast<std::size_t>(g.nx * g.ny));
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t q = static_cast<std::size_t>(i + g.nx * j);
        const Vec2 x = grid_node(g, i, j);
        ASSERT_NEAR(f.u[q], linear(x), 1e-6) << x[0] << ", " << x[1];
        ASSERT_NEAR(f.v[q], linear_v(x), 1e-6);
        ASSERT_NEAR(f.p[q], linear(x), 1e-6);
        ASSERT_NEAR(f.n[q], 0.5 + 0.1 * x[0], 1e-6);
        // Central (interior) and one-sided (edge) differences are exact for a linear field.
        ASSERT_NEAR(f.vorticity[q], 9.0, 1e-5) << i << ", " << j;
      }
    }
  }
}

TEST(GridOutput, DryNodesAreNaNAndVorticityGoesOneSided) {
  const Real dx = 0.02;
  const ParticleStore ps = linear_lattice(dx, 1000.0);
  const ProbeSampler sampler(ps, Kernel{CubicSpline(1.3 * dx)}, test::square_domain(2.0), 1000.0);
  GridSpec g;  // nodes 0.1 ... 1.9: the upper part is above the fluid
  g.lo = Vec2{{0.1, 0.1}};
  g.hi = Vec2{{1.9, 1.9}};
  g.spacing = 0.1;
  g.nx = g.ny = 19;
  const GridFields f = sample_grid(g, sampler);
  EXPECT_TRUE(std::isnan(f.u[static_cast<std::size_t>(15 + 19 * 15)]));
  EXPECT_TRUE(std::isnan(f.vorticity[static_cast<std::size_t>(15 + 19 * 15)]));
  EXPECT_NEAR(f.u[static_cast<std::size_t>(4 + 19 * 4)], linear(grid_node(g, 4, 4)), 1e-6);
}

TEST(GridOutput, FiniteDifferenceVorticityRules) {
  // 3 x 3 grid, h = 0.5, U = y^2 (dU/dy = 2y), V = x^2: central differences are exact for
  // quadratics, one-sided ones are first order.
  const int nx = 3, ny = 3;
  const Real h = 0.5;
  std::vector<double> u(9), v(9);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      u[static_cast<std::size_t>(i + nx * j)] = (j * h) * (j * h);
      v[static_cast<std::size_t>(i + nx * j)] = (i * h) * (i * h);
    }
  std::vector<double> w = grid_vorticity(u, v, nx, ny, h);
  EXPECT_NEAR(w[4], 2 * 0.5 - 2 * 0.5, 1e-12);  // centre: 2x - 2y at (0.5, 0.5)
  // Corner (0, 0): forward differences (0.25 - 0) / 0.5 = 0.5 each.
  EXPECT_NEAR(w[0], 0.5 - 0.5, 1e-12);
  // Node (1, 1) with its left neighbour dry: dV/dx forward = (1 - 0.25) / 0.5 = 1.5.
  v[3] = kNaN;
  w = grid_vorticity(u, v, nx, ny, h);
  EXPECT_NEAR(w[4], 1.5 - 1.0, 1e-12);
  // A node with no neighbour along x has no vorticity; a dry node neither.
  std::vector<double> u1{1.0, kNaN}, v1{2.0, kNaN};
  const auto w1 = grid_vorticity(u1, v1, 1, 2, h);
  EXPECT_TRUE(std::isnan(w1[0]));
  EXPECT_TRUE(std::isnan(w1[1]));
}

TEST(GridOutput, MeanIsWelfordOverWetSamples) {
  GridMean m(2);
  GridFields a{{1.0, kNaN}, {2.0, kNaN}, {10.0, kNaN}, {1, 1}, {0, 0}};
  GridFields b{{3.0, 5.0}, {6.0, 1.0}, {20.0, 7.0}, {1, 1}, {0, 0}};
  m.add(a);
  m.add(b);
  EXPECT_EQ(m.samples, 2u);
  EXPECT_DOUBLE_EQ(m.count[0], 2);
  EXPECT_DOUBLE_EQ(m.count[1], 1);
  EXPECT_NEAR(m.mean_u[0], 2.0, 1e-12);
  EXPECT_NEAR(m.m2_u[0] / 2, 1.0, 1e-12);  // variance of {1, 3}
  EXPECT_NEAR(m.mean_v[0], 4.0, 1e-12);
  EXPECT_NEAR(m.m2_v[0] / 2, 4.0, 1e-12);
  EXPECT_NEAR(m.mean_p[0], 15.0, 1e-12);
  EXPECT_NEAR(m.mean_u[1], 5.0, 1e-12);
}

/// The rows of grid/mean.csv as numbers.
std::vector<std::vector<double>> read_rows(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      row.push_back(cell.find("nan") != std::string::npos ? kNaN : std::stod(cell));
    }
    rows.push_back(row);
  }
  return rows;
}

TEST(GridOutput, RecorderWritesSnapshotsMeanAndResumes) {
  const fs::path dir =
      test::fresh_directory(fs::path(POROSPH_BINARY_DIR) / "test_grid_output_recorder");
  const Real dx = 0.05;
  const ParticleStore ps1 = linear_lattice(dx, 1000.0, 1.0);
  const ParticleStore ps3 = linear_lattice(dx, 1000.0, 3.0);
  const Kernel k{CubicSpline(1.3 * dx)};
  const Periodicity box = test::square_domain();
  GridSpec g;
  g.lo = Vec2{{0.2, 0.2}};
  g.hi = Vec2{{0.8, 0.7}};
  g.spacing = 0.1;
  g.nx = 7;
  g.ny = 6;
  const AveragingSpec window{0.5, 2.0};
  {
    GridRecorder rec(dir, g, window, false, 0.0);
    rec.snapshot(0.0, ProbeSampler(ps1, k, box, 1000.0));
    rec.accumulate(0.0, ProbeSampler(ps1, k, box, 1000.0));  // outside the window
    rec.accumulate(1.0, ProbeSampler(ps1, k, box, 1000.0));
    rec.snapshot(1.0, ProbeSampler(ps1, k, box, 1000.0));
    rec.save_state(1.0);
    // Samples after the checkpoint that a resume must forget.
    rec.accumulate(1.5, ProbeSampler(ps3, k, box, 1000.0));
    rec.snapshot(1.5, ProbeSampler(ps3, k, box, 1000.0));
  }
  EXPECT_TRUE(fs::exists(dir / "grid/grid_000002.vti"));
  {
    GridRecorder rec(dir, g, window, true, 1.0);
    rec.accumulate(1.5, ProbeSampler(ps3, k, box, 1000.0));
    rec.snapshot(1.5, ProbeSampler(ps3, k, box, 1000.0));
    rec.accumulate(2.5, ProbeSampler(ps3, k, box, 1000.0));  // outside the window
    rec.finish(2.5);
  }
  const std::string pvd = test::read_file(dir / "grid.pvd");
  EXPECT_NE(pvd.find("file=\"grid/grid_000002.vti\""), std::string::npos) << pvd;
  EXPECT_EQ(pvd.find("grid_000003"), std::string::npos) << pvd;
  const std::string vti = test::read_file(dir / "grid/grid_000002.vti");
  EXPECT_NE(vti.find("<ImageData WholeExtent=\"0 6 0 5 0 0\" Origin=\"0.20000000000000001 "
                     "0.20000000000000001 0\" Spacing=\"0.10000000000000001 "
                     "0.10000000000000001 1\">"),
            std::string::npos)
      << vti.substr(0, 400);
  for (const char* name : {"velocity", "\"U\"", "\"V\"", "vorticity", "pressure", "porosity"}) {
    EXPECT_NE(vti.find(name), std::string::npos) << name;
  }
  // The mean of the samples at t = 1 (scale 1) and t = 1.5 (scale 3): U = 2 f, RMS = |f|.
  const auto rows = read_rows(dir / "grid/mean.csv");
  ASSERT_EQ(rows.size(), 42u);
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), 9u);
    const VecD x{{r[0], r[1]}};
    EXPECT_NEAR(r[2], 2 * linear(x), 1e-6) << x[0] << ", " << x[1];
    EXPECT_NEAR(r[3], 2 * linear_v(x), 1e-6);
    EXPECT_NEAR(r[4], 18.0, 1e-5);  // vorticity of the mean
    EXPECT_NEAR(r[5], std::abs(linear(x)), 1e-6);
    EXPECT_NEAR(r[6], std::abs(linear_v(x)), 1e-6);
    EXPECT_NEAR(r[7], linear(x), 1e-6);
    EXPECT_DOUBLE_EQ(r[8], 1.0);
  }
  EXPECT_TRUE(fs::exists(dir / "grid/mean.vti"));
}

const std::string kBase = test::kMinimalCaseYaml;

TEST(GridOutput, CaseKeysLoadAndRoundTrip) {
  const CaseSpec s = load_case_from_string(
      kBase + "output:\n  grid: {min: [0.05, 0.0], max: [0.95, 0.5], spacing: 0.02}\n",
      "case.yaml");
  ASSERT_TRUE(s.output.grid.has_value());
  EXPECT_EQ(s.output.grid->nx, 46);  // 0.05 ... 0.95
  EXPECT_EQ(s.output.grid->ny, 26);  // 0 ... 0.5
  const CaseSpec b = load_case_from_string(case_to_yaml(s), "b.yaml");
  ASSERT_TRUE(b.output.grid.has_value());
  EXPECT_DOUBLE_EQ(b.output.grid->spacing, 0.02);
  EXPECT_EQ(b.output.grid->nx, 46);
  EXPECT_EQ(case_to_yaml(b), case_to_yaml(load_case_from_string(case_to_yaml(b), "b.yaml")));
  EXPECT_FALSE(load_case_from_string(kBase, "c.yaml").output.grid.has_value());
}

TEST(GridOutput, CaseKeyValidationErrors) {
  const std::vector<test::CaseError> cases{
      {"output:\n  grid: {min: [0, 0], max: [1, 1], spacing: 0}\n",
       "case.yaml:6: output.grid.spacing: must be > 0, got 0"},
      {"output:\n  grid:\n    min: [0.5, 0]\n    max: [0.2, 1]\n    spacing: 0.1\n",
       "case.yaml:8: output.grid.max: must be > output.grid.min on each axis"},
      {"output:\n  grid: {min: [0, 0], max: [1, 0.5], spacing: 0.6}\n",
       "case.yaml:6: output.grid.spacing: gives 2 x 1 nodes"},
      {"output:\n  grid: {min: [0, 0], max: [1, 1], spacing: 1.0e-4}\n",
       "case.yaml:6: output.grid.spacing: gives 10001 x 10001 nodes, more than 4e+06"},
      {"output:\n  grid: {min: [0, 0], max: [1.5, 1], spacing: 0.1}\n",
       "case.yaml:6: output.grid: grid corner [1.5, 1] is not within domain.min"},
      {"output:\n  grid: {min: [0, 0], max: [1, 1], spacnig: 0.1}\n",
       "case.yaml:6: output.grid.spacnig: unknown key; did you mean 'spacing'?"},
      {"output:\n  grid: {min: [0, 0], max: [1, 1]}\n",
       "case.yaml:6: output.grid.spacing: required key is missing"},
  };
  test::expect_case_errors(kBase, cases);
}

}  // namespace
