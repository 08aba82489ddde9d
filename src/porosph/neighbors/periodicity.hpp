#pragma once
// Periodicity: the one place where periodic wrap lives (positions and pair separations).

#include <array>
#include <cmath>

#include "porosph/core/types.hpp"

namespace porosph {

struct Periodicity {
  VecD lo{};
  VecD hi{};
  std::array<bool, kDim> periodic{};

  [[nodiscard]] Real length(int k) const { return hi[k] - lo[k]; }

  /// Minimum-image separation a - b, d - L nearbyint(d / L) along a periodic axis. Within half
  /// a period nearbyint(d / L) is +-0 (d / L rounds to at most 0.5, which rounds to even), and
  /// d - L (+-0) is d + 0.0 (d itself, -0 made +0): that branch skips the division and the
  /// libm call and gives the same bits.
  [[nodiscard]] VecD delta(const VecD& a, const VecD& b) const {
    VecD d = a - b;
    for (int k = 0; k < kDim; ++k) {
      if (periodic[static_cast<std::size_t>(k)]) {
        const Real L = length(k);
        d[k] = std::abs(d[k]) < 0.5 * L ? d[k] + 0.0 : d[k] - L * std::nearbyint(d[k] / L);
      }
    }
    return d;
  }

  /// Maps a position back into [lo, hi) along periodic axes.
  void wrap(VecD& r) const {
    for (int k = 0; k < kDim; ++k) {
      if (!periodic[static_cast<std::size_t>(k)]) continue;
      const Real L = length(k);
      if (r[k] < lo[k] || r[k] >= hi[k]) {
        r[k] -= L * std::floor((r[k] - lo[k]) / L);
        if (r[k] >= hi[k]) r[k] -= L;  // guard against round-off at the upper edge
      }
    }
  }

  /// True if r lies inside the domain along every non-periodic axis.
  [[nodiscard]] bool inside(const VecD& r) const {
    for (int k = 0; k < kDim; ++k) {
      if (periodic[static_cast<std::size_t>(k)]) continue;
      if (!(r[k] >= lo[k] && r[k] <= hi[k])) return false;
    }
    return true;
  }
};

}  // namespace porosph
