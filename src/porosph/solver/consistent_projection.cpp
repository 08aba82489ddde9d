#include "porosph/solver/consistent_projection.hpp"

#include <algorithm>

namespace porosph {

namespace {

using Triplet = Eigen::Triplet<double>;

/// Unknowns: interior fluid particles and, if walls are solved for, the wall particles that
/// have a fluid neighbour (the others act on no fluid particle).
void number_particles(const ConsistentInput& in, ConsistentSystem& sys) {
  const ParticleStore& ps = in.ps;
  const std::size_t n = ps.size();
  sys.fluid_of.assign(n, -1);
  sys.unknown_of.assign(n, -1);
  sys.slot_of_fluid.clear();
  sys.slot_of_unknown.clear();
  std::vector<std::uint8_t> wet(n, 0);
  if (in.walls_solved) {
    for_each_particle(n, [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::wall) return;
      for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD&, Real) {
        if (ps.kind[j] == ParticleKind::fluid) wet[i] = 1;
      });
    });
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (ps.kind[i] == ParticleKind::fluid) {
      sys.fluid_of[i] = static_cast<std::int32_t>(sys.slot_of_fluid.size());
      sys.slot_of_fluid.push_back(i);
    }
    if ((ps.kind[i] == ParticleKind::fluid && !ps.surface[i]) || wet[i]) {
      sys.unknown_of[i] = static_cast<std::int32_t>(sys.slot_of_unknown.size());
      sys.slot_of_unknown.push_back(i);
    }
  }
}

/// Adami et al. (2012) extrapolation weights of every wall particle from its fluid neighbours.
template <class K>
void wall_extrapolation(const K& k, const ConsistentInput& in, ConsistentSystem& sys) {
  const ParticleStore& ps = in.ps;
  sys.wall_weights.assign(ps.size(), {});
  sys.wall_constant.assign(ps.size(), 0.0);
  for_each_particle(ps.size(), [&](std::size_t w) {
    if (ps.kind[w] != ParticleKind::wall) return;
    auto& list = sys.wall_weights[w];
    Real wsum = 0, b = 0;
    for_each_neighbor(in.ctx, w, [&](std::size_t f, const VecD& r_wf, Real r) {
      if (ps.kind[f] != ParticleKind::fluid) return;
      const Real weight = k.W(r);
      list.emplace_back(f, weight);
      wsum += weight;
      b += weight * in.rho0 * dot(in.gravity, r_wf);
    });
    if (wsum <= 0) return;
    for (auto& e : list) e.second /= wsum;
    sys.wall_constant[w] = b / wsum;
  });
}

/// Row pair of G for fluid particle i: coefficient vectors per unknown and the affine part.
struct GradientRow {
  std::vector<std::pair<std::int32_t, VecD>> terms;
  VecD constant{};
};

