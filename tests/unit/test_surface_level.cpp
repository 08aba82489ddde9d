// SurfaceLevel (solver/surface_level): the water's level eta(x) of the hydrostatic split with
// numerics.ppe.split_level: local. Oracles: a flat lattice (its top row, exactly), the
// derivative of the curve it returns (central differences), a cosine surface (within the
// lattice's staircase), and a particle of spray that must not count. The surface layer's
// profile split_depth / split_weight: its own derivative (central differences), its ends.

#include <gtest/gtest.h>

#include <cmath>

#include "porosph/particles/particle_store.hpp"
#include "porosph/solver/surface_level.hpp"

namespace porosph {
namespace {

constexpr Real kDx = 0.01, kRho0 = 1000.0, kLength = 1.0;

Periodicity periodic_x() {
  Periodicity per;
  per.lo = VecD{{0.0, -1.0}};
  per.hi = VecD{{kLength, 1.0}};
  per.periodic = {true, false};
  return per;
}

/// Water on the dx lattice of [0, L) x [0, surface(x)), every particle at density rho0.
template <class F>
ParticleStore lattice(F surface) {
  ParticleStore ps;
  std::int64_t id = 0;
  for (int i = 0; i < static_cast<int>(kLength / kDx); ++i) {
    const Real x = (i + 0.5) * kDx;
    for (int j = 0; (j + 0.5) * kDx < surface(x); ++j)
      ps.push_back(VecD{{x, (j + 0.5) * kDx}}, VecD{}, kRho0 * kDx * kDx, ParticleKind::fluid, id++);
  }
  for (std::size_t i = 0; i < ps.size(); ++i) ps.rho[i] = kRho0;
  return ps;
}

TEST(SurfaceLevel, FlatWaterIsItsTopRow) {
  const ParticleStore ps = lattice([](Real) { return 0.2; });
  SurfaceLevel level;
  level.update(ps, periodic_x(), kDx, kRho0);
  for (Real x = -0.3; x < 1.3; x += 0.0137) {
    Real slope = 1;
    EXPECT_NEAR(level.at(x, slope), 0.195, 1e-12) << x;
    EXPECT_NEAR(slope, 0.0, 1e-10) << x;
  }
}

TEST(SurfaceLevel, SlopeIsTheDerivativeOfTheLevelAcrossThePeriodicSeam) {
  const ParticleStore ps =
      lattice([](Real x) { return 0.25 + 0.03 * std::cos(2 * M_PI * x) + 0.01 * std::sin(6 * M_PI * x); });
  SurfaceLevel level;
  level.update(ps, periodic_x(), kDx, kRho0);
  constexpr Real e = 1e-6;
  for (Real x = -0.05; x < 1.05; x += 0.0071) {
    Real slope = 0, s1 = 0, s2 = 0;
    (void)level.at(x, slope);
    const Real d = (level.at(x + e, s1) - level.at(x - e, s2)) / (2 * e);
    EXPECT_NEAR(slope, d, 1e-5) << x;
    // Periodic: the same level one period on.
    Real sp = 0;
    EXPECT_NEAR(level.at(x + kLength, sp), level.at(x, s1), 1e-12) << x;
  }
}

TEST(SurfaceLevel, FollowsACosineSurfaceWithinTheStaircase) {
  // The top particle of a lattice column lies up to dx below the surface (dx / 2 on average),
  // and the level is the top centre: it follows the surface less dx / 2 within about dx / 2.
  // Its slope is that of a smoothed staircase, locally off by up to ~0.1, so the slope is
  // checked in its first Fourier mode: -a k sin(k x), with the amplitude loss of the two
  // 1-2-1 passes (0.3 % at this wavelength) and of the staircase.
  const Real a = 0.03, k = 2 * M_PI / kLength;
  auto surface = [&](Real x) { return 0.25 + a * std::cos(k * x); };
  const ParticleStore ps = lattice(surface);
  SurfaceLevel level;
  level.update(ps, periodic_x(), kDx, kRho0);
  constexpr int kSamples = 1000;
  Real cos_mode = 0, sin_mode = 0;
  for (int i = 0; i < kSamples; ++i) {
    const Real x = kLength * (i + 0.5) / kSamples;
    Real slope = 0;
    const Real eta = level.at(x, slope);
    EXPECT_NEAR(eta, surface(x) - 0.5 * kDx, 0.6 * kDx) << x;
    cos_mode += 2.0 / kSamples * eta * std::cos(k * x);
    sin_mode += 2.0 / kSamples * slope * std::sin(k * x);
  }
  EXPECT_NEAR(cos_mode, a, 0.05 * a);
  EXPECT_NEAR(sin_mode, -a * k, 0.05 * a * k);
}

TEST(SurfaceLevel, SprayDoesNotRaiseTheLevel) {
  ParticleStore ps = lattice([](Real) { return 0.2; });
  // A drop 0.1 m above the water: summation density m W(0), 0.27 rho0 at h = 1.3 dx.
  ps.push_back(VecD{{0.5, 0.3}}, VecD{}, kRho0 * kDx * kDx, ParticleKind::fluid, 100000);
  ps.rho.back() = 0.27 * kRho0;
  SurfaceLevel level;
  level.update(ps, periodic_x(), kDx, kRho0);
  Real slope = 0;
  EXPECT_NEAR(level.at(0.5, slope), 0.195, 1e-12);
}

TEST(SurfaceLevel, OpenTankUsesTheWatersExtentAndIsFlatBeyondIt) {
  // Not periodic: bins over the fluid's extent in x, the level held flat past the outer bin
  // centres (a tank wall).
  const ParticleStore ps = lattice([](Real x) { return 0.2 + 0.05 * x; });
  Periodicity per = periodic_x();
  per.periodic = {false, false};
  SurfaceLevel level;
  level.update(ps, per, kDx, kRho0);
  Real s_left = 1, s_right = 1, s_mid = 0;
  const Real left = level.at(-0.2, s_left), right = level.at(1.2, s_right);
  EXPECT_EQ(s_left, 0.0);
  EXPECT_EQ(s_right, 0.0);
  EXPECT_LT(left, right);
  // The level rises by the surface's 0.05 m over the tank (in dx steps: compare the mean).
  EXPECT_NEAR((level.at(0.9, s_mid) - level.at(0.1, s_mid)) / 0.8, 0.05, 0.015);
}

// The surface layer of the split: S(d) = split_depth, s(d) = split_weight = S'(d); p_h = rho0
// |g| S(eta - y) and grad p_h share s, so s must be S's derivative, and the layer must join the
// plain split (S = d, s = 1) and the unsplit water above the level (S = s = 0) with C1 ends.
TEST(SplitLayer, WeightIsTheDerivativeOfTheDepthAndTheEndsAreC1) {
  constexpr Real kLayer = 0.06, kStep = 1e-6;
  for (Real d = -0.02; d <= 0.1; d += 0.0017) {
    const Real numeric =
        (split_depth(d + kStep, kLayer) - split_depth(d - kStep, kLayer)) / (2 * kStep);
    EXPECT_NEAR(split_weight(d, kLayer), numeric, 1e-6) << "d = " << d;
  }
  EXPECT_EQ(split_depth(-0.01, kLayer), 0.0);
  EXPECT_EQ(split_weight(-0.01, kLayer), 0.0);
  EXPECT_NEAR(split_depth(1e-9, kLayer), 0.0, 1e-15);
  EXPECT_NEAR(split_weight(1e-9, kLayer), 0.0, 1e-6);
  EXPECT_NEAR(split_depth(kLayer - 1e-12, kLayer), kLayer, 1e-10);
  EXPECT_NEAR(split_weight(kLayer - 1e-12, kLayer), 1.0, 1e-9);
  EXPECT_EQ(split_depth(0.2, kLayer), 0.2);
  EXPECT_EQ(split_weight(0.2, kLayer), 1.0);
  // Without a layer: the plain split everywhere.
  EXPECT_EQ(split_depth(-0.01, 0.0), -0.01);
  EXPECT_EQ(split_weight(0.01, 0.0), 1.0);
  // p' = p - p_h of hydrostatic water, rho0 |g| (d - S(d)), peaks at d = layer / 3 at 4/27 of
  // the layer's depth: the pressure left to the unknown within the layer.
  EXPECT_NEAR(kLayer / 3 - split_depth(kLayer / 3, kLayer), 4.0 / 27.0 * kLayer, 1e-12);
}

}  // namespace
}  // namespace porosph
