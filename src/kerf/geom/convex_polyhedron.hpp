#pragma once
// Convex polyhedra: the shape of every grain, wire piece and ingot element.
// Built by clipping (a box by half-spaces, as grains are made), immutable afterwards.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "kerf/geom/vec.hpp"

namespace kerf::geom {

/// Half-space {x : normal . x <= offset}; normal is a unit vector pointing out.
struct Plane {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;
  double signedDistance(const Vec3& p) const { return normal.dot(p) - offset; }
};

/// A face: its plane (outward unit normal) and its vertex loop, counter-clockwise
/// seen from outside.
struct Face {
  Plane plane;
  std::vector<int> loop;
};

/// Monotone in atan2(y, x) over [0, 4): orders directions by angle without a transcendental.
inline double pseudoAngle(double x, double y) {
  const double s = std::abs(x) + std::abs(y);
  if (s == 0.0) return 0.0;
  if (y >= 0.0) return x >= 0.0 ? y / s : 1.0 - x / s;
  return x < 0.0 ? 2.0 - y / s : 3.0 + x / s;
}

/// The side faces of a body whose faces all lie parallel or perpendicular to its z axis (a
/// prism along z), sorted by the angle of their normals: a sphere beside the prism can reach
/// only the few sides that face it, and the contact screen (intersection.cpp) visits only
/// those. Built for bodies with at least kMinSides sides (the wire); for fewer, screening
/// every face costs less than the lookup.
struct AxialSides {
  static constexpr int kMinSides = 16;
  static constexpr int kBuckets = 256;  // over the pseudo-angle [0, 4) of a direction in xy
  std::vector<int> face;                // side faces, by ascending angle of their normal
  std::vector<double> nx, ny;           // their unit normals, in the same order
  std::vector<int> otherFaces;          // every face that is not a side (the caps), ascending
  std::vector<int> bucketSide;          // per bucket: the side facing the bucket's middle
  double minOffset = 0.0;               // the smallest side offset (the inradius)
  /// The bucket of direction (x, y), not both zero.
  static int bucketOf(double x, double y) {
    return std::min(static_cast<int>(pseudoAngle(x, y) * (kBuckets / 4.0)), kBuckets - 1);
  }
};

/// Mass properties at unit density (multiply by rho for kg, kg m^2).
struct MassProperties {
  double volume = 0.0;
  Vec3 centroid = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();            // about the centroid, body axes
  Vec3 principalMoments = Vec3::Zero();   // ascending
  Mat3 principalAxes = Mat3::Identity();  // columns: principal directions (right-handed)
};

class ConvexPolyhedron {
 public:
  ConvexPolyhedron() = default;  // the empty polyhedron

  /// Axis-aligned box centred at the origin.
  static ConvexPolyhedron box(const Vec3& halfExtents);
  /// Convex prism along z: a regular polygon of `sides` with circumradius `radius`,
  /// extruded over [-halfLength, halfLength].
  static ConvexPolyhedron prism(int sides, double radius, double halfLength);
  /// Prism over an arbitrary convex polygon (x, y, counter-clockwise) along z.
  static ConvexPolyhedron extrudedPolygon(std::span<const Vec2> polygonCCW, double zMin,
                                          double zMax);
  /// Intersection of half-spaces; std::nullopt when unbounded beyond `bound` (a box of
  /// that half-size is the starting body) or empty.
  static std::optional<ConvexPolyhedron> fromHalfSpaces(std::span<const Plane> planes,
                                                        double bound = 1e3);

  /// This body cut by the half-space (the part with signedDistance <= 0 is kept).
  ConvexPolyhedron clipped(const Plane& plane) const;
  ConvexPolyhedron transformed(const Pose& pose) const;
  ConvexPolyhedron scaled(double factor) const;
  /// Moved so the centroid is at the origin and the principal axes are x, y, z
  /// (ascending moments); `frame` receives the pose that maps the new body back.
  ConvexPolyhedron centredPrincipal(Pose* frame = nullptr) const;

  bool empty() const { return faces_.empty(); }
  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<Face>& faces() const { return faces_; }
  /// Undirected edges (vertex index pairs, first < second).
  const std::vector<std::pair<int, int>>& edges() const { return edges_; }
  /// For each edge, the two faces sharing it.
  const std::vector<std::pair<int, int>>& edgeFaces() const { return edgeFaces_; }

  const MassProperties& massProperties() const { return mass_; }
  double volume() const { return mass_.volume; }
  Vec3 centroid() const { return mass_.centroid; }
  /// Radius of the smallest centroid-centred sphere holding every vertex.
  double circumradius() const { return circumradius_; }
  /// Diameter of the sphere of the same volume.
  double equivalentDiameter() const;
  /// V - E + F (2 for every closed convex polyhedron).
  int eulerCharacteristic() const;
  /// Extent along a unit direction: max - min of projected vertices.
  double extent(const Vec3& direction) const;

