#pragma once
// The slurry's inflow ahead of the wire (grains.inflow_fill, docs/MODEL.md 5 "Slurry
// renewal"): the gap ahead of the wire's centre, split into equal angles seen from the wire,
// is kept at the inflow's grain volume fraction by moving grains from behind the wire into
// the angles that hold too few. What this module measures (the ray to the profile, the gap
// and grain volume per angle) is geometry only; the moving is SawingProcess's.
#include <cmath>
#include <span>
#include <vector>

#include "kerf/dem/grain_store.hpp"
#include "kerf/geom/vec.hpp"

namespace kerf::saw {

/// The half-plane ahead of the wire's centre (y >= wire y) in `grains.inflow_sectors` equal
/// angles of 180 / sectors degrees, sector 0 starting at +x. The default, 8: 22.5 degrees,
/// about three of the paper's 25 front partitions, so that a sector holds ten or more grains
/// at the paper's density; 25 gives one sector per front partition of the initial kerf.
inline constexpr int kInflowSectors = 8;
inline double inflowSectorAngle(int sectors) {
  return M_PI / sectors;
}  // [rad]

/// Distance from `origin` along the direction `theta` [rad] to the first crossing of the
/// polyline `v` (the profile, flank end to flank end); +infinity when the ray misses it.
double rayToProfile(std::span<const Vec2> v, const Vec2& origin, double theta);

/// The sector of a point ahead of the wire's centre, or -1 behind it (y < wire y).
int inflowSector(const Vec2& p, const Vec2& wireCentre, int sectors = kInflowSectors);

/// Per sector: the gap's volume between the wire (a circle of `wireRadius`) and the profile
/// over the period `length`, and the volume of the grains whose centres lie in it [m^3];
/// the widest gap along the sector's sample rays [m].
struct SectorFill {
  std::vector<double> gap, grains, widest;
};
SectorFill sectorFill(std::span<const Vec2> profile, const Vec2& wireCentre, double wireRadius,
                      double length, const dem::GrainStore& grains, int sectors = kInflowSectors);

/// A grain's volume from its mass and material [m^3].
double grainVolume(const dem::GrainStore& grains, std::size_t i);

}  // namespace kerf::saw
