#include "porosph/physics/shifting.hpp"

#include <algorithm>

namespace porosph {

namespace {

struct ShiftField {
  std::vector<VecD> dr;
  std::vector<std::uint8_t> near_surface;
  std::vector<VecD> normal;
};

template <class K>
ShiftField compute_shifts(const K& k, const PairContext& ctx, const ParticleStore& ps,
                          const ShiftingParams& sp) {
  const std::size_t n = ps.size();
  ShiftField f{std::vector<VecD>(n), std::vector<std::uint8_t>(n, 0), std::vector<VecD>(n)};
  const Real w_dx = k.W(sp.dx);
  constexpr Real R = 0.2;
  for_each_particle(n, [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid || ps.surface[i]) return;
    VecD gradC{};
    bool near = false;
    for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
      const Real V_j = ps.m[j] / (ps.n[j] * sp.rho0);
      // The anti-clumping ratio against the kernel at the pair's spacing dx s_ij, which is
      // W(dx) / s_ij^2 for the kernel of smoothing length s_ij h.
      const Real ratio = k.W(r, s) / (s == 1.0 ? w_dx : w_dx / (s * s));
      gradC += (V_j * (1.0 + R * ratio * ratio * ratio * ratio) * k.F(r, s)) * r_ij;
      if (ps.surface[j]) near = true;
    });
    VecD dr = -sp.diffusion * gradC;
    if (near) {
      // Remove the component normal to the surface; the normal points out of the fluid.
      const Real g = norm(gradC);
      if (g > 0) {
        const VecD nrm = -gradC / g;
        dr -= dot(dr, nrm) * nrm;
      }
    }
    const Real len = norm(dr);
    const Real cap = sp.max_fraction * sp.dx;
    if (len > cap) dr *= cap / len;
    f.dr[i] = dr;
  });
  return f;
}

/// Velocity gradient (difference form) dotted with the shift: (dr . grad) u_i.
template <class K>
VecD taylor_velocity_correction(const K& k, const PairContext& ctx, const ParticleStore& ps,
                                std::size_t i, const VecD& dr) {
  VecD du{};
  for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
    if (ps.kind[j] != ParticleKind::fluid) return;
    const Real V_j = ps.m[j] / ps.rho[j];
    const Real c = V_j * k.F(r, s) * dot(r_ij, dr);
    du += c * (ps.u[j] - ps.u[i]);
  });
  return du;
}

}  // namespace

Shift shifting_lind2012(const Kernel& kernel, const PairContext& ctx, const ParticleStore& ps,
                        const ShiftingParams& sp) {
  return visit_kernel(kernel, [&](const auto& k) {
    ShiftField f = compute_shifts(k, ctx, ps, sp);
    std::vector<VecD> du(ps.size());
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (norm2(f.dr[i]) > 0) du[i] = taylor_velocity_correction(k, ctx, ps, i, f.dr[i]);
    });
    return Shift{std::move(f.dr), std::move(du)};
  });
}

Real apply_shift(const Shift& shift, const Periodicity& per, ParticleStore& ps) {
  Real max_shift = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::fluid) continue;
    ps.r[i] += shift.dr[i];
    ps.u[i] += shift.du[i];
    per.wrap(ps.r[i]);
    max_shift = std::max(max_shift, norm(shift.dr[i]));
  }
  return max_shift;
}

Real apply_shifting_lind2012(const Kernel& kernel, const PairContext& ctx, ParticleStore& ps,
                             const ShiftingParams& sp) {
  return apply_shift(shifting_lind2012(kernel, ctx, ps, sp), ctx.per, ps);
}

}  // namespace porosph
