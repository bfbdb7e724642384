#include "kerf/dem/neighbour_list.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "kerf/dem/periodic.hpp"

namespace kerf::dem {
namespace {

// floor(v) clamped to [lo, hi] before the conversion, so that huge or infinite AABB
// coordinates cannot overflow the int.
int clampedFloor(double v, int lo, int hi) {
  const double f = std::floor(v);
  if (!(f > lo)) return lo;  // also catches NaN
  if (f > hi) return hi;
  return static_cast<int>(f);
}

// Squared distance from p to the box [lo, hi] in the given dimensions.
double boxDistanceSq(const Vec3& p, const Vec3& lo, const Vec3& hi, int dims) {
  double d2 = 0.0;
  for (int k = 0; k < dims; ++k) {
    const double below = lo[k] - p[k];
    const double above = p[k] - hi[k];
    const double d = std::max({below, above, 0.0});
    d2 += d * d;
  }
  return d2;
}

bool pairLess(const NeighbourPair& x, const NeighbourPair& y) {
  if (x.a != y.a) return x.a < y.a;
  if (x.b != y.b) return x.b < y.b;
  return x.shiftB < y.shiftB;
}

}  // namespace

void NeighbourList::configure(double skin, double periodLengthZ) {
  assert(skin >= 0.0 && periodLengthZ > 0.0 && std::isfinite(periodLengthZ));
  skin_ = skin;
  periodLength_ = periodLengthZ;
  built_ = false;
}

int NeighbourList::cellIndexX(double x) const {
  return clampedFloor((x - x0_) / wx_, 0, nx_ - 1);
}
int NeighbourList::cellIndexY(double y) const {
  return clampedFloor((y - y0_) / wy_, 0, ny_ - 1);
}
int NeighbourList::cellIndexZ(double z) const {
  return clampedFloor(wrapPeriodic(z, periodLength_) / wz_, 0, nz_ - 1);
}

void NeighbourList::build(std::span<const Vec3> grainPos, std::span<const double> grainRadius,
                          std::span<const LargeBody> large) {
  assert(grainPos.size() == grainRadius.size());
  const std::size_t n = grainPos.size();
  ++rebuildCount_;
  built_ = true;
  posAtBuild_.assign(grainPos.begin(), grainPos.end());
  grainPairs_.clear();
  largePairs_.clear();
  if (n == 0) return;

  // Grid: bounded by the grains in x and y, the period in z.
  Vec3 lo = grainPos[0], hi = grainPos[0];
  maxRadius_ = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(grainPos[i]);
    hi = hi.cwiseMax(grainPos[i]);
    maxRadius_ = std::max(maxRadius_, grainRadius[i]);
  }
  // Any pair within reach is closer than 2 r_max + skin, so cells of that size need only
  // their 26 neighbours. A stray grain far away must not blow up the cell count: cap the
  // cells at ~4 per grain by growing the cell size (larger cells stay correct).
  double cell = std::max(2.0 * maxRadius_ + skin_, 1e-300);
  const double extentX = hi.x() - lo.x(), extentY = hi.y() - lo.y();
  const double L = periodLength_;
  const double maxCells = 4.0 * static_cast<double>(n) + 64.0;
  for (;;) {
    const double cx = std::max(1.0, std::floor(extentX / cell));
    const double cy = std::max(1.0, std::floor(extentY / cell));
    const double cz = std::max(1.0, std::floor(L / cell));
    if (cx * cy * cz <= maxCells) {
      nx_ = static_cast<int>(cx);
      ny_ = static_cast<int>(cy);
      nz_ = static_cast<int>(cz);
      break;
    }
    cell *= 1.25;
  }
  x0_ = lo.x();
  y0_ = lo.y();
  // Cell widths >= cell; a zero extent (all grains in one plane) gives one cell of any width.
  wx_ = extentX > 0.0 ? extentX / nx_ : 1.0;
  wy_ = extentY > 0.0 ? extentY / ny_ : 1.0;
  wz_ = L / nz_;

