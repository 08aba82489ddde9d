#include "porosph/solver/consistent_projection.hpp"

#include <algorithm>

namespace porosph {

namespace {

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
    for_each_neighbor(in.ctx, w, [&](std::size_t f, const VecD& r_wf, Real r, Real s) {
      if (ps.kind[f] != ParticleKind::fluid) return;
      const Real weight = k.W(r, s);
      list.emplace_back(f, weight);
      wsum += weight;
      b += weight * in.rho0 * dot(in.gravity_at(w), r_wf);
    });
    if (wsum <= 0) return;
    for (auto& e : list) e.second /= wsum;
    sys.wall_constant[w] = b / wsum;
  });
}

/// The split's surface rows blend from p' alone (support >= kSplitFullSupport: a surface
/// particle on the water) to the full pressure and gravity (support <= kSplitNoSupport: a
/// particle alone in the air, which must fall), on the kernel sum of reference volumes.
constexpr Real kSplitFullSupport = 0.45;
constexpr Real kSplitNoSupport = 0.3;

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

/// Fills `row` (its storage is re-used from call to call) with row pair i of G.
template <class K>
void gradient_row(const K& k, const ConsistentInput& in, const ConsistentSystem& sys,
                  std::size_t i, GradientRow& row) {
  const ParticleStore& ps = in.ps;
  row.terms.clear();
  row.constant = VecD{};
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
  // A fluid particle that is no unknown (a free-surface particle) holds its known pressure,
  // which enters the affine part.
  auto add = [&](std::size_t slot, const VecD& w) {
    const std::int32_t u = sys.unknown_of[slot];
    if (u >= 0) {
      row.terms.emplace_back(u, w);
    } else if (in.dirichlet != nullptr && ps.kind[slot] == ParticleKind::fluid) {
      row.constant += (*in.dirichlet)[slot] * w;
    }
  };
  // The surface rows of the split act on p = p' + p_h with the full gravity (ConsistentInput::
  // hydrostatic): gh collects the row's sum over (p_h,j - p_h,i).
  const bool surface_split = ps.surface[i] && in.hydrostatic != nullptr;
  VecD gh{};
  // Kernel sum of reference volumes: ~1 inside the water, ~0.5 at a flat surface, V_i W(0)
  // (0.27 at h = 1.3 dx) for a particle alone.
  Real support = ps.m[i] / (ps.n[i] * in.rho0) * k.W(0.0, in.ctx.s(i));
  auto weight_of_split = [&] {
    const Real blend = (kSplitFullSupport - support) / (kSplitFullSupport - kSplitNoSupport);
    return std::clamp(blend, 0.0, 1.0);
  };
  if (in.symmetric) {
    // (grad p / rho)_i = sum_j m_j (p_i + p_j) / (rho_i rho_j) grad_i W_ij, reference
    // densities (paper eq. 3 where n is uniform; across the interface layer the weight of
    // Colagrossi & Landrini 2003, docs/porous.md §5): its adjoint is the difference divergence
    // of n u (Shao & Lo 2003 / paper eq. 3-4).
    for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
      const Real rho_j = ps.n[j] * in.rho0;
      const VecD gW = k.F(r, s) * r_ij;
      const VecD c_j = (ps.m[j] / (rho_i * rho_j)) * gW;
      self += c_j;  // the same weight on p_i: the self term is the neighbours' sum
      if (surface_split) {
        gh += ((*in.hydrostatic)[j] - (*in.hydrostatic)[i]) * c_j;
        support += ps.m[j] / (ps.n[j] * in.rho0) * k.W(r, s);
      }
      if (ps.kind[j] == ParticleKind::fluid || in.walls_solved) {
        add(j, c_j);
        return;
      }
      for (const auto& [f, a] : sys.wall_weights[j]) add(f, a * c_j);
      row.constant += sys.wall_constant[j] * c_j;
    });
    // A free-surface particle with a known non-zero pressure (the hydrostatic split) takes the
    // difference form sum_j c_j (p_j - p_i), exact for a constant: the symmetric self term
    // p_i sum_j c_j over its one-sided support would push a particle that rises above the
    // level (p' > 0) further up. Its own pressure is known, so only the affine part changes:
    // the columns of G, and with them D and A, stay those of the symmetric form.
    if (ps.surface[i] && in.dirichlet != nullptr) self = -1.0 * self;
    add(i, self);
    merge_columns(row);
    if (surface_split) row.constant += weight_of_split() * (gh - in.split_gravity_at(i) / n_i);
    scale_by_porosity();
    return;
  }
  for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
    const Real F = k.F(r, s);
    const Real V_j = ps.m[j] / (ps.n[j] * in.rho0);
    add_renormalisation_pair(B, V_j, F, r_ij);
    const VecD w = (V_j * F / rho_i) * r_ij;  // weight of (p_j - p_i)
    self -= w;
    if (surface_split) {
      gh += ((*in.hydrostatic)[j] - (*in.hydrostatic)[i]) * w;
      support += V_j * k.W(r, s);
    }
    if (ps.kind[j] == ParticleKind::fluid || in.walls_solved) {
      add(j, w);
      return;
    }
    for (const auto& [f, a] : sys.wall_weights[j]) add(f, a * w);
    row.constant += sys.wall_constant[j] * w;
  });
  add(i, self);
  merge_columns(row);
  const Real beta = surface_split ? weight_of_split() : 0.0;
  if (surface_split) row.constant += beta * gh;
  // Renormalise where the matrix is well conditioned (not for near-isolated particles).
  if (B.det() > 0.25) {
    for (auto& t : row.terms) t.second = B.solve(t.second);
    row.constant = B.solve(row.constant);
  }
  if (surface_split) row.constant -= (beta / n_i) * in.split_gravity_at(i);
  scale_by_porosity();
}

