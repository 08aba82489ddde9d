#pragma once
// Turning the case's regions into particles: lattice filling of boxes and polygons, tank walls.

#include <vector>

#include "porosph/io/case_spec.hpp"

namespace porosph {

/// True if p lies inside the shape (boundary counts as inside for boxes).
[[nodiscard]] bool shape_contains(const Shape& s, const Vec2& p);

/// Axis-aligned bounds of a shape.
[[nodiscard]] BoxShape shape_bounds(const Shape& s);

/// Lattice points lo + (i + 1/2, j + 1/2) spacing inside the shape, lo its lower bound.
[[nodiscard]] std::vector<Vec2> fill_shape(const Shape& s, Real spacing);

/// Wall particle positions of a walls[] entry: a filled solid region, or the layers of a tank
/// laid outside its inner rectangle on the chosen sides.
[[nodiscard]] std::vector<Vec2> wall_positions(const WallRegionSpec& w, Real dx, int layers);

/// Gravity rotated toward +x by the channel slope angle atan(S).
[[nodiscard]] Vec2 tilted_gravity(const Vec2& g, Real slope);

}  // namespace porosph
