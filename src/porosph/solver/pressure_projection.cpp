#include "porosph/solver/pressure_projection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>


namespace porosph {

namespace {

/// V_j = m_j / rho_j, the spatial volume of a particle (fluid: summation density; wall: its
/// reference density n rho0, set by the density stage).
inline Real volume_of(const ParticleStore& ps, std::size_t j) { return ps.m[j] / ps.rho[j]; }

/// p_w - p_i of wall particle w seen from fluid particle i (pressure_projection.hpp):
/// rho0 (g_s . d + a_n d . n_w), d = r_w - r_i = -r_iw.
inline Real wall_mirror_jump(const ProjectionInput& in, const VecD& normal_w, const VecD& r_iw,
                             Real a_n) {
  const VecD d = -1.0 * r_iw;
  return in.rho0 * (dot(in.gravity_split, d) + a_n * dot(d, normal_w));
}

/// a_n = v*_rest,i . n_w / (dt s_i): the normal acceleration of fluid particle i that the wall
/// must stop. Each fluid particle's own (not a kernel average at the wall, under which an
/// odd-even mode of the first row beside a wall goes unchecked and grows).
inline Real normal_acceleration(const ProjectionInput& in, const VecD& rest_i, Real s_i,
                                const VecD& normal_w) {
  return dot(rest_i, normal_w) / (in.dt * s_i);
}

/// The relative compression and expansion of rho* left alone, and the fraction of the rest that
/// one step's projection removes (PressureProjection::assemble, docs/decisions/0010). The
/// compression band is wider than the expansion band: the interface packing leaves clear water
/// up to 0.55 % compressed three supports from a zone (the verification flume's block), which
/// must stay at rest. The bed row of a still tank stands at +0.24 % on its lattice. Within two
/// supports of a porous zone only compression beyond kZoneCompressionBand of n_ref rho0 relaxes:
/// the interface packing leaves up to 7 % there (the n = 0.125 still block), and the rows
/// below a block's top face of that block drift to +28 % in 20 s of still water; the water
/// driven into the face of the Liu et al. (1999) dam reached +52 % (and stopped the run) without
/// the relaxation.
constexpr Real kCompressionBand = 0.01;
constexpr Real kExpansionBand = 0.005;
constexpr Real kZoneCompressionBand = 0.15;
/// The same with the kernel reference (numerics.porosity_reference: kernel), the kernel average
/// of n that particles at n / dx^2 sum to across a face: there 5 %, which keeps the water around
/// the n = 0.25 block of a current within [0.87, 1.12] n_ref rho0 (at 15 %: up to 1.22) while
/// the still 60 m flume's n = 0.25 block stays within 1.3e-5 m/s for 20 s.
constexpr Real kKernelZoneCompressionBand = 0.05;
constexpr Real kDensityRelaxation = 0.1;
/// Within two supports of a zone the excess beyond kZoneCompressionBand relaxes faster: at the
/// clear-water fraction the face of the Liu dam with the paper's closure (three times the
/// resistance) still reached 1.5 n rho0 at 0.063 s; at 0.3 it stays within the sane band, and
/// the free surface moves by under 0.4 % of h0 against 0.1 (cases/porous_dambreak_liu1999*).
constexpr Real kZoneDensityRelaxation = 0.3;
/// The fraction of its deviation from its neighbours' mean velocity that a free-surface
/// particle loses a step (PressureProjection::correct).
constexpr Real kSurfaceFilter = 0.03;

/// Whether the gradient is renormalised with B: where B's smaller eigenvalue is above 0.1 (not
/// for a nearly isolated particle or a line of them, where B^-1 would amplify the noise).
bool renormalisable(const SymMat2& B) {
  const Real half_trace = 0.5 * (B.xx + B.yy);
  const Real spread = std::sqrt(std::max(0.0, half_trace * half_trace - B.det()));
  return half_trace - spread > 0.1;
}

}  // namespace

PressureProjection::PressureProjection(PpeSolverKind solver, Real tolerance, int max_iterations)
    : solver_(solver, tolerance, max_iterations) {}

void PressureProjection::assemble(const ParticleStore& ps, const ProjectionInput& in) {
  const std::size_t n = ps.size();
  rest_.resize(n);
  for_each_particle(n, [&](std::size_t i) {
    rest_[i] = ps.kind[i] == ParticleKind::fluid
                   ? ps.u[i] - (in.drag_scale[i] * in.dt) * in.gravity_split
                   : VecD{};
  });
  // Per wall particle, whether it is wet: a fluid neighbour stands at least as high as it,
  // less half a spacing (height along -g_s), or none of its fluid neighbours is on the free
  // surface (a lid). A dry wall particle (above the water beside it) is left out of the
  // projection, as air would be (the renormalised gradient is exact there as at any free
  // surface); the mirror would continue the hydrostatic field above the surface as a suction
  // that holds water on the wall (a film).
  wet_.assign(n, 0);
  const Real g_norm = norm(in.gravity_split);
  const VecD up = g_norm > 0 ? (-1.0 / g_norm) * in.gravity_split : VecD{};
  for_each_particle(n, [&](std::size_t w) {
      if (ps.kind[w] != ParticleKind::wall) return;
      bool level_or_below = g_norm == 0, beside_surface = false;
      for_each_neighbor(in.ctx, w, [&](std::size_t f, const VecD& r_wf, Real) {
        if (ps.kind[f] != ParticleKind::fluid) return;
        if (dot(-1.0 * r_wf, up) >= -0.5 * in.dx) level_or_below = true;
        if (ps.surface[f]) beside_surface = true;
      });
      wet_[w] = level_or_below || !beside_surface ? 1 : 0;
  });
  // The pressure of a free-surface particle: the hydrostatic pressure of the half spacing of
  // water between it and the surface along its outward normal n_s (the particle's volume
  // reaches dx / 2 beyond it), rho0 max(0, -g_s . n_s) dx / 2; 0 where the surface faces down
  // or sideways. Then still water carries rho0 g H at its bed, H the depth of the water's
  // volume, not of its top particles. n_s = -grad C / |grad C|, C = sum_j V0_j W_ij over
  // fluid and wet walls with the reference volumes V0_j = m_j / (n_j rho0) (the same for fluid
  // and wall particles of one lattice, so that a flat surface's normal is exactly vertical
  // beside a wall too).
  surface_p_.assign(n, 0.0);
  visit_kernel(in.kernel, [&](const auto& k) {
    for_each_particle(n, [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid || !ps.surface[i]) return;
      VecD grad_c{};
      for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real sc) {
        if (ps.kind[j] == ParticleKind::wall && !wet_[j]) return;
        grad_c += (ps.m[j] / (ps.n[j] * in.rho0) * k.F(r, sc)) * r_ij;
      });
      const Real len = norm(grad_c);
      if (len == 0) return;
      const VecD n_s = (-1.0 / len) * grad_c;
      surface_p_[i] = in.rho0 * std::max(0.0, -dot(in.gravity_split, n_s)) * 0.5 * in.dx;
    });
  });
  // Per slot, whether it has a zone's particle within its support (or is one): the interface
  // packing leaves the summation density a few per cent off n rho0 over the band, and the
  // particles within one more support see that in theirs (the density relaxation below keeps
  // out of both).
  near_zone_.assign(n, 0);
  const bool zones = std::any_of(ps.n.begin(), ps.n.end(), [](Real v) { return v < 1.0; });
  if (zones) {
    for_each_particle(n, [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid) return;
      bool near = ps.n[i] < 1.0;
      for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD&, Real) {
        if (ps.n[j] < 1.0) near = true;
      });
      near_zone_[i] = near ? 1 : 0;
    });
  }
  // The last step's pressure, for the surface rows' consistency term (build_system): none at
  // the start of a run, where every pressure is 0 (a checkpoint keeps ps.p, so that a resumed
  // run repeats the straight one).
  last_pressure_ = false;
  for (std::size_t i = 0; i < n && !last_pressure_; ++i)
    last_pressure_ = ps.kind[i] == ParticleKind::fluid && ps.p[i] != 0.0;
  detached_.assign(n, 0);
  closed_.assign(n, 0);
  build_system(ps, in);
  if (!singular_ && anchor_closed_components(ps, in)) build_system(ps, in);
}