/// G in compressed row storage, written in place: a first pass counts the columns of every row
/// pair, a second one recomputes the rows into their slots (no triplets, no per-row heap
/// vectors kept; each thread re-uses one row buffer).
template <class K>
void assemble_gradient(const K& k, const ConsistentInput& in, ConsistentSystem& sys) {
  const std::size_t nf = sys.slot_of_fluid.size();
  std::vector<Eigen::Index> start(2 * nf + 1, 0);
  for_each_particle(nf, [&](std::size_t f) {
    thread_local GradientRow row;
    gradient_row(k, in, sys, sys.slot_of_fluid[f], row);
    start[2 * f + 1] = start[2 * f + 2] = static_cast<Eigen::Index>(row.terms.size());
  });
  for (std::size_t r = 1; r <= 2 * nf; ++r) start[r] += start[r - 1];
  auto& G = sys.G;
  G.resize(static_cast<Eigen::Index>(2 * nf), static_cast<Eigen::Index>(sys.slot_of_unknown.size()));
  G.resizeNonZeros(start.back());
  std::copy(start.begin(), start.end(), G.outerIndexPtr());
  sys.c.resize(static_cast<Eigen::Index>(2 * nf));
  for_each_particle(nf, [&](std::size_t f) {
    thread_local GradientRow row;
    gradient_row(k, in, sys, sys.slot_of_fluid[f], row);
    for (int d = 0; d < 2; ++d) {
      const Eigen::Index r = static_cast<Eigen::Index>(2 * f) + d;
      int* cols = G.innerIndexPtr() + start[static_cast<std::size_t>(r)];
      double* vals = G.valuePtr() + start[static_cast<std::size_t>(r)];
      for (std::size_t t = 0; t < row.terms.size(); ++t) {
        cols[t] = row.terms[t].first;
        vals[t] = row.terms[t].second[d];
      }
      sys.c[r] = row.constant[d];
    }
  });
}

/// The wall rows E of the Tikhonov term eps sum_w V_w (p_w - sum_f a_wf p_f - b_w)^2 that ties
/// every wall unknown to the smooth (Adami) extension of the fluid pressure. Without it the wall
/// columns of G are nearly dependent and CG crawls; with it the hydrostatic field stays an exact
/// solution and a wall can still take the pressure that stops penetration. Row w of E: 1 at the
/// wall unknown, -a_wf at each fluid unknown f; bw holds b_w.
struct WallRows {
  std::vector<Eigen::Index> start{0};
  std::vector<std::int32_t> col;
  std::vector<double> val;
  std::vector<double> bw;
};

WallRows wall_rows(const ConsistentInput& in, const ConsistentSystem& sys) {
  const ParticleStore& ps = in.ps;
  WallRows E;
  for (std::size_t w = 0; w < ps.size(); ++w) {
    const std::int32_t uw = sys.unknown_of[w];
    if (ps.kind[w] != ParticleKind::wall || uw < 0) continue;
    E.col.push_back(uw);
    E.val.push_back(1.0);
    Real b = sys.wall_constant[w];
    for (const auto& [f, a] : sys.wall_weights[w]) {
      const std::int32_t uf = sys.unknown_of[f];
      if (uf < 0) {
        if (in.dirichlet != nullptr) b += a * (*in.dirichlet)[f];  // a free-surface neighbour
        continue;
      }
      E.col.push_back(uf);
      E.val.push_back(-a);
    }
    E.bw.push_back(b);
    E.start.push_back(static_cast<Eigen::Index>(E.col.size()));
  }
  return E;
}