  // Counting sort of the grains into cells; within a cell the grains stay in index order.
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_ * nz_;
  cellStart_.assign(cells + 1, 0);
  cellOfGrain_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = (static_cast<std::size_t>(cellIndexZ(grainPos[i].z())) * ny_ +
                           cellIndexY(grainPos[i].y())) *
                              nx_ +
                          cellIndexX(grainPos[i].x());
    cellOfGrain_[i] = static_cast<std::uint32_t>(c);
    ++cellStart_[c + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cellStart_[c + 1] += cellStart_[c];
  cellGrains_.resize(n);
  // Fill using cellStart_[c] as the running insertion point, then shift back.
  for (std::size_t i = 0; i < n; ++i)
    cellGrains_[cellStart_[cellOfGrain_[i]]++] = static_cast<std::uint32_t>(i);
  for (std::size_t c = cells; c > 0; --c) cellStart_[c] = cellStart_[c - 1];
  cellStart_[0] = 0;

  buildGrainPairs(grainPos, grainRadius);
  buildLargePairs(grainPos, grainRadius, large);
}

void NeighbourList::buildGrainPairs(std::span<const Vec3> pos, std::span<const double> radius) {
  const double L = periodLength_;
  // Distinct z offsets: with fewer than 3 cells along z the -1 and +1 neighbours coincide
  // (or coincide with the cell itself); visiting a cell twice would duplicate pairs.
  int zOffsets[3] = {-1, 0, 1};
  int nzOff = 3;
  if (nz_ == 2) {
    zOffsets[0] = 0;
    zOffsets[1] = 1;
    nzOff = 2;
  } else if (nz_ == 1) {
    zOffsets[0] = 0;
    nzOff = 1;
  }
  const std::size_t n = pos.size();
  for (std::size_t a = 0; a < n; ++a) {
    const Vec3& pa = pos[a];
    const std::uint32_t ca = cellOfGrain_[a];
    const int ix = static_cast<int>(ca % static_cast<std::uint32_t>(nx_));
    const int iy =
        static_cast<int>((ca / static_cast<std::uint32_t>(nx_)) % static_cast<std::uint32_t>(ny_));
    const int iz = static_cast<int>(ca / (static_cast<std::uint32_t>(nx_) * ny_));
    const std::size_t first = grainPairs_.size();
    for (int oz = 0; oz < nzOff; ++oz) {
      const int jz = (iz + zOffsets[oz] + nz_) % nz_;
      for (int jy = std::max(iy - 1, 0); jy <= std::min(iy + 1, ny_ - 1); ++jy) {
        for (int jx = std::max(ix - 1, 0); jx <= std::min(ix + 1, nx_ - 1); ++jx) {
          const std::size_t c = (static_cast<std::size_t>(jz) * ny_ + jy) * nx_ + jx;
          for (std::uint32_t k = cellStart_[c]; k < cellStart_[c + 1]; ++k) {
            const std::uint32_t b = cellGrains_[k];
            if (b <= a) continue;
            const Vec3& pb = pos[b];
            const double reach = radius[a] + radius[b] + skin_;
            const double dx = pb.x() - pa.x(), dy = pb.y() - pa.y();
            const double dxy2 = dx * dx + dy * dy;
            if (dxy2 >= reach * reach) continue;
            std::int8_t shift = 0;
            const double dz = nearestImageDz(pb.z() - pa.z(), L, shift);
            if (dxy2 + dz * dz < reach * reach)
              grainPairs_.push_back({static_cast<std::uint32_t>(a), b, shift});
          }
        }
      }
    }
    // Cell order -> index order, so the output does not depend on the grid.
    std::sort(grainPairs_.begin() + static_cast<std::ptrdiff_t>(first), grainPairs_.end(),
              [](const NeighbourPair& x, const NeighbourPair& y) { return x.b < y.b; });
  }
}

void NeighbourList::buildLargePairs(std::span<const Vec3> pos, std::span<const double> radius,
                                    std::span<const LargeBody> large) {
  const double L = periodLength_;
  const double reachMax = maxRadius_ + skin_;
  for (std::size_t b = 0; b < large.size(); ++b) {
    const LargeBody& body = large[b];
    // Cells that can hold a grain within reach of the box (x, y clamped to the grid: all
    // grains are inside it).
    const int ixLo = clampedFloor((body.aabbMin.x() - reachMax - x0_) / wx_, 0, nx_ - 1);
    const int ixHi = clampedFloor((body.aabbMax.x() + reachMax - x0_) / wx_, 0, nx_ - 1);
    const int iyLo = clampedFloor((body.aabbMin.y() - reachMax - y0_) / wy_, 0, ny_ - 1);
    const int iyHi = clampedFloor((body.aabbMax.y() + reachMax - y0_) / wy_, 0, ny_ - 1);
    if (body.aabbMax.x() + reachMax < x0_ || body.aabbMin.x() - reachMax > x0_ + nx_ * wx_ ||
        body.aabbMax.y() + reachMax < y0_ || body.aabbMin.y() - reachMax > y0_ + ny_ * wy_)
      continue;
    // Images: spanning bodies only s = 0 (z ignored); others every s whose shifted box,
    // grown by the reach, meets [0, L).
    int sLo = 0, sHi = 0;
    if (!body.spansZ) {
      sLo = clampedFloor(std::ceil((-body.aabbMax.z() - reachMax) / L), -127, 127);
      sHi = clampedFloor((L - body.aabbMin.z() + reachMax) / L, -127, 127);
    }
    for (int s = sLo; s <= sHi; ++s) {
      const double shiftZ = s * L;
      const Vec3 lo(body.aabbMin.x(), body.aabbMin.y(), body.aabbMin.z() + shiftZ);
      const Vec3 hi(body.aabbMax.x(), body.aabbMax.y(), body.aabbMax.z() + shiftZ);
      int izLo = 0, izHi = nz_ - 1;
      if (!body.spansZ) {
        const double zLo = lo.z() - reachMax, zHi = hi.z() + reachMax;
        if (zHi < 0.0 || zLo >= L) continue;
        izLo = clampedFloor(zLo / wz_, 0, nz_ - 1);
        izHi = clampedFloor(zHi / wz_, 0, nz_ - 1);
      }
      const int dims = body.spansZ ? 2 : 3;
      for (int iz = izLo; iz <= izHi; ++iz) {
        for (int iy = iyLo; iy <= iyHi; ++iy) {
          for (int ix = ixLo; ix <= ixHi; ++ix) {
            const std::size_t c = (static_cast<std::size_t>(iz) * ny_ + iy) * nx_ + ix;
            for (std::uint32_t k = cellStart_[c]; k < cellStart_[c + 1]; ++k) {
              const std::uint32_t a = cellGrains_[k];
              const double reach = radius[a] + skin_;
              if (boxDistanceSq(pos[a], lo, hi, dims) < reach * reach)
                largePairs_.push_back(
                    {a, static_cast<std::uint32_t>(b), static_cast<std::int8_t>(s)});
            }
          }
        }
      }
    }
  }
  std::sort(largePairs_.begin(), largePairs_.end(), pairLess);
}

bool NeighbourList::needsRebuild(std::span<const Vec3> grainPos,
                                 double largeBodyMaxDisplacement) const {
  if (!canTrack(grainPos.size())) return true;
  double maxSq = 0.0;
  for (std::size_t i = 0; i < grainPos.size(); ++i)
    maxSq = std::max(maxSq, displacementSq(i, grainPos[i]));
  return needsRebuildFrom(maxSq, largeBodyMaxDisplacement);
}

bool NeighbourList::needsRebuildFrom(double maxDisplacementSq,
                                     double largeBodyMaxDisplacement) const {
  if (!built_) return true;
  const double grainMax = std::sqrt(maxDisplacementSq);
  // Two grains closing on each other: each may use half the skin. A grain and a large body:
  // kept to the same half-skin budget together (conservative; the list holds a full skin).
  const double half = 0.5 * skin_;
  return grainMax > half || std::max(largeBodyMaxDisplacement, 0.0) + grainMax > half;
}

}  // namespace kerf::dem
