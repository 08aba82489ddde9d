#include "porosph/boundary/free_surface.hpp"

#include "porosph/operators/sph_operators.hpp"

namespace porosph {

std::size_t mark_free_surface(ParticleStore& ps, Real rho0, Real threshold) {
  for_each_particle(ps.size(), [&](std::size_t i) {
    ps.surface[i] = (ps.kind[i] == ParticleKind::fluid && ps.rho[i] < threshold * ps.n[i] * rho0)
                        ? 1
                        : 0;
  });
  std::size_t count = 0;
  for (const auto s : ps.surface) count += s;
  return count;
}

}  // namespace porosph