/// Transpose of a CSR pattern (start, col, one or two value arrays): for column c, the rows r
/// (ascending) and their positions e in the original arrays.
struct Transposed {
  std::vector<Eigen::Index> start;
  std::vector<std::int32_t> row;
  std::vector<Eigen::Index> pos;
};

template <class Index>
Transposed transpose_pattern(const Index* start, const int* col, Eigen::Index rows,
                             Eigen::Index row_step, Eigen::Index cols) {
  Transposed T;
  T.start.assign(static_cast<std::size_t>(cols) + 1, 0);
  for (Eigen::Index r = 0; r < rows; r += row_step)
    for (Eigen::Index e = start[r]; e < start[r + 1]; ++e) ++T.start[static_cast<std::size_t>(col[e]) + 1];
  for (std::size_t c = 1; c < T.start.size(); ++c) T.start[c] += T.start[c - 1];
  T.row.resize(static_cast<std::size_t>(T.start.back()));
  T.pos.resize(static_cast<std::size_t>(T.start.back()));
  std::vector<Eigen::Index> fill(T.start.begin(), T.start.end() - 1);
  for (Eigen::Index r = 0; r < rows; r += row_step)
    for (Eigen::Index e = start[r]; e < start[r + 1]; ++e) {
      const auto k = static_cast<std::size_t>(fill[static_cast<std::size_t>(col[e])]++);
      T.row[k] = static_cast<std::int32_t>(r);
      T.pos[k] = e;
    }
  return T;
}

