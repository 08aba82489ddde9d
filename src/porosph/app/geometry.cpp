#include "porosph/app/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace porosph {

namespace {

/// Even-odd rule point-in-polygon test.
bool polygon_contains(const PolygonShape& poly, const Vec2& p) {
  bool inside = false;
  const auto& v = poly.vertices;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    const bool crosses = (v[i][1] > p[1]) != (v[j][1] > p[1]);
    if (crosses &&
        p[0] < (v[j][0] - v[i][0]) * (p[1] - v[i][1]) / (v[j][1] - v[i][1]) + v[i][0])
      inside = !inside;
  }
  return inside;
}

/// Number of lattice cells of size `spacing` that fit in `length` (tolerant to round-off).
long cells_along(Real length, Real spacing) {
  return std::max(0L, static_cast<long>(std::floor(length / spacing + 1e-9)));
}

}  // namespace

bool shape_contains(const Shape& s, const Vec2& p) {
  if (const auto* b = std::get_if<BoxShape>(&s))
    return p[0] >= b->lo[0] && p[0] <= b->hi[0] && p[1] >= b->lo[1] && p[1] <= b->hi[1];
  return polygon_contains(std::get<PolygonShape>(s), p);
}

BoxShape shape_bounds(const Shape& s) {
  if (const auto* b = std::get_if<BoxShape>(&s)) return *b;
  const auto& v = std::get<PolygonShape>(s).vertices;
  BoxShape box{v.front(), v.front()};
  for (const auto& q : v) {
    for (int k = 0; k < 2; ++k) {
      box.lo[k] = std::min(box.lo[k], q[k]);
      box.hi[k] = std::max(box.hi[k], q[k]);
    }
  }
  return box;
}

std::vector<Vec2> fill_shape(const Shape& s, Real spacing) {
  const BoxShape b = shape_bounds(s);
  const long nx = cells_along(b.hi[0] - b.lo[0], spacing);
  const long ny = cells_along(b.hi[1] - b.lo[1], spacing);
  std::vector<Vec2> pts;
  pts.reserve(static_cast<std::size_t>(nx * ny));
  for (long j = 0; j < ny; ++j) {
    for (long i = 0; i < nx; ++i) {
      const Vec2 p{{b.lo[0] + (static_cast<Real>(i) + 0.5) * spacing,
                    b.lo[1] + (static_cast<Real>(j) + 0.5) * spacing}};
      if (std::holds_alternative<BoxShape>(s) || shape_contains(s, p)) pts.push_back(p);
    }
  }
  return pts;
}

std::vector<Vec2> wall_positions(const WallRegionSpec& w, Real dx, int layers) {
  if (w.kind == WallKind::solid) return fill_shape(w.shape, dx);
  const BoxShape in = std::get<BoxShape>(w.shape);
  const Real t = dx * layers;
  const Real xl = in.lo[0] - (w.left ? t : 0.0);
  const Real xr = in.hi[0] + (w.right ? t : 0.0);
  std::vector<BoxShape> boxes;
  if (w.bottom) boxes.push_back({{{xl, in.lo[1] - t}}, {{xr, in.lo[1]}}});
  if (w.top) boxes.push_back({{{xl, in.hi[1]}}, {{xr, in.hi[1] + t}}});
  if (w.left) boxes.push_back({{{in.lo[0] - t, in.lo[1]}}, {{in.lo[0], in.hi[1]}}});
  if (w.right) boxes.push_back({{{in.hi[0], in.lo[1]}}, {{in.hi[0] + t, in.hi[1]}}});
  std::vector<Vec2> pts;
  for (const auto& b : boxes) {
    const auto part = fill_shape(b, dx);
    pts.insert(pts.end(), part.begin(), part.end());
  }
  return pts;
}

Vec2 tilted_gravity(const Vec2& g, Real slope) {
  const Real th = std::atan(slope);
  const Real c = std::cos(th), s = std::sin(th);
  return Vec2{{g[0] * c - g[1] * s, g[0] * s + g[1] * c}};
}

}  // namespace porosph
