#pragma once
// The ingot's inner surface as a polyline of partitions (MODEL.md 7, paper Fig. 1): the
// left flank bottom->top, the semicircular front left->right, the right flank top->bottom.
// Removal moves the profile outward (MODEL.md 2): by default radially, as the paper does
// (moveRadial: every vertex along its fixed radial direction, so the front chords widen and
// the surface stays continuous); optionally along each partition's normal (offset).
#include <array>
#include <span>
#include <vector>

#include "kerf/geom/vec.hpp"

namespace kerf::saw {

/// Distance from p to the segment a-b (a point segment: to a).
double pointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b);

class IngotProfile {
 public:
  IngotProfile() = default;
  /// Front radius R0 = wireRadius + gap0 about `centre`; flanks x = centre.x -/+ R0 from
  /// y = centre.y - R0 up to centre.y; the front is `frontPartitions` chords with vertices on
  /// the circle of radius R0 from angle pi to 0. Partition numbers 1..N run around the kerf
  /// (default: left flank 1..8, front 9..33, right flank 34..41); index k = number - 1.
  /// A side gap below gap0 (ingot.side_gap_ratio): the front circle has radius Rs =
  /// wireRadius + sideGap about centre + (0, gap0 - sideGap), so the apex gap is still gap0;
  /// the flanks are x = -/+ Rs from y = centre.y - Rs up to that circle's centre. Negative
  /// (default): sideGap = gap0, the semicircle above.
  static IngotProfile initialKerf(const Vec2& centre, double wireRadius, double gap0,
                                  int flankPartitions, int frontPartitions, double sideGap = -1.0);
  /// A profile from explicit vertices; partitions [frontFirst, frontLast] are the front.
  /// Each partition's shortest allowed length (see offset) is kMinLengthFraction of its
  /// length here.
  IngotProfile(std::vector<Vec2> vertices, int frontFirst, int frontLast);
  /// Replaces the vertices (same count), keeping the partitions' shortest allowed lengths
  /// from construction: a checkpoint restores a moved profile this way.
  void setVertices(std::vector<Vec2> vertices);

  /// The paper's update (MODEL.md 2): every vertex moves radially by the mean depth of the
  /// two partitions it joins (an end vertex: by its partition's). Interior front vertices
  /// move along the ray from `centre`, the wire's centre (the paper partitions the ingot
  /// "in the circumferential direction of the wire", so the layout stays attached to the
  /// wire as the cut advances); flank vertices and the two junctions along -x / +x
  /// (radialDirection). A chord thus keeps its angular sector and widens as it moves out;
  /// no joint is mitred, a partition moved alone keeps its direction, and the area removed
  /// is sum du_k l_k to first order. du >= 0 never folds the profile (vertices stay on rays
  /// from a point inside the kerf).
  void moveRadialFrom(std::span<const double> du, const Vec2& centre);
  IngotProfile moveRadialFromCopy(std::span<const double> du, const Vec2& centre) const;
  /// Unit direction of vertex i in the initial layout (radial from the front's centre,
  /// -x / +x on the flanks); moveRadialFrom uses it for the flank vertices and junctions.
  const Vec2& radialDirection(int i) const { return radial_[static_cast<std::size_t>(i)]; }
  /// Nominal angle of front partition j (0-based from the left) of `frontPartitions`: the
  /// direction of its chord's normal in the initial layout, pi (1 - (j + 1/2) / N) (MODEL.md
  /// 3: the sine fit uses it, not the direction an element faces after many updates).
  static double nominalFrontAngle(int j, int frontPartitions);