/// A = G^T W G + eps E^T E, W = diag(w) (w per row pair of G, i.e. per fluid particle), row by
/// row from the column lists of G and E (Gustavson's algorithm with a dense accumulator per
/// thread), in parallel over the rows, written in place in two passes (pattern, values). Each
/// entry is summed in the order of Eigen's sparse product D G (fluid particles ascending, x then
/// y), then eps times the penalty sum is added; exact zeros are dropped.
void assemble_operator(ConsistentSystem& sys, const Eigen::VectorXd& w, const WallRows* E,
                       Real wall_penalty) {
  const auto& G = sys.G;
  const Eigen::Index nu = G.cols();
  const Transposed GT = transpose_pattern(G.outerIndexPtr(), G.innerIndexPtr(), G.rows(), 2, nu);
  Transposed ET;
  const auto n_e = E ? static_cast<Eigen::Index>(E->bw.size()) : 0;
  if (E) ET = transpose_pattern(E->start.data(), E->col.data(), n_e, 1, nu);
  const int* gs = G.outerIndexPtr();
  const int* gc = G.innerIndexPtr();
  const double* gv = G.valuePtr();

  // Penalty weight: a fraction of the mean diagonal of G^T W G.
  Real eps = 0;
  if (E && nu > 0) {
    std::vector<double> diag(static_cast<std::size_t>(nu), 0.0);
    for_each_particle(static_cast<std::size_t>(nu), [&](std::size_t i) {
      double d = 0;
      for (Eigen::Index t = GT.start[i]; t < GT.start[i + 1]; ++t) {
        const Eigen::Index r = GT.row[static_cast<std::size_t>(t)], e = GT.pos[static_cast<std::size_t>(t)];
        const double wf = w[r / 2];
        const double gx = gv[e], gy = gv[e + (gs[r + 1] - gs[r])];
        d += gx * wf * gx;
        d += gy * wf * gy;
      }
      diag[i] = std::abs(d);
    });
    Real sum = 0;
    for (const double d : diag) sum += d;
    eps = wall_penalty * sum / static_cast<Real>(nu);
  }

  // Row i: the fluid row pairs r that hold column i, and the wall rows that hold it. mark[c] is
  // i while column c is in the row being built, -1 otherwise (reset after each row).
  auto row_product = [&](std::size_t i, std::vector<double>& acc, std::vector<double>& pen,
                         std::vector<std::int32_t>& mark, std::vector<std::int32_t>& cols,
                         bool values) {
    cols.clear();
    const auto tag = static_cast<std::int32_t>(i);
    auto touch = [&](std::int32_t c) {
      if (mark[static_cast<std::size_t>(c)] != tag) {
        mark[static_cast<std::size_t>(c)] = tag;
        cols.push_back(c);
        acc[static_cast<std::size_t>(c)] = 0.0;
        pen[static_cast<std::size_t>(c)] = 0.0;
      }
    };
    for (Eigen::Index t = GT.start[i]; t < GT.start[i + 1]; ++t) {
      const Eigen::Index r = GT.row[static_cast<std::size_t>(t)], e = GT.pos[static_cast<std::size_t>(t)];
      const Eigen::Index len = gs[r + 1] - gs[r];
      const double wf = w[r / 2];
      const double dx = gv[e] * wf, dy = gv[e + len] * wf;  // D = G^T W, rows 2f and 2f + 1
      for (Eigen::Index q = gs[r]; q < gs[r + 1]; ++q) {
        touch(gc[q]);
        if (values) acc[static_cast<std::size_t>(gc[q])] += dx * gv[q];
      }
      if (values)
        for (Eigen::Index q = gs[r]; q < gs[r + 1]; ++q)
          acc[static_cast<std::size_t>(gc[q])] += dy * gv[q + len];
    }
    if (E) {
      for (Eigen::Index t = ET.start[i]; t < ET.start[i + 1]; ++t) {
        const Eigen::Index r = ET.row[static_cast<std::size_t>(t)];
        const double ei = E->val[static_cast<std::size_t>(ET.pos[static_cast<std::size_t>(t)])];
        for (Eigen::Index q = E->start[static_cast<std::size_t>(r)]; q < E->start[static_cast<std::size_t>(r) + 1]; ++q) {
          const std::int32_t c = E->col[static_cast<std::size_t>(q)];
          touch(c);
          if (values) pen[static_cast<std::size_t>(c)] += ei * E->val[static_cast<std::size_t>(q)];
        }
      }
    }
    std::sort(cols.begin(), cols.end());
  };
  auto value_of = [&](const std::vector<double>& acc, const std::vector<double>& pen,
                      std::int32_t c) {
    return acc[static_cast<std::size_t>(c)] + eps * pen[static_cast<std::size_t>(c)];
  };
  struct Scratch {
    std::vector<double> acc, pen;
    std::vector<std::int32_t> mark, cols;
    void size(Eigen::Index n) {
      if (static_cast<Eigen::Index>(mark.size()) == n) return;
      acc.assign(static_cast<std::size_t>(n), 0.0);
      pen.assign(static_cast<std::size_t>(n), 0.0);
      mark.assign(static_cast<std::size_t>(n), -1);
    }
  };

  // Pass 1: the number of non-zeros of every row.
  std::vector<Eigen::Index> start(static_cast<std::size_t>(nu) + 1, 0);
  for_each_particle(static_cast<std::size_t>(nu), [&](std::size_t i) {
    thread_local Scratch s;
    s.size(nu);
    row_product(i, s.acc, s.pen, s.mark, s.cols, true);
    Eigen::Index c = 0;
    for (const std::int32_t col : s.cols) {
      c += value_of(s.acc, s.pen, col) != 0.0 ? 1 : 0;
      s.mark[static_cast<std::size_t>(col)] = -1;
    }
    start[i + 1] = c;
  });
  for (std::size_t r = 1; r < start.size(); ++r) start[r] += start[r - 1];
  auto& A = sys.A;
  A.resize(nu, nu);
  A.resizeNonZeros(start.back());
  std::copy(start.begin(), start.end(), A.outerIndexPtr());
  // Pass 2: the values.
  for_each_particle(static_cast<std::size_t>(nu), [&](std::size_t i) {
    thread_local Scratch s;
    s.size(nu);
    row_product(i, s.acc, s.pen, s.mark, s.cols, true);
    int* cols = A.innerIndexPtr() + start[i];
    double* vals = A.valuePtr() + start[i];
    std::size_t k = 0;
    for (const std::int32_t col : s.cols) {
      const double v = value_of(s.acc, s.pen, col);
      s.mark[static_cast<std::size_t>(col)] = -1;
      if (v == 0.0) continue;
      cols[k] = col;
      vals[k++] = v;
    }
  });

  sys.penalty_rhs = Eigen::VectorXd::Zero(nu);
  if (E) {
    for (Eigen::Index r = 0; r < n_e; ++r)
      for (Eigen::Index q = E->start[static_cast<std::size_t>(r)]; q < E->start[static_cast<std::size_t>(r) + 1]; ++q)
        sys.penalty_rhs[E->col[static_cast<std::size_t>(q)]] +=
            E->val[static_cast<std::size_t>(q)] * E->bw[static_cast<std::size_t>(r)];
    sys.penalty_rhs *= eps;
  }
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
  // D is not stored: D v = G^T (V v).
  const std::size_t nf = sys.slot_of_fluid.size();
  sys.vol.resize(static_cast<Eigen::Index>(nf));
  sys.s = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(2 * nf));
  Eigen::VectorXd w(static_cast<Eigen::Index>(nf));
  for_each_particle(nf, [&](std::size_t f) {
    const std::size_t i = sys.slot_of_fluid[f];
    const auto fi = static_cast<Eigen::Index>(f);
    // Symmetric form: adjoint in the mass inner product; difference form: in the volume one.
    sys.vol[fi] = in.symmetric ? in.ps.m[i] : in.ps.m[i] / in.ps.rho[i];
    const Real s = in.drag_scale != nullptr ? (*in.drag_scale)[i] : 1.0;
    sys.s[2 * fi] = sys.s[2 * fi + 1] = s;
    // A = D S G: the weight of row pair f is V_f s_f (S is exactly 1 in clear water).
    w[fi] = s != 1.0 ? sys.vol[fi] * s : sys.vol[fi];
  });
  if (in.walls_solved) {
    const WallRows E = wall_rows(in, sys);
    assemble_operator(sys, w, &E, in.wall_penalty);
  } else {
    assemble_operator(sys, w, nullptr, in.wall_penalty);
  }
  sys.singular = std::none_of(sys.slot_of_fluid.begin(), sys.slot_of_fluid.end(),
                              [&](std::size_t i) { return in.ps.surface[i] != 0; });
}