bool PressureProjection::anchor_closed_components(const ParticleStore& ps,
                                                  const ProjectionInput& in) {
  // The components of the unknowns' graph (the matrix's pattern) that touch no free-surface
  // particle, where another one does: water cut off from the water with the free surface, a
  // blob beside a wall that the density test left unflagged (the wall particles fill its
  // kernel sums) or a sealed pocket. Its rows are a pure Neumann block: singular, with a
  // right-hand side it need not be consistent with, on which PCG cannot converge and
  // BoomerAMG's set-up can fail (the fine Liu dam break stopped so at 1.85 s). Its highest
  // particle holds a known pressure, 0, as the top of a drop: the block is then regular and
  // the rest of it carries the hydrostatic pressure below that particle.
  const Real g_norm = norm(in.gravity_split);
  const VecD up = g_norm > 0 ? (-1.0 / g_norm) * in.gravity_split : VecD{};
  const auto rows = static_cast<std::size_t>(A_.rows());
  std::vector<std::int32_t> component(rows, -1);
  std::vector<std::size_t> members, stack;
  bool detached = false;
  for (std::size_t seed = 0; seed < rows; ++seed) {
    if (component[seed] >= 0) continue;
    members.clear();
    stack.assign(1, seed);
    component[seed] = static_cast<std::int32_t>(seed);
    bool open = false;
    while (!stack.empty()) {
      const std::size_t r = stack.back();
      stack.pop_back();
      members.push_back(r);
      open = open || touches_surface_[r] != 0;
      using Row = Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator;
      for (Row it(A_, static_cast<Eigen::Index>(r)); it; ++it) {
        const auto c = static_cast<std::size_t>(it.col());
        if (component[c] >= 0) continue;
        component[c] = static_cast<std::int32_t>(seed);
        stack.push_back(c);
      }
    }
    if (open) continue;
    // Closed water has no pressure level to hold, and no film: its walls are not clamped
    // (PressureProjection::correct), as in a closed tank.
    for (const std::size_t r : members) closed_[slot_of_row_[r]] = 1;
    std::size_t top = members.front();
    for (const std::size_t r : members)
      if (dot(ps.r[slot_of_row_[r]], up) > dot(ps.r[slot_of_row_[top]], up)) top = r;
    detached_[slot_of_row_[top]] = 1;
    surface_p_[slot_of_row_[top]] = 0.0;
    detached = true;
  }
  return detached;
}