/// Merges duplicate columns (a fluid particle reached directly and through walls).
void merge_columns(GradientRow& row) {
  std::sort(row.terms.begin(), row.terms.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t out = 0;
  for (std::size_t t = 0; t < row.terms.size(); ++t) {
    if (out > 0 && row.terms[out - 1].first == row.terms[t].first) {
      row.terms[out - 1].second += row.terms[t].second;
    } else {
      row.terms[out++] = row.terms[t];
    }
  }
  row.terms.resize(out);
}

template <class K>
GradientRow gradient_row(const K& k, const ConsistentInput& in, const ConsistentSystem& sys,
                         std::size_t i) {
  const ParticleStore& ps = in.ps;
  GradientRow row;
  SymMat2 B;
  // The pressure acts on the water with its real density (incompressible): 1 / (n rho0), not
  // 1 / rho*, which near a free surface is far below rho0 (METHOD.md §2).
  const Real rho_i = ps.n[i] * in.rho0;
  // The sums below, with the apparent densities n rho0 of a porous region, give
  // grad p / (n_i rho0); the pore water feels grad p / rho0 (docs/porous.md §5): the row is
  // scaled by n_i, exactly 1 in clear water. Then D = G^T M makes D u ~ -V div(n u).
  const Real n_i = ps.n[i];
  auto scale_by_porosity = [&] {
    for (auto& t : row.terms) t.second = n_i * t.second;
    row.constant = n_i * row.constant;
  };
  VecD self{};
  auto add = [&](std::size_t slot, const VecD& w) {
    const std::int32_t u = sys.unknown_of[slot];
    if (u >= 0) row.terms.emplace_back(u, w);
  };
  if (in.symmetric) {
    // (grad p / rho)_i = sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad_i W_ij, reference
    // densities: its adjoint is the difference divergence (Shao & Lo 2003 / paper eq. 3-4).
    for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r) {
      const Real rho_j = ps.n[j] * in.rho0;
      const VecD gW = k.F(r) * r_ij;
      self += (ps.m[j] / (rho_i * rho_i)) * gW;
      if (ps.kind[j] == ParticleKind::fluid || in.walls_solved) {
        add(j, (ps.m[j] / (rho_j * rho_j)) * gW);
        return;
      }
      for (const auto& [f, a] : sys.wall_weights[j]) add(f, (a * ps.m[j] / (rho_j * rho_j)) * gW);
      row.constant += (sys.wall_constant[j] * ps.m[j] / (rho_j * rho_j)) * gW;
    });
    add(i, self);
    merge_columns(row);
    scale_by_porosity();
    return row;
  }
  for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r) {
    const Real F = k.F(r);
    const Real V_j = ps.m[j] / (ps.n[j] * in.rho0);
    add_renormalisation_pair(B, V_j, F, r_ij);
    const VecD w = (V_j * F / rho_i) * r_ij;  // weight of (p_j - p_i)
    self -= w;
    if (ps.kind[j] == ParticleKind::fluid || in.walls_solved) {
      add(j, w);
      return;
    }
    for (const auto& [f, a] : sys.wall_weights[j]) add(f, a * w);
    row.constant += sys.wall_constant[j] * w;
  });
  add(i, self);
  merge_columns(row);
  // Renormalise where the matrix is well conditioned (not for near-isolated particles).
  if (B.det() > 0.25) {
    for (auto& t : row.terms) t.second = B.solve(t.second);
    row.constant = B.solve(row.constant);
  }
  scale_by_porosity();
  return row;
}

template <class K>
void assemble_gradient(const K& k, const ConsistentInput& in, ConsistentSystem& sys) {
  const std::size_t nf = sys.slot_of_fluid.size();
  std::vector<GradientRow> rows(nf);
  for_each_particle(nf, [&](std::size_t f) {
    rows[f] = gradient_row(k, in, sys, sys.slot_of_fluid[f]);
  });
  std::vector<Triplet> trip;
  sys.c = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(2 * nf));
  for (std::size_t f = 0; f < nf; ++f) {
    for (const auto& [u, w] : rows[f].terms) {
      trip.emplace_back(static_cast<int>(2 * f), u, w[0]);
      trip.emplace_back(static_cast<int>(2 * f + 1), u, w[1]);
    }
    sys.c[static_cast<Eigen::Index>(2 * f)] = rows[f].constant[0];
    sys.c[static_cast<Eigen::Index>(2 * f + 1)] = rows[f].constant[1];
  }
  sys.G.resize(static_cast<Eigen::Index>(2 * nf),
               static_cast<Eigen::Index>(sys.slot_of_unknown.size()));
  sys.G.setFromTriplets(trip.begin(), trip.end());
}

/// Tikhonov term eps sum_w V_w (p_w - sum_f a_wf p_f - b_w)^2 that ties every wall unknown to
/// the smooth (Adami) extension of the fluid pressure. Without it the wall columns of G are
/// nearly dependent and CG crawls; with it the hydrostatic field stays an exact solution and a
/// wall can still take the pressure that stops penetration.
void add_wall_penalty(const ConsistentInput& in, ConsistentSystem& sys) {
  const ParticleStore& ps = in.ps;
  const auto nu = sys.A.rows();
  // Scale: eps V_w comparable to a fraction of the typical diagonal of A.
  const Real mean_diag = sys.A.diagonal().cwiseAbs().mean();
  std::vector<Triplet> trip;
  std::vector<Real> b;
  int row = 0;
  for (std::size_t w = 0; w < ps.size(); ++w) {
    const std::int32_t uw = sys.unknown_of[w];
    if (ps.kind[w] != ParticleKind::wall || uw < 0) continue;
    trip.emplace_back(row, uw, 1.0);
    for (const auto& [f, a] : sys.wall_weights[w]) {
      const std::int32_t uf = sys.unknown_of[f];
      if (uf >= 0) trip.emplace_back(row, uf, -a);
    }
    b.push_back(sys.wall_constant[w]);
    ++row;
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> E(row, nu);
  E.setFromTriplets(trip.begin(), trip.end());
  const Eigen::Map<const Eigen::VectorXd> bw(b.data(), row);
  const Real eps = in.wall_penalty * mean_diag;
  sys.A = (sys.A + eps * Eigen::SparseMatrix<double, Eigen::RowMajor>(E.transpose() * E)).pruned();
  sys.penalty_rhs = eps * (E.transpose() * bw);
}

}  // namespace

