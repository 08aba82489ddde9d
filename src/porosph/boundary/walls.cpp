#include "porosph/boundary/walls.hpp"

namespace porosph {

void extrapolate_wall_velocity(const Kernel& kernel, const PairContext& ctx, ParticleStore& ps) {
  visit_kernel(kernel, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::wall) return;
      VecD sum{};
      Real wsum = 0;
      for_each_neighbor(ctx, i, [&](std::size_t j, const VecD&, Real r) {
        if (ps.kind[j] != ParticleKind::fluid) return;
        const Real w = k.W(r);
        sum += w * ps.u[j];
        wsum += w;
      });
      ps.u_wall[i] = wsum > 0 ? -(sum / wsum) : VecD{};
    });
  });
}

}  // namespace porosph