void PressureProjection::build_system(const ParticleStore& ps, const ProjectionInput& in) {
  const std::size_t n = ps.size();
  row_of_.assign(n, -1);
  slot_of_row_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (ps.kind[i] != ParticleKind::fluid || ps.surface[i] || detached_[i]) continue;
    row_of_[i] = static_cast<std::int32_t>(slot_of_row_.size());
    slot_of_row_.push_back(i);
  }
  const std::size_t rows = slot_of_row_.size();
  // Row sizes: the unknown neighbours and the diagonal.
  std::vector<Eigen::Index> start(rows + 1, 0);
  for_each_particle(rows, [&](std::size_t row) {
    Eigen::Index c = 1;
    for_each_neighbor(in.ctx, slot_of_row_[row], [&](std::size_t j, const VecD&, Real) {
      c += row_of_[j] >= 0 ? 1 : 0;
    });
    start[row + 1] = c;
  });
  for (std::size_t r = 1; r <= rows; ++r) start[r] += start[r - 1];
  const auto n_rows = static_cast<Eigen::Index>(rows);
  A_.resize(n_rows, n_rows);
  A_.resizeNonZeros(start.back());
  std::copy(start.begin(), start.end(), A_.outerIndexPtr());
  rhs_.resize(n_rows);
  volume_.resize(n_rows);
  touches_surface_.assign(rows, 0);
  std::vector<std::uint8_t>& touches_surface = touches_surface_;
  const std::vector<Real>& s = in.drag_scale;
  // The compression band beside a zone (see below), chosen once: none (infinite) with h
  // scaling against the point reference.
  const Real zone_band = in.kernel_reference       ? kKernelZoneCompressionBand
                         : in.ctx.scale != nullptr ? std::numeric_limits<Real>::infinity()
                                                   : kZoneCompressionBand;

  visit_kernel(in.kernel, [&](const auto& k) {
    for_each_particle(rows, [&](std::size_t row) {
      const std::size_t i = slot_of_row_[row];
      const Real V_i = volume_of(ps, i);
      const Real k_i = ps.n[i] * s[i];
      const Real phi_i = dot(in.gravity_split, ps.r[i]);
      auto* cols = A_.innerIndexPtr() + start[row];
      auto* vals = A_.valuePtr() + start[row];
      int e = 0;
      Real diag = 0, b = 0, known = 0;
      bool near_porous = ps.n[i] < 1.0, beside_wall = false;
      for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real sc) {
        const Real F = k.F(r, sc);
        const Real V_j = volume_of(ps, j);
        if (ps.n[j] < 1.0 || near_zone_[j]) near_porous = true;
        if (ps.kind[j] == ParticleKind::wall) {
          const Real c = V_j * 2.0 * k_i * F;
          if (wet_[j]) {
            beside_wall = true;
            // Only the wall's normal-acceleration term is left (the gravity parts of p_w and
            // of L_k phi cancel): c_iw (p_i - p_w) moved to the right-hand side.
            const Real a_n = normal_acceleration(in, rest_[i], s[i], ps.normal[j]);
            b += c * in.rho0 * a_n * dot(-1.0 * r_ij, ps.normal[j]);
          }
          return;  // a dry wall particle stands in the air: no neighbour
        }
        const Real k_j = ps.n[j] * s[j];
        const Real c = V_j * (k_i + k_j) * F;  // <= 0
        // rho0 L_k phi and (rho0 / dt) D(n v*_rest).
        const Real phi_j = dot(in.gravity_split, ps.r[j]);
        b += in.rho0 * c * (phi_i - phi_j);
        b += (in.rho0 / in.dt) * V_j *
             dot(ps.n[j] * rest_[j] - ps.n[i] * rest_[i], F * r_ij);
        // -V_i L_k p: diagonal -V_i c, off-diagonal V_i c.
        diag -= V_i * c;
        if (row_of_[j] >= 0) {
          cols[e] = row_of_[j];
          vals[e] = V_i * c;
          ++e;
        } else {
          touches_surface[row] = 1;  // a free-surface neighbour: its known p_j to the right
          known += V_i * c * surface_p_[j];
        }
      });
      // Beside the free surface the kernel's support is cut by the air, and L_k is not exact
      // for a linear field there: L_k q = 2 k_i a . grad q, a = sum_j V_j grad W_ij over the
      // fluid neighbours, while the corrector's renormalised gradient and the difference
      // divergence see none of it. The velocity the projection leaves then keeps a divergence
      // 2 k_i a . grad q dt / rho0 (q = p - rho0 phi, the moving water's pressure), which the
      // next step removes: a part of the surface's restoring pressure acts a step late, as in
      // an explicit step, and the standing wave grew by a part first order in dt (1.7 % a period
      // at dt = 4 ms). The term is subtracted from L_k at the rows beside the surface, with the
      // gradient of the last step's q (the matrix stays symmetric): the left divergence is of
      // the change of q over a step. Still water has grad q = 0 (the renormalised gradient is
      // exact for p = rho0 (phi - phi_s)) and keeps its balance. Not beside a zone or a wall,
      // whose rows have sums of their own (the walls' mirror pressures fill the support).
      if (touches_surface[row] && last_pressure_ && !near_porous && !beside_wall) {
        VecD a{}, grad_q{};
        SymMat2 B;
        for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real sc) {
          if (ps.kind[j] != ParticleKind::fluid) return;
          const Real F = k.F(r, sc);
          const Real V_j = volume_of(ps, j);
          a += (V_j * F) * r_ij;
          grad_q += (V_j * (ps.p[j] - ps.p[i]) * F) * r_ij;
          add_renormalisation_pair(B, V_j, F, r_ij);
        });
        if (renormalisable(B))
          b += 2.0 * k_i * dot(a, B.solve(grad_q) - in.rho0 * in.gravity_split);
      }
      cols[e] = static_cast<int>(row);
      vals[e] = diag;
      ++e;
      sort_row_by_column(cols, vals, e);
      // The summation density's drift beyond a band relaxes back: the density-invariant source
      // of Shao & Lo (2003) at the fraction kDensityRelaxation, on the part beyond the band
      // only. The divergence source alone lets the water drift: a film down a slope expanded
      // by 0.6 % in 2.5 viscous times, the bed rows of a current compressed by 0.8 % in 30 s,
      // particles driven into one another at an impact. Compression beyond kCompressionBand
      // anywhere; expansion beyond kExpansionBand only where no free-surface particle is a
      // neighbour (below the surface rho* falls short by the kernel's truncation, no error of
      // the water). Within two supports of a zone (near_porous) the reference is n_ref rho0 and
      // only compression beyond kZoneCompressionBand counts: a zone's lattice (spacing
      // dx / sqrt(n)) and its band have summation densities of their own, which the interface
      // packing leaves a few per cent off, seen up to a support farther. With h scaling
      // (ctx.scale) only against the kernel reference: against n itself (the point reference)
      // particles laid at n / dx^2 sum to well above n rho0 just inside a face, as the kernel is
      // wider than the interface layer, and the relaxation drove the rows below the top face of
      // the n = 0.125 still block (StillBlock test) to rho* = 1.5 n rho0 at 12 s; without it they
      // stay below 1.29 over 20 s. The source is n_i rho0 err / dt^2: D(n v) = n div v in a
      // zone.
      Real err = 0;
      if (!near_porous) {
        const Real eps = ps.rho[i] / in.rho0 - 1.0;
        if (eps > kCompressionBand) {
          err = eps - kCompressionBand;
        } else if (eps < -kExpansionBand && !touches_surface[row]) {
          err = eps + kExpansionBand;
        }
      } else {
        const Real eps = ps.rho[i] / (ps.n_ref[i] * in.rho0) - 1.0;
        if (eps > zone_band)
          err = (kZoneDensityRelaxation / kDensityRelaxation) * (eps - zone_band);
      }
      if (err != 0.0) b -= kDensityRelaxation * ps.n[i] * in.rho0 * err / (in.dt * in.dt);
      // -V_i L_k p = -V_i b.
      rhs_[static_cast<Eigen::Index>(row)] = -V_i * b - known;
      volume_[static_cast<Eigen::Index>(row)] = V_i;
    });
  });
  singular_ = rows > 0 && std::none_of(touches_surface.begin(), touches_surface.end(),
                                       [](std::uint8_t v) { return v != 0; });
}

