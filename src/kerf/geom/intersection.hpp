#pragma once
// Overlap of two convex polyhedra in arbitrary poses (MODEL.md 1): the exact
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
  // (coplanar) face counted once (MODEL.md 1, Nassauer & Kuna 2013).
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

/// A touching pair's overlap as an exact intersect() gave it, kept to carry it between exact
/// evaluations (contact.geometry_refresh_steps, MODEL.md 1): the centroid and the normal
/// fixed in both bodies' frames, so that the relative motion of the two material points that
/// coincided at the centroid is the pair's relative displacement there (rotations included).
struct CarriedOverlap {
  Vec3 centroidA = Vec3::Zero(), centroidB = Vec3::Zero();  // body frames of A and B
  Vec3 normalA = Vec3::UnitX(), normalB = Vec3::UnitX();    // body frames of A and B
  double volume = 0.0, depth = 0.0;
  // p = A_c delta / V, in [1, 3]: the exponent of V ~ delta^p for a self-similar overlap
  // (1 face on face, 2 edge into face, 3 vertex into face), whose derivative is A_c.
  double exponent = 1.0;
  double shape = 0.0;     // x = delta S / V, held (as the law's k_eff assumes)
  double rootArea = 0.0;  // sqrt(A_c): the overlap's lateral extent, for the tilt test
};

/// The record of `g` (an exact, overlapping intersect() with an area vector) at the poses it
/// was computed at.
CarriedOverlap carryFrom(const ContactGeometry& g, const Pose& poseA, const Pose& poseB);

/// The overlap at poses A and B now, carried from `c` to first order in the relative motion
/// since: u = the displacement of B's material point at the centroid relative to A's, the
/// normal n the mean of the normal carried by either body, delta = delta_0 - n.u, V =
/// V_0 (delta / delta_0)^p (so dV = -A_c n.u to first order: the area vector), A_c = p V /
/// delta, S = x V / delta, the centroid midway between the two material points. Returns false
/// (and leaves `g`) where |u| or the tilt between the bodies' normals times sqrt(A_c) exceeds
/// tolerance * delta_0: then the exact kernel must run.
bool carryTo(const CarriedOverlap& c, const Pose& poseA, const Pose& poseB, double tolerance,
             ContactGeometry& g);

}  // namespace kerf::geom
