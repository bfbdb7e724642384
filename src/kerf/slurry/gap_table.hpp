#pragma once
// The local gap between wire and ingot along each radial ray from the wire centre
// (MODEL.md 4): h in the Couette profile u_f = v_w (1 - s/h). Tabulated in angle once per
// wire position, so that the per-grain lookup is one polar angle and a linear interpolation.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "kerf/geom/vec.hpp"
#include "kerf/slurry/stokes.hpp"

namespace kerf::slurry {

/// atan2(y, x) in [-pi, pi], within 2 ulp of glibc's (tests/slurry/test_gap_table.cpp),
/// without branches on the quadrant and without the rounding-mode save and restore that
/// made libm's atan2 about 7 % of a slurry scene's step (bench/README.md). The octant's
/// ratio q = min/max in [0, 1] is reduced to r = (q - c) / (1 + q c), |r| <= 1/16, about
/// the nearest c = j/8, and atan(q) = atan(c) + atan(r) with seven terms of the series
/// (the first left out, r^15/15, is below 2^-56 r). Its bits are the same on every libm.
/// (0, 0), NaN and infinities go to std::atan2.
inline double polarAngle(double y, double x) {
  // atan(j/8), j = 0..8, each the double nearest the exact value (checked to 45 digits).
  static constexpr double kAtanEighths[9] = {0.0,
                                             0.12435499454676144,
                                             0.24497866312686414,
                                             0.35877067027057225,
                                             0.4636476090008061,
                                             0.5585993153435624,
                                             0.6435011087932844,
                                             0.7188299996216245,
                                             0.7853981633974483};
  constexpr double kHalfPi = 1.5707963267948966, kPi = 3.141592653589793;
  const double ax = std::abs(x), ay = std::abs(y);
  const double num = std::min(ax, ay), den = std::max(ax, ay);
  const double sum = ax + ay;  // NaN if either is, +inf if either is
  if (!(sum > 0.0 && sum <= std::numeric_limits<double>::max())) return std::atan2(y, x);
  const double q = num / den;
  const int j = static_cast<int>(q * 8.0 + 0.5);
  const double c = 0.125 * j;
  const double r = (q - c) / (1.0 + q * c);
  const double z = r * r;
  const double p =
      z * (-1.0 / 3 +
           z * (1.0 / 5 + z * (-1.0 / 7 + z * (1.0 / 9 + z * (-1.0 / 11 + z * (1.0 / 13))))));
  double t = kAtanEighths[j] + (r + r * p);
  // The octant by selects, not branches (which way they go follows no pattern).
  const bool steep = ay > ax, left = x < 0.0;
  t = (steep ? kHalfPi : 0.0) + (steep ? -t : t);
  t = (left ? kPi : 0.0) + (left ? -t : t);
  return std::copysign(t, y);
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
    const int n = bins();
    if (n == 0 || !hasHits_) return std::numeric_limits<double>::infinity();  // no ingot
    const Vec2 d = p - centre_;
    double u = polarAngle(d.y(), d.x()) * (n / kTwoPi);  // in [-n/2, n/2]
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
/// MODEL.md 4 at the point p (x, y) for a wire centred at `centre` with radius `wireRadius`:
/// the gap from the table, s = |p - centre| - wireRadius, and the flow from them. The one
/// formula of the step (SlurryField::evaluateGrain, with the wire's own centre) and of
/// sampleCouette. Inline: it runs for every grain at every step.
inline CouetteSample couetteAt(const GapTable& table, const Vec2& centre, double wireRadius,
                               const Vec2& p, double wireSpeed, bool literal) {
  const Vec2 d = p - centre;
  const double r = d.norm();
  CouetteSample out;
  out.gap = table.gap(p);
  out.s = r - wireRadius;
  out.velocity = couetteVelocity(out.s, out.gap, wireSpeed);
  // On the wire axis the radial direction is undefined; any direction will do there (the
  // point is inside the wire, where only the clamped velocity v_w matters).
  const Vec2 radial = r > 0.0 ? Vec2(d / r) : Vec2(1.0, 0.0);
  out.rotation = fluidRotation(radial, out.gap, wireSpeed, literal);
  return out;
}
/// couetteAt about the table's own centre and wire radius, at pos (its z is irrelevant:
/// the flow is the same at every z).
CouetteSample sampleCouette(const GapTable& table, const Vec3& pos, double wireSpeed, bool literal);

}  // namespace kerf::slurry
