#pragma once
// Smoothing kernels in 2D. Small value types holding h; the runtime choice is a std::variant
// resolved once per loop with `visit_kernel`, never per pair.
//
// Both kernels have support radius 2h. F(r) := (1/r) dW/dr, so grad_a W_ab = F(r) r_ab.
// W(r, s) and F(r, s) are the same kernel at smoothing length s h (numerics.h_scaling: the
// pair's factor s_ab = (s_a + s_b) / 2, docs/porous.md §11).

#include <variant>

#include "porosph/core/types.hpp"

namespace porosph {

/// Cubic B-spline, Monaghan (1992), 2D normalisation 10 / (7 pi h^2).
struct CubicSpline {
  Real h;
  Real sigma;  ///< 10 / (7 pi h^2)

  explicit CubicSpline(Real h_) : h(h_), sigma(10.0 / (7.0 * kPi * h_ * h_)) {}

  [[nodiscard]] Real support() const { return 2.0 * h; }

  [[nodiscard]] Real W(Real r) const {
    const Real q = r / h;
    if (q < 1.0) return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    if (q < 2.0) {
      const Real t = 2.0 - q;
      return sigma * 0.25 * t * t * t;
    }
    return 0.0;
  }

  /// dW/dr.
  [[nodiscard]] Real dWdr(Real r) const {
    const Real q = r / h;
    if (q < 1.0) return sigma / h * (-3.0 * q + 2.25 * q * q);
    if (q < 2.0) {
      const Real t = 2.0 - q;
      return -0.75 * sigma / h * t * t;
    }
    return 0.0;
  }

  /// (1/r) dW/dr; finite at r = 0 (limit -3 sigma / h^2).
  [[nodiscard]] Real F(Real r) const {
    const Real q = r / h;
    if (q < 1.0) return sigma / (h * h) * (-3.0 + 2.25 * q);
    if (q < 2.0) {
      const Real t = 2.0 - q;
      return -0.75 * sigma / h * t * t / r;
    }
    return 0.0;
  }
  /// The kernel of smoothing length s h: W(r / s) / s^2 (exactly W(r) at s = 1).
  [[nodiscard]] Real W(Real r, Real s) const { return s == 1.0 ? W(r) : W(r / s) / (s * s); }
  /// (1/r) dW/dr of the kernel of smoothing length s h: F(r / s) / s^4 (exactly F(r) at s = 1).
  [[nodiscard]] Real F(Real r, Real s) const {
    return s == 1.0 ? F(r) : F(r / s) / (s * s * s * s);
  }
};

/// Wendland C2 (Wendland 1995), 2D, support 2h, normalisation 7 / (4 pi h^2).
struct WendlandC2 {
  Real h;
  Real alpha;  ///< 7 / (4 pi h^2)

  explicit WendlandC2(Real h_) : h(h_), alpha(7.0 / (4.0 * kPi * h_ * h_)) {}

  [[nodiscard]] Real support() const { return 2.0 * h; }

  [[nodiscard]] Real W(Real r) const {
    const Real q = r / h;
    if (q >= 2.0) return 0.0;
    const Real t = 1.0 - 0.5 * q;
    return alpha * t * t * t * t * (2.0 * q + 1.0);
  }

  [[nodiscard]] Real dWdr(Real r) const {
    const Real q = r / h;
    if (q >= 2.0) return 0.0;
    const Real t = 1.0 - 0.5 * q;
    return alpha / h * (-5.0 * q) * t * t * t;
  }

  [[nodiscard]] Real F(Real r) const {
    const Real q = r / h;
    if (q >= 2.0) return 0.0;
    const Real t = 1.0 - 0.5 * q;
    return alpha / (h * h) * (-5.0) * t * t * t;
  }
  /// The kernel of smoothing length s h: W(r / s) / s^2 (exactly W(r) at s = 1).
  [[nodiscard]] Real W(Real r, Real s) const { return s == 1.0 ? W(r) : W(r / s) / (s * s); }
  /// (1/r) dW/dr of the kernel of smoothing length s h: F(r / s) / s^4 (exactly F(r) at s = 1).
  [[nodiscard]] Real F(Real r, Real s) const {
    return s == 1.0 ? F(r) : F(r / s) / (s * s * s * s);
  }
};

using Kernel = std::variant<CubicSpline, WendlandC2>;

/// Calls f(k) with the concrete kernel type, so hot loops are compiled per kernel.
template <class F>
decltype(auto) visit_kernel(const Kernel& k, F&& f) {
  return std::visit(std::forward<F>(f), k);
}

[[nodiscard]] inline Real kernel_support(const Kernel& k) {
  return std::visit([](const auto& kk) { return kk.support(); }, k);
}

[[nodiscard]] inline Real kernel_h(const Kernel& k) {
  return std::visit([](const auto& kk) { return kk.h; }, k);
}

}  // namespace porosph