template <class K>
VecD PressureProjection::self_coupling_term(const K& k, const ParticleStore& ps,
                                            const ProjectionInput& in, std::size_t i,
                                            const VecD& grad_i, const SymMat2& B,
                                            bool renormalised) const {
  // a = sum_j V_j grad_i W_ij over the fluid neighbours, the part of D(n v) that particle i's
  // own velocity carries (-n_i v_i . a), and w its wet walls' part (+n_i v_i . w, the mirror's
  // normal acceleration); p_bar, the fluid neighbours' pressures carried to r_i along grad_i.
  VecD a{}, w{};
  Real p_bar = 0, weight = 0;
  for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real sc) {
    const Real V_j = volume_of(ps, j);
    const Real F = k.F(r, sc);
    if (ps.kind[j] == ParticleKind::wall) {
      if (wet_[j]) w += (2.0 * V_j * F * dot(-1.0 * r_ij, ps.normal[j])) * ps.normal[j];
      return;
    }
    a += (V_j * F) * r_ij;
    const Real W = V_j * k.W(r, sc);
    p_bar += W * (ps.p[j] + dot(grad_i, r_ij));
    weight += W;
  });
  if (weight == 0) return VecD{};
  p_bar /= weight;
  // The difference gradient couples p_i to particle i with -B^-1 a, the source couples v_i to
  // p_i with -a + w: the same sign wherever a is not balanced by the walls. The corrected
  // pressure gradient then pushes particle i along its own divergence's direction: the
  // correction adds to the velocity it should remove, by about a . B^-1 a / |L_ii| a step.
  // Where the kernel sum is lopsided inside the water (a zone's face, the interface packing's
  // uneven rows) an odd-even mode of the face rows, invisible to the difference divergence of a
  // symmetric lattice, then grew from round-off by 4-5 % a step (the verification flume's still
  // block at dx = 0.01 m: e-fold every 24 steps, at dt and at dt / 2, up to 0.36 m/s at 1 s).
  // The part of p_i off its neighbours' linear fit, p_i - p_bar, is given the coupling that the
  // adjoint of the source has, -(-a + w), instead (the sum form's self term): for that part
  // the correction is the negative adjoint of the divergence, and removes such a mode. A
  // linear field has p_i = p_bar: still water keeps its exact balance.
  const VecD difference_self = renormalised ? B.solve(a) : a;
  return (ps.p[i] - p_bar) * (a + difference_self - w);
}

