#include "porosph/physics/porosity_reference.hpp"

#include <algorithm>
#include <cmath>

#include <limits>

#include "porosph/operators/sph_operators.hpp"

namespace porosph {

namespace {

/// y moved into the domain along its periodic axes.
Vec2 wrapped(const Vec2& y, const PorosityFieldParams& fp) {
  Vec2 w = y;
  for (int k = 0; k < 2; ++k) {
    if (!fp.periodic[static_cast<std::size_t>(k)]) continue;
    const Real len = fp.hi[k] - fp.lo[k];
    w[k] = fp.lo[k] + std::fmod(std::fmod(y[k] - fp.lo[k], len) + len, len);
  }
  return w;
}

}  // namespace

KernelPorosity::KernelPorosity(const std::vector<PorousZone>& zones, const PorosityFieldParams& fp,
                               const Kernel& kernel, Real dx, bool h_scaled)
    : step_(dx / 8.0), fp_(fp) {
  fp_.kernel_reference.reset();
  Real n_min = 1.0;
  for (const PorousZone& z : zones) n_min = std::min(n_min, z.porosity);
  const Real s_max = h_scaled ? 1.0 / std::sqrt(n_min) : 1.0;
  const Real h = kernel_h(kernel);
  const Real support = kernel_support(kernel);
  const Real reach = support * s_max;  // the widest pair support
  // The quadrature runs on every q-th node of the porosity grid, at most an eighth of the
  // narrowest pair's smoothing length apart: h (1 + s_x) / 2 with h_scaling, h without.
  const auto stride = [&](Real s_x) {
    const Real h_pair = h_scaled ? 0.5 * h * (1.0 + s_x) : h;
    return std::max(1, static_cast<int>(std::floor(h_pair / (8.0 * step_))));
  };
  const Real far = fp.half_width + reach;  // beyond this distance from an outline n_ref = n
  visit_kernel(kernel, [&](const auto& k) {
    for (const PorousZone& z : zones) {
      if (z.porosity >= 1.0 || z.outline.vertices.size() < 3) continue;
      Vec2 blo = z.outline.vertices.front(), bhi = blo;
      for (const Vec2& v : z.outline.vertices)
        for (int a = 0; a < 2; ++a) {
          blo[a] = std::min(blo[a], v[a]);
          bhi[a] = std::max(bhi[a], v[a]);
        }
      Table t;
      // Over the zone and `far` around it, within the domain along its walled axes (no
      // particle stands outside it).
      const Real margin = far + 2.0 * step_;
      Vec2 tlo{blo[0] - margin, blo[1] - margin}, thi{bhi[0] + margin, bhi[1] + margin};
      for (int a = 0; a < 2; ++a) {
        if (fp.periodic[static_cast<std::size_t>(a)]) continue;
        tlo[a] = std::max(tlo[a], fp.lo[a] - 2.0 * step_);
        thi[a] = std::min(thi[a], fp.hi[a] + 2.0 * step_);
      }
      if (!(thi[0] > tlo[0] && thi[1] > tlo[1])) continue;
      // Nodes a whole number of steps from the zone's corner: a box's layer edges, where n
      // (and with h_scaling s) has a kink, then lie on nodes, not inside a bilinear cell.
      for (int a = 0; a < 2; ++a) tlo[a] = blo[a] - std::ceil((blo[a] - tlo[a]) / step_) * step_;
      t.lo = tlo;
      t.nx = static_cast<int>(std::ceil((thi[0] - tlo[0]) / step_)) + 1;
      t.ny = static_cast<int>(std::ceil((thi[1] - tlo[1]) / step_)) + 1;
      // n on the table's nodes and `pad` nodes beyond, for the quadrature.
      const int pad = static_cast<int>(std::ceil(reach / step_)) + stride(s_max) + 1;
      const int gx = t.nx + 2 * pad, gy = t.ny + 2 * pad;
      std::vector<Real> n(static_cast<std::size_t>(gx) * static_cast<std::size_t>(gy));
      for_each_particle(static_cast<std::size_t>(gy), [&](std::size_t jy) {
        for (int ix = 0; ix < gx; ++ix) {
          const Vec2 y{t.lo[0] + (ix - pad) * step_, t.lo[1] + (static_cast<int>(jy) - pad) * step_};
          n[jy * static_cast<std::size_t>(gx) + static_cast<std::size_t>(ix)] =
              porosity_at(zones, wrapped(y, fp_), fp_).n;
        }
      });
      t.value.assign(static_cast<std::size_t>(t.nx) * static_cast<std::size_t>(t.ny), 1.0);
      for_each_particle(static_cast<std::size_t>(t.ny), [&](std::size_t jy) {
        for (int ix = 0; ix < t.nx; ++ix) {
          const std::size_t c = (jy + static_cast<std::size_t>(pad)) * static_cast<std::size_t>(gx) +
                                static_cast<std::size_t>(ix + pad);
          const Real n_x = n[c];
          Real& out = t.value[jy * static_cast<std::size_t>(t.nx) + static_cast<std::size_t>(ix)];
          const Vec2 x{t.lo[0] + ix * step_, t.lo[1] + static_cast<int>(jy) * step_};
          Real d = std::numeric_limits<Real>::infinity();
          for (const PorousZone& o : zones)
            if (o.porosity < 1.0)
              d = std::min(d, std::abs(signed_distance(o.outline, wrapped(x, fp_), fp_)));
          if (d >= far) {
            out = n_x;
            continue;
          }
          const Real s_x = h_scaled ? 1.0 / std::sqrt(n_x) : 1.0;
          const int q = stride(s_x);
          const Real eps = q * step_;
          // The widest pair of x: support (s_x + s_max) / 2.
          const Real reach_x = h_scaled ? 0.5 * support * (s_x + s_max) : support;
          const int rq = static_cast<int>(std::ceil(reach_x / eps));
          Real num = 0, den = 0;
          for (int b = -rq; b <= rq; ++b)
            for (int a = -rq; a <= rq; ++a) {
              const Real r = eps * std::sqrt(static_cast<Real>(a * a + b * b));
              if (r >= reach_x) continue;
              const auto at = static_cast<std::ptrdiff_t>(c) +
                              static_cast<std::ptrdiff_t>(q) * (b * gx + a);
              const Real n_y = n[static_cast<std::size_t>(at)];
              const Real s_xy = h_scaled ? 0.5 * (s_x + 1.0 / std::sqrt(n_y)) : 1.0;
              num += n_y * k.W(r, s_xy);
              den += k.W(r, s_x);
            }
          out = den > 0 ? num / den : n_x;
        }
      });
      tables_.push_back(std::move(t));
    }
  });
}

bool KernelPorosity::lookup(const Table& t, const Vec2& x, Real& out) const {
  const Real fx = (x[0] - t.lo[0]) / step_, fy = (x[1] - t.lo[1]) / step_;
  if (!(fx >= 0 && fy >= 0 && fx < t.nx - 1 && fy < t.ny - 1)) return false;
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  const Real ax = fx - ix, ay = fy - iy;
  const auto v = [&](int i, int j) {
    return t.value[static_cast<std::size_t>(j) * static_cast<std::size_t>(t.nx) +
                   static_cast<std::size_t>(i)];
  };
  out = (1 - ay) * ((1 - ax) * v(ix, iy) + ax * v(ix + 1, iy)) +
        ay * ((1 - ax) * v(ix, iy + 1) + ax * v(ix + 1, iy + 1));
  return true;
}

Real KernelPorosity::at(const Vec2& x, Real point) const {
  Real out = point;
  for (const Table& t : tables_) {
    if (lookup(t, x, out)) return out;
    // The zone's image across a periodic boundary.
    for (int k = 0; k < 2; ++k) {
      if (!fp_.periodic[static_cast<std::size_t>(k)]) continue;
      const Real len = fp_.hi[k] - fp_.lo[k];
      for (const Real sh : {-len, len}) {
        Vec2 y = x;
        y[k] += sh;
        if (lookup(t, y, out)) return out;
      }
    }
  }
  return point;
}

}  // namespace porosph