  std::span<const Vec2> vertices() const { return vertices_; }  // N+1 points
  int partitionCount() const { return static_cast<int>(vertices_.size()) - 1; }
  /// Unit normal of partition k, pointing out of the kerf into the ingot material (the
  /// direction tangent rotated by +90 deg: the polyline runs clockwise around the kerf).
  Vec2 normal(int k) const;
  double length(int k) const { return (vertices_[k + 1] - vertices_[k]).norm(); }
  /// atan2 of the outward normal mapped to [-pi/2, 3pi/2): pi on the left flank (never -pi),
  /// pi/2 at the front apex, 0 on the right flank.
  double angle(int k) const;
  Vec2 midpoint(int k) const { return 0.5 * (vertices_[k] + vertices_[k + 1]); }
  bool isFront(int k) const { return k >= frontFirst_ && k <= frontLast_; }
  int frontFirst() const { return frontFirst_; }
  int frontLast() const { return frontLast_; }

  /// The partition's brick cross-section: the segment and its copy offset by `thickness`
  /// along normal(k); convex, counter-clockwise (a rectangle).
  std::array<Vec2, 4> element(int k, double thickness) const;

  /// Moves partition k outward along its normal by du[k] (size N). Interior vertices become
  /// the intersection of the two adjacent offset lines, so front chords widen and the body
  /// stays continuous. Where that intersection is ill-defined or runs away — near-parallel
  /// neighbours (|n_a x n_b| < kParallelSine) or a miter longer than kMiterLimit times the
  /// larger of the two moves (neighbours that moved by different amounts across an almost
  /// straight joint, whose exact intersection slides far along the line and folds the
  /// profile) — the vertex is the average of the two offset points. The two end vertices move
  /// with their own partition. A partition that the offset shortens below its floor,
  /// kMinLengthFraction of its length at construction, or turns round (a ridge of material
  /// whose tip is removed: the exact offset of a convex corner loses that face), is set to
  /// the floor length about the midpoint of its moved ends, along its old direction, so the
  /// polyline never folds and every partition keeps a normal. Allocation-free after the
  /// first call.
  void offset(std::span<const double> du);
  /// The profile's window (ingot.remesh = "window", docs/MODEL.md 2): keeps the profile on
  /// a mesh attached to `centre`, the wire's centre, with the partition counts of
  /// construction. The front's vertices, both junctions included, lie on the rays from
  /// `centre` at the layout's angles pi (1 - j / F), each at the nearest crossing of the old
  /// polyline, its radius interpolated linearly in the angle between the old vertices on
  /// either side (so a circle about `centre` is kept exactly). The flank vertices stay where
  /// the material put them; once the feed has stretched the top flank partition (top vertex
  /// to junction) beyond kWindowSplit times the spacing flankLength / n_flank, a vertex is
  /// inserted at its middle, on the old polyline, and the lowest drops out: the flanks keep
  /// partitions of about one spacing (the top one up to kWindowSplit), and material about
  /// flankLength behind `centre` (within a spacing) leaves the profile.
  void remeshWindow(const Vec2& centre, double flankLength);
  IngotProfile offsetCopy(std::span<const double> du) const;
  void translate(const Vec2& d);
  /// Largest extent in x of the profile: max x - min x over the vertices (MODEL.md 3).
  double kerfWidth() const;
  /// Shortest distance from p to the polyline (any partition).
  double distanceTo(const Vec2& p) const;

  static constexpr double kParallelSine = 1e-9;
  /// Exact for a uniform offset at joints up to 120 deg (miter = du / cos(half-angle) <= 2 du).
  static constexpr double kMiterLimit = 2.0;
  /// Shortest a partition may become, as a fraction of its length at construction.
  static constexpr double kMinLengthFraction = 0.05;
  /// remeshWindow splits the top flank partition beyond this many spacings: below 2, so no
  /// flank partition grows to twice its layout length while the feed of a step stays under
  /// a tenth of a spacing.
  static constexpr double kWindowSplit = 1.9;

 private:
  std::vector<Vec2> vertices_;
  std::vector<double> minLength_;  // per partition: the floor of offset()
  std::vector<Vec2> radial_;       // per vertex: the direction of moveRadial
  std::vector<Vec2> oldTangent_;   // scratch for offset(): the tangents before the move
  std::vector<Vec2> oldVertices_;  // scratch for remeshWindow()
  int frontFirst_ = 0, frontLast_ = -1;
};

}  // namespace kerf::saw
