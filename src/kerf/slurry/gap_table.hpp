#pragma once
// The local gap between wire and ingot along each radial ray from the wire centre
// (MODEL.md 8): h in the Couette profile u_f = v_w (1 - s/h). Tabulated in angle once per
// wire position, so that the per-grain lookup is one polar angle and a linear interpolation.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "kerf/geom/lanes.hpp"
#include "kerf/geom/vec.hpp"
#include "kerf/slurry/stokes.hpp"

namespace kerf::slurry {

namespace detail {
// atan(j/8), j = 0..8, each the double nearest the exact value (checked to 45 digits).
inline constexpr double kAtanEighths[9] = {0.0,
                                           0.12435499454676144,
                                           0.24497866312686414,
                                           0.35877067027057225,
                                           0.4636476090008061,
                                           0.5585993153435624,
                                           0.6435011087932844,
                                           0.7188299996216245,
                                           0.7853981633974483};
// The nearest eighth c = j/8 of q in [0, 1] and atan(c).
inline void nearestEighth(double q, double& c, double& atanC) {
  const int j = static_cast<int>(q * 8.0 + 0.5);
  c = 0.125 * j;
  atanC = kAtanEighths[j];
}
inline void nearestEighth(V2 q, V2& c, V2& atanC) {
  double c0 = 0.0, c1 = 0.0, a0 = 0.0, a1 = 0.0;
  nearestEighth(q[0], c0, a0);
  nearestEighth(q[1], c1, a1);
  c = lanes(c0, c1);
  atanC = lanes(a0, a1);
}
}  // namespace detail

/// polarAngle's arithmetic for T = double or two lanes (V2), for finite (y, x) not both zero
/// (polarAngle sends the others to std::atan2).
template <class T>
inline T polarAngleFinite(T y, T x) {
  constexpr double kHalfPi = 1.5707963267948966, kPi = 3.141592653589793;
  const T ax = absLanes(x), ay = absLanes(y);
  const T num = minLanes(ax, ay), den = maxLanes(ax, ay);
  const T q = num / den;
  T c, atanC;
  detail::nearestEighth(q, c, atanC);
  const T r = (q - c) / (1.0 + q * c);
  const T z = r * r;
  const T p =
      z * (-1.0 / 3 +
           z * (1.0 / 5 + z * (-1.0 / 7 + z * (1.0 / 9 + z * (-1.0 / 11 + z * (1.0 / 13))))));
  T t = atanC + (r + r * p);
  // The octant by selects, not branches (which way they go follows no pattern).
  const auto steep = ay > ax;
  const auto left = x < 0.0;
  t = select(steep, T{} + kHalfPi, T{}) + select(steep, -t, t);
  t = select(left, T{} + kPi, T{}) + select(left, -t, t);
  return copySign(t, y);
}

/// Whether polarAngleFinite applies: |x| + |y| positive and finite (not NaN, not infinite,
/// not both zero).
inline bool polarAngleIsFinite(double y, double x) {
  const double sum = std::abs(x) + std::abs(y);  // NaN if either is, +inf if either is
  return sum > 0.0 && sum <= std::numeric_limits<double>::max();
}

/// atan2(y, x) in [-pi, pi], within 2 ulp of glibc's (tests/slurry/test_gap_table.cpp),
/// without branches on the quadrant and without the rounding-mode save and restore that
/// made libm's atan2 about 7 % of a slurry scene's step (bench/README.md). The octant's
/// ratio q = min/max in [0, 1] is reduced to r = (q - c) / (1 + q c), |r| <= 1/16, about
/// the nearest c = j/8, and atan(q) = atan(c) + atan(r) with seven terms of the series
/// (the first left out, r^15/15, is below 2^-56 r). Its bits are the same on every libm.
/// (0, 0), NaN and infinities go to std::atan2.
inline double polarAngle(double y, double x) {
  if (!polarAngleIsFinite(y, x)) return std::atan2(y, x);
  return polarAngleFinite(y, x);
}

class GapTable {
 public:
  /// Tabulates, at the node angles theta_i = 2 pi i / bins, the distance from the wire
  /// surface to the first intersection of the ray from wireCentre with the profile: the
  /// ingot's inner surface as an open polyline in (x, y) (the kerf's U shape, open towards
  /// -y). Rays that leave through the open end take the value of the nearest node that hits
  /// (equally near on both sides: their mean). No hit at all (empty profile): the gap is
  /// +infinity everywhere (no ingot, no shear). Reuses its storage: no allocation once warm
  /// (same bins).
  void build(const Vec2& wireCentre, double wireRadius, std::span<const Vec2> profile,
             int bins = 1024);

