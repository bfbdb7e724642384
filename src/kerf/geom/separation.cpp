// The cheap separation test before intersect() (MODEL.md 9): bounding spheres, the
// separating axis cached per pair from the last step, the centre-to-centre direction, and
// the face normals of both bodies.
#include <algorithm>
#include <cmath>

#include "kerf/geom/intersection.hpp"

namespace kerf::geom {
namespace {
// True when A lies entirely below B along the world axis (A's max + margin < B's min):
// the axis is turned into each body frame once, then one pass over the vertices each.
// `gap` gets B's min - A's max - 2 margin (one margin for the test, one for its round-off).
inline bool separatedAlong(const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b,
                           const Pose& pb, const Vec3& axis, double margin, double& gap) {
  const double aHi = a.maxProjection(pa.rotation.conjugate() * axis) + pa.position.dot(axis);
  const double bLo = b.minProjection(pb.rotation.conjugate() * axis) + pb.position.dot(axis);
  gap = bLo - aHi - 2.0 * margin;
  return aHi + margin < bLo;
}

// Face normals of `f` (in f's frame): is `o` (vertices mapped into f's frame by R, t)
// entirely outside one of them? For f's own normal its support is the plane offset, so
// only `o` is projected. Returns the face index or -1.
int separatingFace(const ConvexPolyhedron& f, const ConvexPolyhedron& o, const Mat3& R,
                   const Vec3& t, double margin, double& gap) {
  const auto& faces = f.faces();
  for (int j = 0; j < static_cast<int>(faces.size()); ++j) {
    const Vec3& n = faces[j].plane.normal;
    const double lo = o.minProjection(R.transpose() * n) + n.dot(t);
    if (lo > faces[j].plane.offset + margin) {
      gap = lo - faces[j].plane.offset - 2.0 * margin;
      return j;
    }
  }
  return -1;
}
}  // namespace

bool provablySeparated(const ConvexPolyhedron& a, const Pose& poseA, const ConvexPolyhedron& b,
                       const Pose& poseB, SeparationCache& cache) {
  if (a.empty() || b.empty()) return true;
  const Vec3 cA = a.boundingCentreAtOrigin() ? poseA.position : poseA.toWorld(a.boundingCentre());
  const Vec3 cB = b.boundingCentreAtOrigin() ? poseB.position : poseB.toWorld(b.boundingCentre());
  const Vec3 d = cB - cA;
  const double rSum = a.boundingRadius() + b.boundingRadius();
  const double dist2 = d.squaredNorm();
  // A gap this small is not trusted as a separation (round-off of the projections).
  const double margin = 1e-12 * rSum;
  if (dist2 > rSum * rSum) {
    cache.gap = std::max(0.0, std::sqrt(dist2) - rSum - 2.0 * margin);
    return true;
  }
  if (cache.valid && separatedAlong(a, poseA, b, poseB, cache.axisWorld, margin, cache.gap))
    return true;

  if (dist2 > 0.0) {
    const Vec3 axis = d / std::sqrt(dist2);
    if (separatedAlong(a, poseA, b, poseB, axis, margin, cache.gap)) {
      cache.axisWorld = axis;
      cache.valid = true;
      return true;
    }
  }
  const Mat3 RA = poseA.rotation.toRotationMatrix();
  const Mat3 RB = poseB.rotation.toRotationMatrix();
  // B in A's frame: x_A = RA^T RB x_B + RA^T (tB - tA).
  const Mat3 RBA = RA.transpose() * RB;
  const Vec3 tBA = RA.transpose() * (poseB.position - poseA.position);
  if (int j = separatingFace(a, b, RBA, tBA, margin, cache.gap); j >= 0) {
    cache.axisWorld = RA * a.faces()[j].plane.normal;  // A below B along A's normal
    cache.valid = true;
    return true;
  }
  const Mat3 RAB = RBA.transpose();
  const Vec3 tAB = RB.transpose() * (poseA.position - poseB.position);
  if (int j = separatingFace(b, a, RAB, tAB, margin, cache.gap); j >= 0) {
    cache.axisWorld = -(RB * b.faces()[j].plane.normal);  // B below A along B's normal
    cache.valid = true;
    return true;
  }
  cache.valid = false;
  return false;
}

}  // namespace kerf::geom
