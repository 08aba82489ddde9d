#pragma once
// The discrete calculus: loops over particles and neighbour pairs, and the SPH operators of
// METHOD.md §3 written as per-pair terms. Physics and the PPE are written against these, never
// against raw kernel calls. OpenMP lives in `for_each_particle` only.
//
// Notation (docs/notation.md): r_ij = r_i - r_j (minimum image), u_ij = u_i - u_j,
// grad_i W_ij = F(r) r_ij with F = (1/r) dW/dr, V_j = m_j / rho_j.

#include <cstddef>
#include <type_traits>
#include <vector>

#include "porosph/kernels/kernel.hpp"
#include "porosph/neighbors/cell_list.hpp"
#include "porosph/operators/pair_list.hpp"

namespace porosph {

/// Runs fn(i) for i in [0, n) in parallel (static schedule: deterministic at a thread count).
template <class Fn>
void for_each_particle(std::size_t n, Fn&& fn) {
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) fn(i);
}

/// Everything needed to visit the neighbour pairs of a particle at current positions.
struct PairContext {
  const NeighborList& nl;
  const Periodicity& per;
  const std::vector<VecD>& r;
  Real support;
  /// Smoothing-length factor s_i of each particle (numerics.h_scaling: porosity gives
  /// s_i = n_i^-1/2, so that h / spacing is the same inside a porous zone as in clear water);
  /// null: s = 1 everywhere. A pair uses s_ij = (s_i + s_j) / 2, support s_ij * support.
  const std::vector<Real>* scale = nullptr;
  /// The pairs within support at r, listed once (operators/pair_list.hpp); null: each loop
  /// measures the skin list's candidates itself. Whoever attaches it vouches that it was built
  /// from this context's neighbour list, positions and scale.
  const PairList* pairs = nullptr;

  [[nodiscard]] Real s(std::size_t i) const { return scale ? (*scale)[i] : 1.0; }
  [[nodiscard]] Real pair_s(std::size_t i, std::size_t j) const {
    return scale ? 0.5 * ((*scale)[i] + (*scale)[j]) : 1.0;
  }
};

/// Calls fn(j, r_ij, |r_ij|) or, where fn takes it, fn(j, r_ij, |r_ij|, s_ij), for each
/// neighbour j != i within the pair's kernel support. The list may have been built with a
/// larger radius (a skin); pairs are re-measured at the current positions. Kernel values of a
/// pair are k.W(r, s_ij) and k.F(r, s_ij) (exactly k.W(r), k.F(r) without h scaling).
/// With ctx.pairs the same pairs come in the same order with the same numbers, read back.
template <class Fn>
inline void for_each_neighbor(const PairContext& ctx, std::size_t i, Fn&& fn) {
  constexpr bool with_s = std::is_invocable_v<Fn&, std::size_t, const VecD&, Real, Real>;
  if (ctx.pairs != nullptr) {
    const PairList::Row row = ctx.pairs->row(i);
    if (row.s == nullptr) {
      for (std::size_t k = 0; k < row.count; ++k) {
        const auto j = static_cast<std::size_t>(row.j[k]);
        if constexpr (with_s)
          fn(j, row.r_ij[k], row.r[k], Real{1.0});
        else
          fn(j, row.r_ij[k], row.r[k]);
      }
    } else {
      for (std::size_t k = 0; k < row.count; ++k) {
        const auto j = static_cast<std::size_t>(row.j[k]);
        if constexpr (with_s)
          fn(j, row.r_ij[k], row.r[k], row.s[k]);
        else
          fn(j, row.r_ij[k], row.r[k]);
      }
    }
    return;
  }
  // PairList::build repeats this test and arithmetic without the branch: change both together.
  const Real s2 = ctx.support * ctx.support;
  if (ctx.scale == nullptr) {
    for (const std::int32_t js : ctx.nl.of(i)) {
      const auto j = static_cast<std::size_t>(js);
      const VecD r_ij = ctx.per.delta(ctx.r[i], ctx.r[j]);
      const Real r2 = norm2(r_ij);
      if (r2 >= s2) continue;
      if constexpr (with_s)
        fn(j, r_ij, std::sqrt(r2), Real{1.0});
      else
        fn(j, r_ij, std::sqrt(r2));
    }
    return;
  }
  const std::vector<Real>& sc = *ctx.scale;
  const Real s_i = sc[i];
  for (const std::int32_t js : ctx.nl.of(i)) {
    const auto j = static_cast<std::size_t>(js);
    const VecD r_ij = ctx.per.delta(ctx.r[i], ctx.r[j]);
    const Real r2 = norm2(r_ij);
    const Real s_ij = 0.5 * (s_i + sc[j]);
    if (r2 >= s2 * s_ij * s_ij) continue;
    if constexpr (with_s)
      fn(j, r_ij, std::sqrt(r2), s_ij);
    else
      fn(j, r_ij, std::sqrt(r2));
  }
}

