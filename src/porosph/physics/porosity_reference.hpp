#pragma once
// The reference porosity of a kernel sum (numerics.porosity_reference: kernel; docs/porous.md
// §12). The summation density of particles laid at the number density n(x) / dx^2 is not
// n(x) rho0 but the kernel average of n, rho0 (n * W)(x): the kernel (support 2h, 2.6 dx) is
// wider than the interface layer (2 dx) and cannot follow it. Just inside a zone face the
// ideal distribution sums to 1.15 n rho0 at n = 0.5 (h = 1.3 dx) and 1.66 n rho0 at n = 0.25
// (h = 2 dx): what a comparison with the point value n(x_i) rho0 reads as compression.
//
// KernelPorosity tabulates  n_ref(x) = integral n(y) W(|x - y|; s_xy h) dy / integral
// W(|x - y|; s_x h) dy  on a grid over every zone's layer, once per run; the lookup is bilinear.
// The normalisation removes the quadrature error and treats the space beyond walls and the free
// surface as filled, so clear water keeps n_ref = 1 exactly and n_ref = n wherever the kernel
// does not reach a layer. With numerics.h_scaling porosity the pair factor is that of the
// solver, s_xy = (s(x) + s(y)) / 2, s = n^-1/2.

#include <vector>

#include "porosph/core/types.hpp"
#include "porosph/kernels/kernel.hpp"
#include "porosph/physics/porous.hpp"

namespace porosph {

class KernelPorosity {
 public:
  /// Builds the tables for `zones` with the field `fp` (its own kernel_reference is ignored),
  /// the kernel of the run and its initial spacing dx; h_scaled: numerics.h_scaling porosity.
  KernelPorosity(const std::vector<PorousZone>& zones, const PorosityFieldParams& fp,
                 const Kernel& kernel, Real dx, bool h_scaled);

  /// n_ref at x; `point` (the value n(x)) where no table covers x.
  [[nodiscard]] Real at(const Vec2& x, Real point) const;

  /// Grid spacing of the tables [m] (dx / 8).
  [[nodiscard]] Real spacing() const { return step_; }

 private:
  struct Table {
    Vec2 lo{};                     ///< position of node (0, 0)
    int nx = 0, ny = 0;            ///< nodes per axis
    std::vector<Real> value;       ///< n_ref, row-major in x
  };
  [[nodiscard]] bool lookup(const Table& t, const Vec2& x, Real& out) const;

  Real step_ = 0;
  std::vector<Table> tables_;
  PorosityFieldParams fp_;
};

}  // namespace porosph