  /// Gap at the angle of p about the centre, linear in angle between nodes, at least
  /// minGap() (the profile may touch or cut into the wire; h = 0 would give an infinite
  /// shear rate). Inline: it runs for every grain at every step.
  double gap(const Vec2& p) const {
    if (bins() == 0 || !hasHits_) return std::numeric_limits<double>::infinity();  // no ingot
    const Vec2 d = p - centre_;
    return gapAtAngle(polarAngle(d.y(), d.x()));
  }
  /// gap() at two points, their polar angles taken two at a time: the same bits.
  void gapPair(const Vec2& p0, const Vec2& p1, double& h0, double& h1) const {
    if (bins() == 0 || !hasHits_) {
      h0 = h1 = std::numeric_limits<double>::infinity();
      return;
    }
    const Vec2 d0 = p0 - centre_, d1 = p1 - centre_;
    if (polarAngleIsFinite(d0.y(), d0.x()) && polarAngleIsFinite(d1.y(), d1.x())) {
      const V2 a = polarAngleFinite(lanes(d0.y(), d1.y()), lanes(d0.x(), d1.x()));
      h0 = gapAtAngle(a[0]);
      h1 = gapAtAngle(a[1]);
    } else {
      h0 = gapAtAngle(polarAngle(d0.y(), d0.x()));
      h1 = gapAtAngle(polarAngle(d1.y(), d1.x()));
    }
  }
  /// The gap at polar angle `angle` (radians, in [-pi, pi]) about the centre; for a table
  /// with hits (gap() says what the others give).
  double gapAtAngle(double angle) const {
    const int n = bins();
    double u = angle * (n / kTwoPi);  // in [-n/2, n/2]
    if (u < 0.0) u += n;
    int i = static_cast<int>(u);
    double f = u - i;
    if (i >= n) {  // u rounded up to n
      i = 0;
      f = 0.0;
    }
    const int j = i + 1 == n ? 0 : i + 1;
    const double g =
        (1.0 - f) * gaps_[static_cast<std::size_t>(i)] + f * gaps_[static_cast<std::size_t>(j)];
    return std::max(g, minGap_);
  }
  /// |p - c| - r: the distance from the wire surface (s in the Couette profile).
  double surfaceDistance(const Vec2& p) const { return (p - centre_).norm() - radius_; }

  const Vec2& centre() const { return centre_; }
  double wireRadius() const { return radius_; }
  int bins() const { return static_cast<int>(gaps_.size()); }
  /// The tabulated values (before the floor), node i at angle 2 pi i / bins.
  std::span<const double> binGaps() const { return gaps_; }
  bool hasHits() const { return hasHits_; }

  /// Floor of gap(): default 0.1 um, below the smallest debris (~1 um), so it only acts
  /// where the wire actually touches the ingot.
  void setMinGap(double minGap) { minGap_ = minGap; }
  double minGap() const { return minGap_; }

 private:
  static constexpr double kTwoPi = 2.0 * std::numbers::pi;
  Vec2 centre_ = Vec2::Zero();
  double radius_ = 0.0;
  double minGap_ = 1e-7;
  bool hasHits_ = false;
  std::vector<double> gaps_;
};

/// The slurry at one grain centre: velocity and rotation rate of the Couette flow, with
/// the local gap h and the distance s from the wire surface used for them.
struct CouetteSample {
  Vec3 velocity;
  Vec3 rotation;
  double gap;
  double s;
};
/// couetteAt's arithmetic once the gap h is known, for T = double or two lanes (V2): from
/// the offset (dx, dy) of the point from the wire centre, s, the axial speed uz and the
/// rotation rate (ox, oy, 0).
template <class T>
inline void couetteFlow(T dx, T dy, T h, double wireRadius, double wireSpeed, bool literal, T& s,
                        T& uz, T& ox, T& oy) {
  const T r = sqrtLanes(dx * dx + dy * dy);
  s = r - wireRadius;
  uz = couetteSpeed(s, h, wireSpeed);
  // On the wire axis the radial direction is undefined; any direction will do there (the
  // point is inside the wire, where only the clamped velocity v_w matters).
  const auto off = r > 0.0;
  const T rx = select(off, dx / r, T{} + 1.0), ry = select(off, dy / r, T{});
  const T rate = shearRotationRate(h, wireSpeed, literal);
  ox = -rate * ry;
  oy = rate * rx;
}

/// MODEL.md 8 at the point p (x, y) for a wire centred at `centre` with radius `wireRadius`:
/// the gap from the table, s = |p - centre| - wireRadius, and the flow from them. The one
/// formula of the step (SlurryField::evaluateGrain, with the wire's own centre) and of
/// sampleCouette. Inline: it runs for every grain at every step.
inline CouetteSample couetteAt(const GapTable& table, const Vec2& centre, double wireRadius,
                               const Vec2& p, double wireSpeed, bool literal) {
  CouetteSample out;
  out.gap = table.gap(p);
  double uz = 0.0, ox = 0.0, oy = 0.0;
  couetteFlow(p.x() - centre.x(), p.y() - centre.y(), out.gap, wireRadius, wireSpeed, literal,
              out.s, uz, ox, oy);
  out.velocity = Vec3(0.0, 0.0, uz);
  out.rotation = Vec3(ox, oy, 0.0);
  return out;
}

/// couetteAt at two points, two lanes at a time (the same bits): the flow's velocity and
/// rotation at each.
inline void couetteAtPair(const GapTable& table, const Vec2& centre, double wireRadius,
                          const Vec2& p0, const Vec2& p1, double wireSpeed, bool literal,
                          Vec3& vel0, Vec3& rot0, Vec3& vel1, Vec3& rot1) {
  double h0 = 0.0, h1 = 0.0;
  table.gapPair(p0, p1, h0, h1);
  V2 s, uz, ox, oy;
  couetteFlow(lanes(p0.x() - centre.x(), p1.x() - centre.x()),
              lanes(p0.y() - centre.y(), p1.y() - centre.y()), lanes(h0, h1), wireRadius, wireSpeed,
              literal, s, uz, ox, oy);
  vel0 = Vec3(0.0, 0.0, uz[0]);
  vel1 = Vec3(0.0, 0.0, uz[1]);
  rot0 = Vec3(ox[0], oy[0], 0.0);
  rot1 = Vec3(ox[1], oy[1], 0.0);
}

/// couetteAt about the table's own centre and wire radius, at pos (its z is irrelevant:
/// the flow is the same at every z).
CouetteSample sampleCouette(const GapTable& table, const Vec3& pos, double wireSpeed, bool literal);

}  // namespace kerf::slurry