  // Hot-path views (contact detection), built once with the body.
  /// Largest / smallest of v . direction over the vertices (structure-of-arrays, Eigen
  /// packet reductions; padding repeats vertex 0).
  double maxProjection(const Vec3& d) const {
    using Arr = Eigen::Map<const Eigen::ArrayXd>;
    const double* x = soa_.data();
    return (d.x() * Arr(x, soaStride_) + d.y() * Arr(x + soaStride_, soaStride_) +
            d.z() * Arr(x + 2 * soaStride_, soaStride_))
        .maxCoeff();
  }
  double minProjection(const Vec3& d) const {
    using Arr = Eigen::Map<const Eigen::ArrayXd>;
    const double* x = soa_.data();
    return (d.x() * Arr(x, soaStride_) + d.y() * Arr(x + soaStride_, soaStride_) +
            d.z() * Arr(x + 2 * soaStride_, soaStride_))
        .minCoeff();
  }
  /// The vertices as structure of arrays: x from soaCoords(), y from soaCoords() +
  /// soaStride(), z from soaCoords() + 2 soaStride(); padded to a multiple of 4 with vertex 0.
  const double* soaCoords() const { return soa_.data(); }
  int soaStride() const { return soaStride_; }
  /// Bounding sphere: the centroid (snapped to the body origin when it lies there to
  /// round-off, as for grains, so a world centre needs no rotation) and a radius holding
  /// every vertex.
  const Vec3& boundingCentre() const { return boundCentre_; }
  bool boundingCentreAtOrigin() const { return boundAtOrigin_; }
  double boundingRadius() const { return boundRadius_; }
  /// The side index when the body is a prism along z with many sides, else nullptr.
  const AxialSides* axialSides() const { return axial_ ? axial_.get() : nullptr; }
  /// Drops the side index, so the contact screen visits every face: for the tests and
  /// benchmarks that compare the two screens.
  void dropAxialSides() { axial_.reset(); }
  /// Face f's vertex loop as a contiguous span (same order as faces()[f].loop).
  std::span<const int> faceLoop(int f) const {
    return {loopIndex_.data() + loopStart_[f],
            static_cast<std::size_t>(loopStart_[f + 1] - loopStart_[f])};
  }
  /// The faces meeting at vertex v.
  std::span<const int> vertexFaces(int v) const {
    return {vertexFaceIndex_.data() + vertexFaceStart_[v],
            static_cast<std::size_t>(vertexFaceStart_[v + 1] - vertexFaceStart_[v])};
  }
  /// Where vertex v sits in the loop of each face vertexFaces(v) names (same order): the
  /// vertices before and after it, whether it opens the loop, and which of v's faces (its
  /// index in vertexFaces(v)) has `prev` after v, i.e. shares the edge to prev. The contact
  /// kernel's vertex-tip cut reads them (intersection.cpp).
  struct LoopTurn {
    int prev = 0, next = 0;
    int inFrom = 0;
    bool first = false;
  };
  std::span<const LoopTurn> vertexTurns(int v) const {
    return {vertexTurn_.data() + vertexFaceStart_[v],
            static_cast<std::size_t>(vertexFaceStart_[v + 1] - vertexFaceStart_[v])};
  }
  /// True when every vertex appears once in each loop of its faces, so vertexTurns() holds
  /// (always for a body built by the factories; false only for a degenerate one).
  bool vertexTurnsValid() const { return turnsValid_; }
  /// Marks the loop turns unusable, so the contact kernel clips every first cut by the
  /// general pass: for the tests and benchmarks that compare the two.
  void dropVertexTurns() { turnsValid_ = false; }

 private:
  // Builds vertex list, loops, edges and mass properties from face polygons given as
  // positions (merging coincident points).
  static ConvexPolyhedron fromFacePolygons(const std::vector<std::vector<Vec3>>& polys,
                                           const std::vector<Plane>& planes);
  // Builds from candidate vertices and planes (merging coincident vertices, dropping
  // degenerate faces and edge-midpoints), deriving the face loops from plane membership.
  static ConvexPolyhedron fromVerticesAndPlanes(std::vector<Vec3> candidates,
                                                std::vector<Plane> planes);
  void finalize();

  std::vector<Vec3> vertices_;
  std::vector<Face> faces_;
  std::vector<std::pair<int, int>> edges_;
  std::vector<std::pair<int, int>> edgeFaces_;
  MassProperties mass_;
  double circumradius_ = 0.0;
  // Flattened adjacency and coordinates for the contact kernels.
  std::vector<int> loopStart_, loopIndex_;
  std::vector<int> vertexFaceStart_, vertexFaceIndex_;
  std::vector<LoopTurn> vertexTurn_;  // parallel to vertexFaceIndex_
  bool turnsValid_ = false;
  std::vector<double> soa_;  // x[0..n), y[0..n), z[0..n), n = vertex count padded to 4
  int soaStride_ = 0;
  Vec3 boundCentre_ = Vec3::Zero();
  bool boundAtOrigin_ = true;
  double boundRadius_ = 0.0;
  std::shared_ptr<const AxialSides> axial_;  // shared: immutable once built, copies share it
};

/// Mass properties of a closed polyhedron given by outward-oriented face polygons.
MassProperties massPropertiesOf(const std::vector<std::vector<Vec3>>& facePolygons);

}  // namespace kerf::geom
