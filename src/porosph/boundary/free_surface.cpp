#include "porosph/boundary/free_surface.hpp"

namespace porosph {

namespace {

std::size_t count_surface(const ParticleStore& ps) {
  std::size_t count = 0;
  for (const auto s : ps.surface) count += s;
  return count;
}

}  // namespace

std::size_t mark_free_surface(ParticleStore& ps, Real rho0, Real threshold) {
  for_each_particle(ps.size(), [&](std::size_t i) {
    ps.surface[i] = (ps.kind[i] == ParticleKind::fluid && ps.rho[i] < threshold * ps.n_ref[i] * rho0)
                        ? 1
                        : 0;
  });
  return count_surface(ps);
}

std::size_t mark_free_surface_porous(const Kernel& kernel, const PairContext& ctx,
                                     ParticleStore& ps, Real rho0, Real threshold) {
  visit_kernel(kernel, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid || ps.rho[i] >= threshold * ps.n_ref[i] * rho0) {
        ps.surface[i] = 0;
        return;
      }
      Real c = ps.m[i] / (ps.n[i] * rho0) * k.W(0.0, ctx.s(i));
      for_each_neighbor(ctx, i, [&](std::size_t j, const VecD&, Real r, Real s) {
        c += ps.m[j] / (ps.n[j] * rho0) * k.W(r, s);
      });
      ps.surface[i] = c < threshold ? 1 : 0;
    });
  });
  return count_surface(ps);
}

}  // namespace porosph
