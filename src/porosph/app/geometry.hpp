#pragma once
// Turning the case's regions into particles: lattice filling of boxes and polygons, tank walls.

#include <filesystem>
#include <vector>

#include "porosph/io/case_spec.hpp"

namespace porosph {

/// True if p lies inside the shape (boundary counts as inside for boxes).
[[nodiscard]] bool shape_contains(const Shape& s, const Vec2& p);

/// Axis-aligned bounds of a shape.
[[nodiscard]] BoxShape shape_bounds(const Shape& s);

/// Lattice points lo + (i + 1/2, j + 1/2) spacing inside the shape, lo its lower bound.
[[nodiscard]] std::vector<Vec2> fill_shape(const Shape& s, Real spacing);

/// A wall particle: its position and the unit normal of the wall face it belongs to, pointing
/// out of the solid (into the fluid side).
struct WallPoint {
  Vec2 x;
  Vec2 normal;
};

/// Wall particles of a walls[] entry: a filled solid region (normal of the nearest face), or the
/// layers of a tank laid outside its inner rectangle on the chosen sides (normal toward the
/// inside of the tank; corner blocks get the diagonal). Box or polygon edges on the domain
/// boundary along a periodic axis are seams, not faces, and give no normal.
[[nodiscard]] std::vector<WallPoint> wall_particles(const WallRegionSpec& w, Real dx, int layers,
                                                    const DomainSpec& domain);

/// Writes the outlines of the case's porous zones as closed VTK polylines (PolyData .vtp), one
/// cell per zone, with the cell data zone (index), porosity, kp [m^2] and cf [-], so that
/// ParaView shows the zones over the particles. Writes nothing if the case has no zone.
/// Throws IoError on a write failure.
void write_porous_zones_vtp(const std::filesystem::path& file, const CaseSpec& spec);

/// Gravity rotated toward +x by the channel slope angle atan(S).
[[nodiscard]] Vec2 tilted_gravity(const Vec2& g, Real slope);

}  // namespace porosph