void assemble_consistent(const ConsistentInput& in, ConsistentSystem& sys) {
  number_particles(in, sys);
  visit_kernel(in.kernel, [&](const auto& k) {
    wall_extrapolation(k, in, sys);
    assemble_gradient(k, in, sys);
  });
  // D = G^T V: the adjoint of G in the volume-weighted inner product, so that A = D G is
  // symmetric positive (semi-)definite and the velocity update is the V-orthogonal projection.
  const std::size_t nf = sys.slot_of_fluid.size();
  Eigen::VectorXd vol(static_cast<Eigen::Index>(2 * nf));
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t i = sys.slot_of_fluid[f];
    // Symmetric form: adjoint in the mass inner product; difference form: in the volume one.
    vol[static_cast<Eigen::Index>(2 * f)] = vol[static_cast<Eigen::Index>(2 * f + 1)] =
        in.symmetric ? in.ps.m[i] : in.ps.m[i] / in.ps.rho[i];
  }
  sys.D = sys.G.transpose() * vol.asDiagonal();
  sys.s = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(2 * nf));
  bool scaled = false;
  if (in.drag_scale != nullptr) {
    for (std::size_t f = 0; f < nf; ++f) {
      const Real s = (*in.drag_scale)[sys.slot_of_fluid[f]];
      sys.s[static_cast<Eigen::Index>(2 * f)] = sys.s[static_cast<Eigen::Index>(2 * f + 1)] = s;
      scaled = scaled || s != 1.0;
    }
  }
  if (scaled) {
    const Eigen::VectorXd vol_s = vol.cwiseProduct(sys.s);
    const Eigen::SparseMatrix<double, Eigen::RowMajor> DS = sys.G.transpose() * vol_s.asDiagonal();
    sys.A = (DS * sys.G).pruned();
  } else {
    sys.A = (sys.D * sys.G).pruned();
  }
  sys.penalty_rhs = Eigen::VectorXd::Zero(sys.A.rows());
  if (in.walls_solved) add_wall_penalty(in, sys);
  sys.singular = std::none_of(sys.slot_of_fluid.begin(), sys.slot_of_fluid.end(),
                              [&](std::size_t i) { return in.ps.surface[i] != 0; });
}

Eigen::VectorXd consistent_rhs(const ConsistentSystem& sys, const ParticleStore& ps, Real dt,
                               Real div_weight, const std::vector<Real>& extra_source) {
  const std::size_t nf = sys.slot_of_fluid.size();
  Eigen::VectorXd u(static_cast<Eigen::Index>(2 * nf));
  for (std::size_t f = 0; f < nf; ++f) {
    u[static_cast<Eigen::Index>(2 * f)] = ps.u[sys.slot_of_fluid[f]][0];
    u[static_cast<Eigen::Index>(2 * f + 1)] = ps.u[sys.slot_of_fluid[f]][1];
  }
  // D S c = D (s o c): S is diagonal (exactly 1 in clear water).
  Eigen::VectorXd rhs = sys.D * ((div_weight / dt) * u - sys.s.cwiseProduct(sys.c));
  for (std::size_t k = 0; k < sys.slot_of_unknown.size(); ++k)
    rhs[static_cast<Eigen::Index>(k)] += extra_source[sys.slot_of_unknown[k]];
  rhs += sys.penalty_rhs;
  return rhs;
}

Eigen::VectorXd consistent_gradient(const ConsistentSystem& sys, const Eigen::VectorXd& x) {
  return sys.G * x + sys.c;
}

void scatter_consistent_pressure(const ConsistentSystem& sys, const Eigen::VectorXd& x,
                                 ParticleStore& ps) {
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] == ParticleKind::fluid) {
      const std::int32_t u = sys.unknown_of[i];
      ps.p[i] = u >= 0 ? x[u] : 0.0;
    }
  }
  for (std::size_t w = 0; w < ps.size(); ++w) {
    if (ps.kind[w] != ParticleKind::wall) continue;
    if (sys.unknown_of[w] >= 0) {
      ps.p[w] = x[sys.unknown_of[w]];
      continue;
    }
    Real p = sys.wall_constant[w];
    for (const auto& [f, a] : sys.wall_weights[w]) p += a * ps.p[f];
    ps.p[w] = p;
  }
}

}  // namespace porosph
