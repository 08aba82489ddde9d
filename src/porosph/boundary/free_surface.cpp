#include "porosph/boundary/free_surface.hpp"

#include <cmath>

namespace porosph {

namespace {

std::size_t count_surface(const ParticleStore& ps) {
  std::size_t count = 0;
  for (const auto s : ps.surface) count += s;
  return count;
}

/// True where the scan region of particle i (module comment) holds no neighbour, fluid or wall.
template <class K>
bool scan_region_empty(const K& k, const PairContext& ctx, const ParticleStore& ps,
                       std::size_t i, Real rho0) {
  VecD grad_c{};
  for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
    grad_c += (ps.m[j] / (ps.n[j] * rho0) * k.F(r, s)) * r_ij;
  });
  const Real len = norm(grad_c);
  if (!(len > 0)) return true;  // no neighbour, or a symmetric one: nothing faces it
  const VecD normal = (-1.0 / len) * grad_c;
  const VecD tangent{-normal[1], normal[0]};
  const Real h = 0.5 * ctx.support * ctx.s(i);
  const VecD apex_to_centre = h * normal;  // T - r_i
  bool empty = true;
  for_each_neighbor(ctx, i, [&](std::size_t, const VecD& r_ij, Real r, Real) {
    const VecD x_jt = -1.0 * r_ij - apex_to_centre;  // r_j - T
    if (r >= std::sqrt(2.0) * h) {
      if (norm(x_jt) < h) empty = false;
    } else if (std::abs(dot(normal, x_jt)) + std::abs(dot(tangent, x_jt)) < h) {
      empty = false;
    }
  });
  return empty;
}

/// The flags of the candidates (candidate[i]: short of density): those whose scan region is
/// empty, then those beside one of these (module comment).
template <class K>
void confirm_candidates(const K& k, const PairContext& ctx, ParticleStore& ps, Real rho0,
                        const std::vector<std::uint8_t>& candidate) {
  for_each_particle(ps.size(), [&](std::size_t i) {
    ps.surface[i] = candidate[i] && scan_region_empty(k, ctx, ps, i, rho0) ? 1 : 0;
  });
  std::vector<std::uint8_t> beside(ps.size(), 0);
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (!candidate[i] || ps.surface[i]) return;
    for_each_neighbor(ctx, i, [&](std::size_t j, const VecD&, Real) {
      if (ps.surface[j]) beside[i] = 1;
    });
  });
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (beside[i]) ps.surface[i] = 1;
}

}  // namespace

std::size_t mark_free_surface(const Kernel& kernel, const PairContext& ctx, ParticleStore& ps,
                              Real rho0, Real threshold) {
  std::vector<std::uint8_t> candidate(ps.size(), 0);
  for_each_particle(ps.size(), [&](std::size_t i) {
    candidate[i] = ps.kind[i] == ParticleKind::fluid && ps.rho[i] < threshold * ps.n_ref[i] * rho0;
  });
  visit_kernel(kernel, [&](const auto& k) { confirm_candidates(k, ctx, ps, rho0, candidate); });
  return count_surface(ps);
}

std::size_t mark_free_surface_porous(const Kernel& kernel, const PairContext& ctx,
                                     ParticleStore& ps, Real rho0, Real threshold) {
  std::vector<std::uint8_t> candidate(ps.size(), 0);
  visit_kernel(kernel, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid || ps.rho[i] >= threshold * ps.n_ref[i] * rho0)
        return;
      Real c = ps.m[i] / (ps.n[i] * rho0) * k.W(0.0, ctx.s(i));
      for_each_neighbor(ctx, i, [&](std::size_t j, const VecD&, Real r, Real s) {
        c += ps.m[j] / (ps.n[j] * rho0) * k.W(r, s);
      });
      candidate[i] = c < threshold ? 1 : 0;
    });
    confirm_candidates(k, ctx, ps, rho0, candidate);
  });
  return count_surface(ps);
}

}  // namespace porosph