void PressureProjection::correct(ParticleStore& ps, const ProjectionInput& in) const {
  const std::vector<Real>& s = in.drag_scale;
  std::vector<VecD> grad(ps.size());
  visit_kernel(in.kernel, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid) return;
      VecD g{};
      SymMat2 B;
      const Real p_i = ps.p[i];
      for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real sc) {
        const Real F = k.F(r, sc);
        const Real V_j = volume_of(ps, j);
        Real dp;
        if (ps.kind[j] == ParticleKind::wall) {
          if (!wet_[j]) return;  // in the air: no neighbour
          const Real a_n = normal_acceleration(in, rest_[i], s[i], ps.normal[j]);
          dp = wall_mirror_jump(in, ps.normal[j], r_ij, a_n);
          // With a free surface, p_w >= 0: a wall holds no suction, where air could enter
          // (closed water has no pressure level, and no film to hold).
          if (!singular_ && !closed_[i]) dp = std::max(-p_i, dp);
        } else {
          dp = ps.p[j] - p_i;
        }
        g += (V_j * dp * F) * r_ij;
        add_renormalisation_pair(B, V_j, F, r_ij);
      });
      // Renormalise where B's smaller eigenvalue is above 0.1 (not for a nearly isolated
      // particle or a line of them, where B^-1 would amplify the noise). No test on the ratio
      // of its eigenvalues: beside the foot of a block at n = 0.349, where the zone's lattice
      // meets the dx lattice and the bed, B has eigenvalues 0.19 and 0.82, and the gradient left
      // unrenormalised there (a ratio test of 1/4) missed the hydrostatic balance by 80 % and set
      // still water moving at 0.03 m/s in the first step. B is near I in clear water and near
      // n I in a zone's interface band, whose particles carry m = n rho0 dx^2 (the packing), so
      // the threshold on size stays below the least porosity the loader admits with h_scaling.
      const bool renormalised = renormalisable(B);
      if (renormalised) g = B.solve(g);
      // Not beside the free surface (an unknown with a surface neighbour) away from a zone:
      // there a is the kernel's truncation and p_i - p_bar the curvature of the moving water's
      // pressure, and the term pushed the surface rows (the 60 m flume's jet behind its block
      // lost about a quarter of its surface flags and threw water out of the domain at
      // 57.6 s). Beside a zone it stays on at the surface too (the Liu dam break's water keeps
      // its volume within 0.2 % with it there, not without).
      const std::int32_t row = row_of_[i];
      const bool coupled = row >= 0 && (touches_surface_[static_cast<std::size_t>(row)] == 0 ||
                                        near_zone_[i] != 0);
      grad[i] = coupled ? g + self_coupling_term(k, ps, in, i, g, B, renormalised) : g;
    });
  });
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] != ParticleKind::fluid) return;
    ps.u[i] -= (in.dt * s[i] / in.rho0) * grad[i];
    ps.grad_p[i] = grad[i];
  });
  // A free-surface particle holds a known pressure, so the projection does not tie its
  // velocity to the water below it: a surface particle raised above its neighbours raises the
  // pressure under it and is pushed on (an odd-even mode of the surface row that grows by e in
  // about a second in still water). Its velocity relaxes toward the kernel mean of its fluid
  // neighbours' by the fraction kSurfaceFilter a step; a smooth surface motion (a wave, a
  // jet) is its neighbours' own and keeps it.
  std::vector<VecD> mean(ps.size());
  visit_kernel(in.kernel, [&](const auto& k) {
    for_each_particle(ps.size(), [&](std::size_t i) {
      if (ps.kind[i] != ParticleKind::fluid || !ps.surface[i]) return;
      VecD sum = k.W(0.0, in.ctx.s(i)) * ps.u[i];
      Real wsum = k.W(0.0, in.ctx.s(i));
      for_each_neighbor(in.ctx, i, [&](std::size_t j, const VecD&, Real r, Real sc) {
        if (ps.kind[j] != ParticleKind::fluid) return;
        const Real W = k.W(r, sc);
        sum += W * ps.u[j];
        wsum += W;
      });
      mean[i] = sum / wsum;
    });
  });
  for_each_particle(ps.size(), [&](std::size_t i) {
    if (ps.kind[i] == ParticleKind::fluid && ps.surface[i])
      ps.u[i] += kSurfaceFilter * (mean[i] - ps.u[i]);
  });
}

