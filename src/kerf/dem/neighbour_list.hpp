#pragma once
// Verlet neighbour list on a cell grid, periodic along z (MODEL.md 9, 4): candidate pairs of
// grains, and of grains with large bodies (wire pieces, ingot elements), within a skin.
// The narrow phase (exact polyhedron overlap) runs only on these pairs; the list is reused
// until some body has moved far enough that a pair outside it could have come into contact.
//
// Cells are at least (largest grain diameter + skin) wide, so a pair closer than
// r_a + r_b + skin always lies in adjacent cells, whatever the size range (F400 grains of
// 32 um next to 1 um debris). x and y are bounded by the grains at build time; z is periodic
// with period L. Output order is deterministic (sorted), independent of the cell layout.
// Precondition: L >= 2 (2 r_max + skin), so that at most one periodic image of a grain
// is within reach of another (the minimum image is then the only candidate).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "kerf/dem/periodic.hpp"
#include "kerf/geom/vec.hpp"

namespace kerf::dem {

/// A candidate pair. The z image of b used for the pair is z_b + shiftB * L.
struct NeighbourPair {
  std::uint32_t a, b;
  std::int8_t shiftB;
  friend bool operator==(const NeighbourPair&, const NeighbourPair&) = default;
};

/// A large body for the broad phase: its world AABB. spansZ: it covers the whole period
/// along z (a wire or ingot piece that is not split along the wire), so z is ignored and
/// the shift is 0; otherwise all periodic images in z are considered.
struct LargeBody {
  Vec3 aabbMin, aabbMax;
  bool spansZ;
};

// Minimum image of dz = z_b - z_a and the shift of b that gives it. With both z in [0, L)
// dz is in (-L, L) and one branch does it; other inputs take the general formula.
inline double nearestImageDz(double dz, double L, std::int8_t& shift) {
  const double half = 0.5 * L;
  if (dz >= -half && dz < half) {
    shift = 0;
    return dz;
  }
  if (dz >= half && dz < 1.5 * L) {
    shift = -1;
    return dz - L;
  }
  if (dz < -half && dz >= -1.5 * L) {
    shift = 1;
    return dz + L;
  }
  const double m = minimumImage(dz, L);
  shift = static_cast<std::int8_t>(std::lround((m - dz) / L));
  return m;
}

class NeighbourList {
 public:
  void configure(double skin, double periodLengthZ);

  /// grainPos: centres with z in [0, L); grainRadius: bounding-sphere radii.
  void build(std::span<const Vec3> grainPos, std::span<const double> grainRadius,
             std::span<const LargeBody> large);

  /// True if a pair that is not in the list could now be within contact range: some grain
  /// moved more than skin/2 since build (minimum image in z), or the largest large-body
  /// displacement plus the largest grain displacement exceeds skin/2. Also true before the
  /// first build and when the number of grains changed.
  bool needsRebuild(std::span<const Vec3> grainPos, double largeBodyMaxDisplacement) const;
  /// The same decision from the largest squared grain displacement since the build, as
  /// displacementSq() gives it per grain (a caller that visits the grains anyway, such as the
  /// drift pass, takes the maximum there). Valid only while canTrack(n).
  bool needsRebuildFrom(double maxDisplacementSq, double largeBodyMaxDisplacement) const;
  /// Whether displacementSq() may be used for n grains: built, with n grains.
  bool canTrack(std::size_t n) const { return built_ && posAtBuild_.size() == n; }
  /// Squared distance (minimum image in z) of grain i at p from its position at the build.
  double displacementSq(std::size_t i, const Vec3& p) const {
    const Vec3& q = posAtBuild_[i];
    const double dx = p.x() - q.x(), dy = p.y() - q.y();
    std::int8_t shift = 0;  // unused: only the distance matters
    const double dz = nearestImageDz(p.z() - q.z(), periodLength_, shift);  // a wrap moved little
    return dx * dx + dy * dy + dz * dz;
  }

  /// Grain-grain pairs, a < b, sorted by (a, b): centre distance (minimum image in z)
  /// < r_a + r_b + skin. shiftB makes b's image the nearest one to a.
  std::span<const NeighbourPair> grainPairs() const { return grainPairs_; }
  /// Grain-large pairs, a = grain, b = large-body index, sorted by (a, b, shiftB): the
  /// sphere (r_a + skin) at the grain's centre overlaps the AABB shifted by shiftB * L.
  std::span<const NeighbourPair> largePairs() const { return largePairs_; }

  std::size_t rebuildCount() const { return rebuildCount_; }
  double skin() const { return skin_; }
  double periodLength() const { return periodLength_; }
  /// Cells along x, y, z of the last build (diagnostics and tests).
  std::array<int, 3> gridDims() const { return {nx_, ny_, nz_}; }

 private:
  int cellIndexX(double x) const;
  int cellIndexY(double y) const;
  int cellIndexZ(double z) const;
  void buildGrainPairs(std::span<const Vec3> pos, std::span<const double> radius);
  void buildLargePairs(std::span<const Vec3> pos, std::span<const double> radius,
                       std::span<const LargeBody> large);

  double skin_ = 0.0;
  double periodLength_ = 1.0;
  std::size_t rebuildCount_ = 0;
  bool built_ = false;

  // Grid of the last build.
  double x0_ = 0.0, y0_ = 0.0;
  double wx_ = 1.0, wy_ = 1.0, wz_ = 1.0;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  double maxRadius_ = 0.0;

  // Reused buffers (no allocation once their sizes have settled).
  std::vector<Vec3> posAtBuild_;
  std::vector<std::uint32_t> cellOfGrain_;
  std::vector<std::uint32_t> cellStart_;  // size cells + 1 (counting sort)
  std::vector<std::uint32_t> cellGrains_;
  std::vector<NeighbourPair> grainPairs_;
  std::vector<NeighbourPair> largePairs_;
};

}  // namespace kerf::dem
