// The reference porosity of a kernel sum (physics/porosity_reference.hpp, docs/porous.md §12).
//
// 1. The tables against a brute-force integral of n(x) with the kernel, at points across a
//    block's faces and corners, with and without numerics.h_scaling.
// 2. What the reference is for: the summation density of particles laid at the field's number
//    density n(x) / dx^2 (columns spaced so that each holds the volume of one dx column, rows dx
//    apart) across the faces of a porous slab, n = 0.5. Against n(x) rho0 it is off by 23 %
//    just inside the faces; against n_ref rho0 within 1 %.

#include <gtest/gtest.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "porosph/kernels/kernel.hpp"
#include "porosph/physics/porosity_reference.hpp"
#include "porosph/physics/porous.hpp"

namespace porosph {
namespace {

PorousZone box_zone(Real n, Vec2 lo, Vec2 hi) {
  PorousZone z = porous_zone_wu2020(n, 0.15);
  z.outline.vertices = {lo, Vec2{hi[0], lo[1]}, hi, Vec2{lo[0], hi[1]}};
  return z;
}

/// integral n(x + y) W(|y|; s h) dy / integral W(|y|; s_x h) dy on a grid of spacing h / 40.
Real brute_force(const std::vector<PorousZone>& zones, const PorosityFieldParams& fp,
                 const CubicSpline& k, const Vec2& x, bool h_scaled, Real n_min) {
  const Real s_max = h_scaled ? 1.0 / std::sqrt(n_min) : 1.0;
  const Real reach = k.support() * s_max, e = k.h / 40.0;
  const int m = static_cast<int>(std::ceil(reach / e));
  const Real n_x = porosity_at(zones, x, fp).n;
  const Real s_x = h_scaled ? 1.0 / std::sqrt(n_x) : 1.0;
  Real num = 0, den = 0;
  for (int b = -m; b <= m; ++b)
    for (int a = -m; a <= m; ++a) {
      const Real r = e * std::hypot(a, b);
      const Real n_y = porosity_at(zones, Vec2{x[0] + a * e, x[1] + b * e}, fp).n;
      const Real s = h_scaled ? 0.5 * (s_x + 1.0 / std::sqrt(n_y)) : 1.0;
      num += n_y * k.W(r, s);
      den += k.W(r, s_x);
    }
  return num / den;
}

void check_against_brute_force(bool h_scaled) {
  const Real dx = 0.1, n_w = 0.25;
  const std::vector<PorousZone> zones{box_zone(n_w, Vec2{30.0, -0.3}, Vec2{31.2, 1.2})};
  const PorosityFieldParams fp{dx, Vec2{0, -0.3}, Vec2{60, 3.6}, {true, false}, nullptr};
  const CubicSpline k(1.3 * dx);
  const KernelPorosity ref(zones, fp, Kernel{k}, dx, h_scaled);
  Real worst = 0, largest_ratio = 0;
  // Across the upstream face at mid-height, the top face, and the upstream top corner.
  std::vector<Vec2> pts;
  for (Real t = -0.6; t <= 0.6 + 1e-9; t += 0.05) {
    pts.push_back(Vec2{30.0 + t, 0.6});
    pts.push_back(Vec2{30.6, 1.2 + t});
    pts.push_back(Vec2{30.0 + t, 1.2 - t});
  }
  for (const Vec2& x : pts) {
    const Real n = porosity_at(zones, x, fp).n;
    const Real want = brute_force(zones, fp, k, x, h_scaled, n_w);
    const Real got = ref.at(x, n);
    worst = std::max(worst, std::abs(got - want));
    largest_ratio = std::max(largest_ratio, want / n);
  }
  fmt::print("kernel reference (h_scaled {}): {} points, largest |table - integral| {:.2e}, "
             "largest n_ref / n {:.3f}\n",
             h_scaled, pts.size(), worst, largest_ratio);
  // Bilinear interpolation on a dx / 8 grid (the layer's edges on nodes) and quadrature at
  // h / 8 against h / 40: measured 3.5e-4 (unscaled) and 2.9e-4 (scaled).
  EXPECT_LT(worst, 1e-3);
  // The mismatch it removes is large here: n_ref / n = 1.44 just inside the face (unscaled).
  EXPECT_GT(largest_ratio, 1.2);
  // Clear water far away, the block's core, and a point outside every table.
  EXPECT_DOUBLE_EQ(ref.at(Vec2{20.0, 1.0}, 1.0), 1.0);
  // (With h_scaling the widest pair, 2h n_w^-1/2 = 0.52 m, reaches the layer from the centre.)
  EXPECT_NEAR(ref.at(Vec2{30.6, 0.3}, n_w), n_w, h_scaled ? 1e-5 : 1e-12);
  EXPECT_DOUBLE_EQ(ref.at(Vec2{45.0, 3.0}, 1.0), 1.0);
}

TEST(KernelPorosity, TablesMatchTheKernelIntegralOfTheField) { check_against_brute_force(false); }

TEST(KernelPorosity, TablesMatchTheKernelIntegralWithScaledSmoothingLength) {
  check_against_brute_force(true);
}

TEST(KernelPorosity, PorositySampleCarriesTheReference) {
  const Real dx = 0.1;
  const std::vector<PorousZone> zones{box_zone(0.5, Vec2{2.0, -0.3}, Vec2{3.2, 1.2})};
  PorosityFieldParams fp{dx, Vec2{0, -0.3}, Vec2{6, 3.6}, {true, false}, nullptr};
  const Vec2 x{2.1, 0.6};  // just inside the upstream face
  const PorositySample point = porosity_at(zones, x, fp);
  EXPECT_DOUBLE_EQ(point.n_ref, point.n);
  fp.kernel_reference =
      std::make_shared<const KernelPorosity>(zones, fp, Kernel{CubicSpline(1.3 * dx)}, dx, false);
  const PorositySample kernel = porosity_at(zones, x, fp);
  EXPECT_DOUBLE_EQ(kernel.n, point.n);
  EXPECT_NEAR(kernel.n_ref, fp.kernel_reference->at(x, point.n), 1e-15);
  EXPECT_GT(kernel.n_ref, 1.1 * kernel.n);
}

// A block drawn in two pieces across the periodic boundary of a 6 m channel ([5.4, 6] and
// [0, 0.6] m) has the same reference as the block drawn whole in the middle ([2.4, 3.6] m), at
// the same place relative to it: the tables follow a zone's image across the boundary.
TEST(KernelPorosity, FollowsAZoneAcrossThePeriodicBoundary) {
  const Real dx = 0.1;
  const PorosityFieldParams fp{dx, Vec2{0, -0.3}, Vec2{6, 3.6}, {true, false}, nullptr};
  const CubicSpline k(1.3 * dx);
  const std::vector<PorousZone> split{box_zone(0.5, Vec2{5.4, -0.3}, Vec2{6.0, 1.2}),
                                      box_zone(0.5, Vec2{0.0, -0.3}, Vec2{0.6, 1.2})};
  const std::vector<PorousZone> whole{box_zone(0.5, Vec2{2.4, -0.3}, Vec2{3.6, 1.2})};
  const KernelPorosity ref_split(split, fp, Kernel{k}, dx, false);
  const KernelPorosity ref_whole(whole, fp, Kernel{k}, dx, false);
  Real worst = 0, largest_ratio = 0;
  for (Real u = -0.9; u <= 0.9 + 1e-9; u += 0.05)      // along x, relative to the block's centre
    for (Real y : {0.3, 1.1, 1.2, 1.3}) {
      const Vec2 a{u < 0 ? 6.0 + u : u, y}, b{3.0 + u, y};
      const Real ra = ref_split.at(a, porosity_at(split, a, fp).n);
      const Real nb = porosity_at(whole, b, fp).n;
      const Real rb = ref_whole.at(b, nb);
      worst = std::max(worst, std::abs(ra - rb));
      largest_ratio = std::max(largest_ratio, rb / nb);
    }
  fmt::print("split block against whole block: largest |n_ref difference| {:.2e}, largest n_ref / "
             "n {:.3f}\n", worst, largest_ratio);
  EXPECT_GT(largest_ratio, 1.1);
  // The tables' nodes are dx / 8 apart in both; the two grids are offset, so the bilinear
  // interpolation differs by up to its own error (below 1e-3, the test above).
  EXPECT_LT(worst, 1e-3);
}

TEST(KernelPorosity, IsTheKernelSumOfParticlesAtTheFieldsNumberDensity) {
  const Real dx = 0.02, L = 2.0, Ly = 0.5, n_w = 0.5;
  const std::vector<PorousZone> zones{box_zone(n_w, Vec2{0.8, 0.0}, Vec2{1.2, Ly})};
  const PorosityFieldParams fp{dx, Vec2{0, 0}, Vec2{L, Ly}, {true, true}, nullptr};
  const CubicSpline k(2.0 * dx);
  const KernelPorosity ref(zones, fp, Kernel{k}, dx, false);
  // Columns at N(x_c) = c + 1/2, N(x) = integral_0^x n / dx: each holds one dx column of water.
  std::vector<Real> cols;
  {
    const int steps = 200000;
    const Real e = L / steps;
    Real N = 0;
    int next = 0;
    for (int s = 0; s < steps; ++s) {
      const Real x = (s + 0.5) * e;
      const Real dN = porosity_at(zones, Vec2{x, 0.25}, fp).n * e / dx;
      while (N + dN >= next + 0.5) {
        cols.push_back(x - 0.5 * e + (next + 0.5 - N) / dN * e);
        ++next;
      }
      N += dN;
    }
  }
  const int rows = static_cast<int>(std::lround(Ly / dx));
  const Real m = dx * dx;  // mass / rho0
  Real worst_point = 0, worst_kernel = 0;
  for (const Real xc : cols) {  // the particles of one row
    const Vec2 xi{xc, 0.5 * dx};
    Real sum = 0;
    for (const Real xj : cols)
      for (int r = 0; r < rows; ++r) {
        Real ddx = xj - xi[0], ddy = (r + 0.5) * dx - xi[1];
        ddx -= L * std::round(ddx / L);
        ddy -= Ly * std::round(ddy / Ly);
        sum += m * k.W(std::hypot(ddx, ddy));
      }
    const Real n = porosity_at(zones, xi, fp).n;
    worst_point = std::max(worst_point, std::abs(sum / n - 1));
    worst_kernel = std::max(worst_kernel, std::abs(sum / ref.at(xi, n) - 1));
  }
  fmt::print("slab n = {} at h = 2 dx, {} columns: largest |rho*/(n rho0) - 1| {:.3f}, "
             "|rho*/(n_ref rho0) - 1| {:.4f}\n",
             n_w, cols.size(), worst_point, worst_kernel);
  EXPECT_GT(worst_point, 0.2);
  EXPECT_LT(worst_kernel, 0.01);
}

}  // namespace
}  // namespace porosph