Eigen::VectorXd consistent_rhs(const ConsistentSystem& sys, const ParticleStore& ps, Real dt,
                               Real div_weight, const std::vector<Real>& extra_source,
                               const std::vector<VecD>* u_ref) {
  const std::size_t nf = sys.slot_of_fluid.size();
  // D S c = D (s o c): S is diagonal (exactly 1 in clear water). D v = G^T (V v).
  Eigen::VectorXd v(static_cast<Eigen::Index>(2 * nf));
  for_each_particle(nf, [&](std::size_t f) {
    const auto fi = static_cast<Eigen::Index>(f);
    for (Eigen::Index d = 0; d < 2; ++d) {
      const Eigen::Index r = 2 * fi + d;
      const std::size_t i = sys.slot_of_fluid[f];
      const auto dd = static_cast<std::size_t>(d);
      const Real u = u_ref != nullptr ? ps.u[i][dd] - (*u_ref)[i][dd] : ps.u[i][dd];
      v[r] = ((div_weight / dt) * u -
              sys.s[r] * sys.c[r]) *
             sys.vol[fi];
    }
  });
  Eigen::VectorXd rhs = sys.G.transpose() * v;
  for_each_particle(sys.slot_of_unknown.size(), [&](std::size_t k) {
    const auto ki = static_cast<Eigen::Index>(k);
    rhs[ki] = rhs[ki] + extra_source[sys.slot_of_unknown[k]] + sys.penalty_rhs[ki];
  });
  return rhs;
}

Eigen::VectorXd consistent_gradient(const ConsistentSystem& sys, const Eigen::VectorXd& x) {
  return sys.G * x + sys.c;
}

void scatter_consistent_pressure(const ConsistentSystem& sys, const Eigen::VectorXd& x,
                                 ParticleStore& ps, const std::vector<Real>* dirichlet) {
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] == ParticleKind::fluid) {
      const std::int32_t u = sys.unknown_of[i];
      ps.p[i] = u >= 0 ? x[u] : dirichlet != nullptr ? (*dirichlet)[i] : 0.0;
    }
  });
  // Walls read fluid pressures only, all written above.
  for_each_particle(ps.size(), [&](std::size_t w) {
    if (ps.kind[w] != ParticleKind::wall) return;
    if (sys.unknown_of[w] >= 0) {
      ps.p[w] = x[sys.unknown_of[w]];
      return;
    }
    Real p = sys.wall_constant[w];
    for (const auto& [f, a] : sys.wall_weights[w]) p += a * ps.p[f];
    ps.p[w] = p;
  });
}

}  // namespace porosph
