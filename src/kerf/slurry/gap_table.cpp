#include "kerf/slurry/gap_table.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace kerf::slurry {
namespace {
double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}
}  // namespace

void GapTable::build(const Vec2& wireCentre, double wireRadius, std::span<const Vec2> profile,
                     int bins) {
  assert(bins >= 4);
  centre_ = wireCentre;
  radius_ = wireRadius;
  gaps_.resize(static_cast<std::size_t>(bins));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  hasHits_ = false;
  for (int i = 0; i < bins; ++i) {
    const double theta = kTwoPi * i / bins;
    const Vec2 d(std::cos(theta), std::sin(theta));
    // Ray c + t d against each segment p0 + u e (u in [0, 1]): t d - u e = p0 - c = w gives
    // t = (w x e) / (d x e), u = (w x d) / (d x e). Endpoints count, so a ray through a
    // vertex is not lost between two segments; rays parallel to a segment are skipped (the
    // neighbouring segments catch the vertex).
    double tMin = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
      const Vec2 e = profile[k + 1] - profile[k];
      const double denom = cross(d, e);
      if (denom == 0.0) continue;
      const Vec2 w = profile[k] - centre_;
      const double t = cross(w, e) / denom;
      const double u = cross(w, d) / denom;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) tMin = std::min(tMin, t);
    }
    if (std::isfinite(tMin)) {
      gaps_[static_cast<std::size_t>(i)] = tMin - radius_;
      hasHits_ = true;
    } else {
      gaps_[static_cast<std::size_t>(i)] = nan;
    }
  }
  if (!hasHits_) {
    std::fill(gaps_.begin(), gaps_.end(), std::numeric_limits<double>::infinity());
    return;
  }
  // Fill each run of missed nodes from the hit nodes at its two ends, the nearer one (in
  // angle) winning; the node in the middle of a run of odd length takes their mean, so a
  // symmetric kerf gives a symmetric table.
  const int n = bins;
  int first = 0;
  while (std::isnan(gaps_[static_cast<std::size_t>(first)])) ++first;
  int i = first;
  for (int walked = 0; walked < n;) {
    int k = 1;
    while (k < n && std::isnan(gaps_[static_cast<std::size_t>((i + k) % n)])) ++k;
    const double gA = gaps_[static_cast<std::size_t>(i)];
    const double gB = gaps_[static_cast<std::size_t>((i + k) % n)];
    for (int q = 1; q < k; ++q) {
      const int dB = k - q;
      gaps_[static_cast<std::size_t>((i + q) % n)] = q < dB ? gA : (dB < q ? gB : 0.5 * (gA + gB));
    }
    walked += k;
    i = (i + k) % n;
  }
}

CouetteSample sampleCouette(const GapTable& table, const Vec3& pos, double wireSpeed,
                            bool literal) {
  return couetteAt(table, table.centre(), table.wireRadius(), pos.head<2>(), wireSpeed, literal);
}

}  // namespace kerf::slurry