/// Summation density, rho_i = sum_j m_j W_ij including j = i (Monaghan 1992).
template <class K>
inline Real density_summation(const K& k, const PairContext& ctx, const std::vector<Real>& m,
                              std::size_t i) {
  Real rho = m[i] * k.W(0.0, ctx.s(i));
  for_each_neighbor(ctx, i,
                    [&](std::size_t j, const VecD&, Real r, Real s) { rho += m[j] * k.W(r, s); });
  return rho;
}

/// Pair term of the symmetric pressure gradient (grad p / rho)_i, Shao & Lo (2003), paper eq. 3:
/// sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad_i W_ij.
inline VecD grad_p_symmetric_pair(Real m_j, Real p_i, Real rho_i, Real p_j, Real rho_j, Real F,
                                  const VecD& r_ij) {
  return (m_j * (p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j)) * F) * r_ij;
}

/// Pair term of the difference pressure gradient grad p_i = sum_j V_j (p_j - p_i) grad_i W_ij
/// (zero-order consistent form, e.g. Lind et al. 2012); divide the sum by rho_i.
inline VecD grad_p_difference_pair(Real V_j, Real p_i, Real p_j, Real F, const VecD& r_ij) {
  return (V_j * (p_j - p_i) * F) * r_ij;
}

/// A symmetric 2x2 matrix, for the kernel-gradient renormalisation.
struct SymMat2 {
  Real xx = 0, xy = 0, yy = 0;
  [[nodiscard]] Real det() const { return xx * yy - xy * xy; }
  /// M^-1 v (caller checks det() first).
  [[nodiscard]] VecD solve(const VecD& v) const {
    const Real d = det();
    return VecD{{(yy * v[0] - xy * v[1]) / d, (xx * v[1] - xy * v[0]) / d}};
  }
};

/// Pair term of the renormalisation matrix of Bonet & Lok (1999):
/// M_i = -sum_j V_j F(r_ij) r_ij (x) r_ij, so that M_i^-1 sum_j V_j (f_j - f_i) grad_i W_ij is
/// exact for linear f. M_i = I in the interior of a regular lattice.
inline void add_renormalisation_pair(SymMat2& M, Real V_j, Real F, const VecD& r_ij) {
  M.xx -= V_j * F * r_ij[0] * r_ij[0];
  M.xy -= V_j * F * r_ij[0] * r_ij[1];
  M.yy -= V_j * F * r_ij[1] * r_ij[1];
}

/// Pair term of the velocity divergence, (div u)_i = -(1/rho_i) sum_j m_j u_ij . grad_i W_ij.
inline Real divergence_pair(Real m_j, const VecD& u_ij, Real F, const VecD& r_ij) {
  return -m_j * F * dot(u_ij, r_ij);
}

/// Pair term of the laminar viscous acceleration of Morris et al. (1997), paper eq. 5:
/// sum_j m_j 4 nu / (rho_i + rho_j) (r_ij . grad_i W_ij) / (|r_ij|^2 + eta^2) u_ij.
inline VecD laplacian_morris1997_pair(Real m_j, Real nu, Real rho_i, Real rho_j, Real F, Real r2,
                                      Real eta2, const VecD& u_ij) {
  return (m_j * 4.0 * nu / (rho_i + rho_j) * F * r2 / (r2 + eta2)) * u_ij;
}

/// Coefficient c_ij of the Shao & Lo (2003) PPE Laplacian, paper eq. 6:
/// div(grad p / rho)_i = sum_j c_ij (p_i - p_j),
/// c_ij = m_j 8 / (rho_i + rho_j)^2 (r_ij . grad_i W_ij) / (|r_ij|^2 + eta^2)  (<= 0).
inline Real ppe_laplacian_shao_lo2003_coeff(Real m_j, Real rho_i, Real rho_j, Real F, Real r2,
                                            Real eta2) {
  const Real s = rho_i + rho_j;
  return m_j * 8.0 / (s * s) * F * r2 / (r2 + eta2);
}

}  // namespace porosph
