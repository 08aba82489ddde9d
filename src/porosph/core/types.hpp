#pragma once
// Basic numeric types shared by every module.
//
// Everything the pressure solve touches is double precision (STYLE.md). The dimension is a
// template parameter of Vec so that 3D is an instantiation; the solver is written for kDim = 2.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace porosph {

using Real = double;
using Index = std::int64_t;

/// Spatial dimension the solver is built for.
inline constexpr int kDim = 2;

/// A small fixed-size vector in D dimensions.
template <int D>
struct Vec {
  std::array<Real, D> c{};

  constexpr Real& operator[](int i) { return c[static_cast<std::size_t>(i)]; }
  constexpr Real operator[](int i) const { return c[static_cast<std::size_t>(i)]; }

  constexpr Vec& operator+=(const Vec& o) {
    for (int i = 0; i < D; ++i) (*this)[i] += o[i];
    return *this;
  }
  constexpr Vec& operator-=(const Vec& o) {
    for (int i = 0; i < D; ++i) (*this)[i] -= o[i];
    return *this;
  }
  constexpr Vec& operator*=(Real s) {
    for (int i = 0; i < D; ++i) (*this)[i] *= s;
    return *this;
  }
  friend constexpr Vec operator+(Vec a, const Vec& b) { return a += b; }
  friend constexpr Vec operator-(Vec a, const Vec& b) { return a -= b; }
  friend constexpr Vec operator*(Vec a, Real s) { return a *= s; }
  friend constexpr Vec operator*(Real s, Vec a) { return a *= s; }
  friend constexpr Vec operator/(Vec a, Real s) { return a *= (1.0 / s); }
  friend constexpr Vec operator-(Vec a) { return a *= -1.0; }
};

template <int D>
constexpr Real dot(const Vec<D>& a, const Vec<D>& b) {
  Real s = 0;
  for (int i = 0; i < D; ++i) s += a[i] * b[i];
  return s;
}

template <int D>
constexpr Real norm2(const Vec<D>& a) {
  return dot(a, a);
}

template <int D>
inline Real norm(const Vec<D>& a) {
  return std::sqrt(norm2(a));
}

using Vec2 = Vec<2>;
using VecD = Vec<kDim>;

inline constexpr Real kPi = 3.14159265358979323846;

}  // namespace porosph
