#pragma once
// Overlap of two convex polyhedra in arbitrary poses (MODEL.md 3): the exact
// intersection polyhedron by clipping, its volume and centroid, the contact normal and
// area from the vector area of the intersection-line loop, and the whole surface and the
// depth along the normal that the Nassauer & Kuna (2013) normal law needs.
#include "kerf/geom/convex_polyhedron.hpp"

namespace kerf::geom {

struct ContactGeometry {
  bool overlapping = false;      // false: volume 0, the other fields meaningless
  double volume = 0.0;           // overlap volume V [m^3]
  Vec3 centroid = Vec3::Zero();  // centroid of the overlap, world: the contact point
  Vec3 normal = Vec3::UnitX();   // unit, pointing from A towards B
  double area = 0.0;             // |vector area of the intersection loop| = A_c [m^2]
  // Whole surface S of the overlap polyhedron [m^2]: the faces from both bodies, a shared
  // (coplanar) face counted once (MODEL.md 3, Nassauer & Kuna 2013).
  double surface = 0.0;
  // Indentation depth delta [m]: the overlap's extent along `normal` (max n.p - min n.p
  // over its vertices). One body wholly inside the other: the overlap is that body, so
  // its surface and its extent along the (centre-to-centre) normal.
  double depth = 0.0;
};

/// Exact up to round-off and robust for coplanar faces, vertex-on-plane, edge-on-edge,
/// touching without overlap and containment. Symmetric: intersect(b, a) returns the
/// same volume, centroid, area, surface and depth and the negated normal.
ContactGeometry intersect(const ConvexPolyhedron& a, const Pose& poseA, const ConvexPolyhedron& b,
                          const Pose& poseB);

/// The first touch along a line, by bisection of intersect(): body `moving`, turned as
/// `pose` and placed at origin + s dir, overlaps `fixed` (at `fixedPose`) for s = lo and
/// not for s = hi. Halves [lo, hi] `iterations` times and returns the last bracket: lo
/// overlapping, hi apart, (hi - lo) / 2^iterations wide. (The contact workloads of the tests
/// and benchmarks are built from it: a first touch, then pressed in by a chosen depth.)
struct TouchBracket {
  double lo = 0.0, hi = 0.0;
};
TouchBracket firstTouch(const ConvexPolyhedron& moving, Pose pose, const ConvexPolyhedron& fixed,
                        const Pose& fixedPose, const Vec3& origin, const Vec3& dir, double lo,
                        double hi, int iterations);

/// Per-pair cache of a separating direction (world frame), kept between time steps.
struct SeparationCache {
  Vec3 axisWorld = Vec3::Zero();
  bool valid = false;
  /// Set by provablySeparated() when it returns true: a lower bound of the gap between the
  /// bodies [m] (along the separating axis it found, or between the bounding spheres),
  /// less the test's margin. While the bodies' vertices together move by less than this,
  /// the same test would prove them separated again (World skips it; never checkpointed).
  double gap = 0.0;
};

/// Cheap test: true when a separating plane proves the bodies do not overlap. Tries the
/// bounding spheres, then the cached axis, then face normals of both bodies and the
/// centre-to-centre direction (refreshing the cache). false means "may overlap": run
/// intersect(). On true, cache.gap holds the gap it proved (see SeparationCache).
bool provablySeparated(const ConvexPolyhedron& a, const Pose& poseA, const ConvexPolyhedron& b,
                       const Pose& poseB, SeparationCache& cache);

}  // namespace kerf::geom