ProjectionResult PressureProjection::project(ParticleStore& ps, const ProjectionInput& in) {
  assemble(ps, in);
  const auto rows = static_cast<Eigen::Index>(slot_of_row_.size());
  x_.resize(rows);
  row_ids_.resize(slot_of_row_.size());
  for (Eigen::Index r = 0; r < rows; ++r) {
    const std::size_t i = slot_of_row_[static_cast<std::size_t>(r)];
    x_[r] = ps.p[i];  // warm start
    row_ids_[static_cast<std::size_t>(r)] = ps.id[i];
  }
  ProjectionResult res;
  // The V-scaled matrix is symmetric: its left null vector (singular case) is the constant.
  res.solve = solver_.solve(A_, rhs_, singular_, nullptr, true, x_, &row_ids_);
  res.unknowns = slot_of_row_.size();
  res.singular = singular_;
  if (!res.solve.converged) return res;  // the caller names the failure (ps.p untouched)
  for_each_particle(ps.size(), [&](std::size_t i) {
    ps.p[i] = row_of_[i] >= 0 ? x_[row_of_[i]] : surface_p_[i];
  });
  correct(ps, in);
  // Wall pressures for output and probes: the mean mirror pressure of the fluid neighbours.
  visit_kernel(in.kernel, [&](const auto& k) {
    std::vector<Real> pw(ps.size(), 0.0);
    for_each_particle(ps.size(), [&](std::size_t w) {
      if (ps.kind[w] != ParticleKind::wall) return;
      Real sum = 0, wsum = 0;
      for_each_neighbor(in.ctx, w, [&](std::size_t i, const VecD& r_wi, Real r, Real sc) {
        if (ps.kind[i] != ParticleKind::fluid) return;
        const Real W = k.W(r, sc);
        const Real a_n = normal_acceleration(in, rest_[i], in.drag_scale[i], ps.normal[w]);
        const Real jump = wall_mirror_jump(in, ps.normal[w], -1.0 * r_wi, a_n);
        const bool clamped = !singular_ && !closed_[i];
        sum += W * (wet_[w] ? (clamped ? std::max(0.0, ps.p[i] + jump) : ps.p[i] + jump) : 0.0);
        wsum += W;
      });
      pw[w] = wsum > 0 ? sum / wsum : 0.0;
    });
    for_each_particle(ps.size(), [&](std::size_t w) {
      if (ps.kind[w] == ParticleKind::wall) ps.p[w] = pw[w];
    });
  });
  return res;
}

}  // namespace porosph
