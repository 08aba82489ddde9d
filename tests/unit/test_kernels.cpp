// Kernel tests: normalisation and gradient consistency on a lattice and in the continuum, compact
// support, dW/dr against finite differences, F = (1/r) dW/dr, and the closed-form W(0).
// Each test runs for both kernels at h = 1.3 dx and h = 1.5 dx (and h = 3 dx for the lattice).
//
// Lattice sums are a quadrature of the continuous integrals, so their error depends on h / dx:
// at h = 1.3 dx and 1.5 dx it is of order 1e-2, not 1e-3 (an independent evaluation gives
// normalisation 1.0105 and first moment 0.9739 for Wendland C2 at h = 1.3 dx, 1.0034 and 1.0067
// for the cubic spline at h = 1.5 dx), and it drops below 2e-4 for both kernels at h = 3 dx. The
// lattice tests therefore hold to 3e-2 at h <= 1.5 dx and to 1e-3 at h = 3 dx; the continuous
// integral pins the normalisation itself to 1e-6.

#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "porosph/kernels/kernel.hpp"

namespace porosph {
namespace {

constexpr Real kDx = 0.01;  // lattice spacing [m]

struct KernelCase {
  std::string name;
  Kernel kernel;
  Real W0;           // closed-form W(0)
  Real lattice_tol;  // lattice quadrature error allowed at this h / dx
};

void PrintTo(const KernelCase& c, std::ostream* os) { *os << c.name; }

Real lattice_tol(Real ratio) { return ratio >= 3.0 ? 1e-3 : 3e-2; }

Real W(const Kernel& k, Real r) {
  return visit_kernel(k, [r](const auto& kk) { return kk.W(r); });
}
Real dWdr(const Kernel& k, Real r) {
  return visit_kernel(k, [r](const auto& kk) { return kk.dWdr(r); });
}
Real F(const Kernel& k, Real r) {
  return visit_kernel(k, [r](const auto& kk) { return kk.F(r); });
}

KernelCase cubic(Real ratio) {
  const Real h = ratio * kDx;
  return {"CubicSpline_h" + std::to_string(static_cast<int>(ratio * 10)), CubicSpline(h),
          10.0 / (7.0 * kPi * h * h), lattice_tol(ratio)};
}
KernelCase wendland(Real ratio) {
  const Real h = ratio * kDx;
  return {"WendlandC2_h" + std::to_string(static_cast<int>(ratio * 10)), WendlandC2(h),
          7.0 / (4.0 * kPi * h * h), lattice_tol(ratio)};
}

/// Lattice sums around the point xi over the square lattice {(a dx, b dx)}.
struct LatticeSums {
  Real w = 0;    // sum_j W_ij dx^2
  Vec2 grad{};   // sum_j grad_i W_ij dx^2
  Real mxx = 0;  // -sum_j x_ij d/dx W_ij dx^2
  Real myy = 0;  // -sum_j y_ij d/dy W_ij dx^2
};

LatticeSums lattice_sums(const Kernel& k, const Vec2& xi) {
  const int m = static_cast<int>(std::ceil(kernel_support(k) / kDx)) + 2;
  LatticeSums s;
  for (int a = -m; a <= m; ++a) {
    for (int b = -m; b <= m; ++b) {
      const Vec2 rij = xi - Vec2{{a * kDx, b * kDx}};
      const Real r = norm(rij);
      const Vec2 g = F(k, r) * rij;  // grad_i W_ij = F(r) r_ij
      s.w += W(k, r) * kDx * kDx;
      s.grad += g * (kDx * kDx);
      s.mxx -= rij[0] * g[0] * kDx * kDx;
      s.myy -= rij[1] * g[1] * kDx * kDx;
    }
  }
  return s;
}

class KernelTest : public ::testing::TestWithParam<KernelCase> {
 protected:
  const Kernel& k() const { return GetParam().kernel; }
  Real h() const { return kernel_h(k()); }
};

TEST_P(KernelTest, LatticeSumIsOneAtLatticePoint) {
  const LatticeSums s = lattice_sums(k(), Vec2{});
  EXPECT_NEAR(s.w, 1.0, GetParam().lattice_tol);
}

TEST_P(KernelTest, LatticeSumIsOneOffLattice) {
  const LatticeSums s = lattice_sums(k(), Vec2{{0.3 * kDx, 0.7 * kDx}});
  EXPECT_NEAR(s.w, 1.0, GetParam().lattice_tol);
}

TEST_P(KernelTest, ContinuousIntegralIsOne) {
  // integral of W over the plane = int_0^{2h} W(r) 2 pi r dr, composite Simpson on [0, h] and
  // [h, 2h] separately so no panel straddles the cubic spline's knot.
  const int n = 2000;  // panels per piece (even)
  Real sum = 0;
  for (int piece = 0; piece < 2; ++piece) {
    const Real a = piece * h();
    const Real step = h() / n;
    for (int i = 0; i <= n; ++i) {
      const Real r = a + i * step;
      const Real w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
      sum += w * W(k(), r) * 2.0 * kPi * r * step / 3.0;
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-6);
}

TEST_P(KernelTest, LatticeGradientSumVanishes) {
  const LatticeSums s = lattice_sums(k(), Vec2{});
  EXPECT_LT(std::abs(s.grad[0]), 1e-10 / h());
  EXPECT_LT(std::abs(s.grad[1]), 1e-10 / h());
}

TEST_P(KernelTest, LatticeFirstMomentIsIdentity) {
  // -sum_j x_ij (d/dx W_ij) V_j = 1: the gradient of a linear field is reproduced.
  const LatticeSums s = lattice_sums(k(), Vec2{});
  EXPECT_NEAR(s.mxx, 1.0, GetParam().lattice_tol);
  EXPECT_NEAR(s.myy, 1.0, GetParam().lattice_tol);
}

TEST_P(KernelTest, CompactSupport) {
  const Real s = kernel_support(k());
  const Real W0 = GetParam().W0;
  const Real tiny = 1e-300;  // "zero": any nonzero value is far above it
  EXPECT_NEAR(s, 2.0 * h(), 1e-12 * h());
  for (Real r : {s, std::nextafter(s, 10 * s), 1.01 * s, 2.0 * s, 10.0 * s}) {
    EXPECT_NEAR(W(k(), r), 0.0, tiny * W0) << "r = " << r;
    EXPECT_NEAR(dWdr(k(), r), 0.0, tiny * W0 / h()) << "r = " << r;
    EXPECT_NEAR(F(k(), r), 0.0, tiny * W0 / (h() * h())) << "r = " << r;
  }
  for (int i = 1; i < 200; ++i) {
    const Real r = s * i / 200.0;
    EXPECT_GT(W(k(), r), 0.0) << "r = " << r;
    EXPECT_LT(dWdr(k(), r), 0.0) << "r = " << r;
    EXPECT_LT(F(k(), r), 0.0) << "r = " << r;
  }
  EXPECT_GT(W(k(), 0.0), 0.0);
  EXPECT_LT(F(k(), 0.0), 0.0);  // finite at r = 0
  EXPECT_NEAR(dWdr(k(), 0.0), 0.0, tiny * W0 / h());
}

TEST_P(KernelTest, DerivativeMatchesFiniteDifference) {
  const Real e = 1e-5 * h();
  for (int i = 1; i < 100; ++i) {
    const Real r = 2.0 * h() * i / 100.0 + 0.003 * h();  // q in (0, 2), never on q = 1
    const Real fd = (W(k(), r + e) - W(k(), r - e)) / (2.0 * e);
    EXPECT_NEAR(fd, dWdr(k(), r), 1e-6 * std::abs(dWdr(k(), r))) << "q = " << r / h();
  }
}

TEST_P(KernelTest, FTimesRIsDerivative) {
  for (int i = 1; i < 200; ++i) {
    const Real r = 2.0 * h() * i / 200.0;
    EXPECT_NEAR(F(k(), r) * r, dWdr(k(), r), 1e-12 * std::abs(dWdr(k(), r))) << "q = " << r / h();
  }
}

TEST_P(KernelTest, CentralValueMatchesClosedForm) {
  EXPECT_NEAR(W(k(), 0.0), GetParam().W0, 1e-12 * GetParam().W0);
}

// numerics.h_scaling: W(r, s) and F(r, s) are the kernel of smoothing length s h. Against the
// kernel constructed at s h directly, and exactly the unscaled kernel at s = 1 (so clear water,
// n = 1, is bitwise the run without scaling).
TEST_P(KernelTest, ScaledKernelIsTheKernelOfTheScaledSmoothingLength) {
  for (const Real s : {1.0 / std::sqrt(0.5), 2.0, 1.0 / std::sqrt(0.125)}) {
    const Kernel wide = std::holds_alternative<CubicSpline>(k()) ? Kernel{CubicSpline(s * h())}
                                                                 : Kernel{WendlandC2(s * h())};
    for (int i = 0; i <= 300; ++i) {
      const Real r = 2.0 * s * h() * i / 300.0;
      const Real w = visit_kernel(k(), [&](const auto& kk) { return kk.W(r, s); });
      const Real f = visit_kernel(k(), [&](const auto& kk) { return kk.F(r, s); });
      EXPECT_NEAR(w, W(wide, r), 1e-12 * W(wide, 0.0)) << "s = " << s << ", r = " << r;
      EXPECT_NEAR(f, F(wide, r), 1e-12 * std::abs(F(wide, 0.0))) << "s = " << s << ", r = " << r;
    }
  }
  for (int i = 0; i <= 100; ++i) {
    const Real r = 2.0 * h() * i / 100.0;
    visit_kernel(k(), [&](const auto& kk) {
      EXPECT_EQ(kk.W(r, 1.0), kk.W(r));
      EXPECT_EQ(kk.F(r, 1.0), kk.F(r));
    });
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, KernelTest,
                         ::testing::Values(cubic(1.3), cubic(1.5), cubic(3.0), wendland(1.3),
                                           wendland(1.5), wendland(3.0)),
                         [](const auto& param_info) { return param_info.param.name; });

// The default kernel at the default smoothing length (cubic spline, h = 1.3 dx) is normalised
// on the lattice to the 1e-3 of issue 2 (measured 0.99995).
TEST(CubicSpline, DefaultLatticeNormalisation) {
  const LatticeSums s = lattice_sums(Kernel(CubicSpline(1.3 * kDx)), Vec2{});
  EXPECT_NEAR(s.w, 1.0, 1e-3);
}

TEST(CubicSpline, ContinuousAtKnot) {
  const CubicSpline k(1.3 * kDx);
  const Real lo = std::nextafter(k.h, 0.0);
  const Real hi = k.h;  // q = 1 exactly takes the outer branch
  EXPECT_NEAR(k.W(lo), k.W(hi), 1e-12 * k.sigma);
  EXPECT_NEAR(k.dWdr(lo), k.dWdr(hi), 1e-12 * k.sigma / k.h);
  EXPECT_NEAR(k.W(hi), 0.25 * k.sigma, 1e-12 * k.sigma);
  EXPECT_NEAR(k.dWdr(hi), -0.75 * k.sigma / k.h, 1e-12 * k.sigma / k.h);
}

}  // namespace
}  // namespace porosph
