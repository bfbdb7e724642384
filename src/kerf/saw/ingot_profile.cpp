#include "kerf/saw/ingot_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace kerf::saw {

namespace {
// Outward normal of the segment a->b: the tangent rotated by +90 deg.
Vec2 segmentNormal(const Vec2& a, const Vec2& b) {
  const Vec2 t = (b - a).normalized();
  return {-t.y(), t.x()};
}
double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}
}  // namespace

IngotProfile::IngotProfile(std::vector<Vec2> vertices, int frontFirst, int frontLast)
    : vertices_(std::move(vertices)), frontFirst_(frontFirst), frontLast_(frontLast) {
  if (vertices_.size() < 2) throw std::invalid_argument("IngotProfile: need >= 2 vertices");
  minLength_.resize(vertices_.size() - 1);
  for (std::size_t k = 0; k + 1 < vertices_.size(); ++k)
    minLength_[k] = kMinLengthFraction * (vertices_[k + 1] - vertices_[k]).norm();
  // Radial directions for moveRadial: the bisector of the two partitions' normals (for
  // chords of a circle that is exactly the radius through the vertex); an end vertex
  // takes its partition's normal. initialKerf sets them exactly afterwards.
  const int n = partitionCount();
  radial_.resize(vertices_.size());
  for (int i = 0; i <= n; ++i) {
    Vec2 d = Vec2::Zero();
    if (i > 0) d += normal(i - 1);
    if (i < n) d += normal(i);
    radial_[static_cast<std::size_t>(i)] =
        d.norm() > 0.0 ? Vec2(d.normalized()) : Vec2(Vec2::UnitY());
  }
}

double IngotProfile::nominalFrontAngle(int j, int frontPartitions) {
  return std::numbers::pi * (1.0 - (static_cast<double>(j) + 0.5) / frontPartitions);
}

void IngotProfile::moveRadialFrom(std::span<const double> du, const Vec2& centre) {
  const int n = partitionCount();
  if (static_cast<int>(du.size()) != n)
    throw std::invalid_argument(
        "IngotProfile::moveRadialFrom: du must have one value per partition");
  for (int i = 0; i <= n; ++i) {
    const double m = i == 0 ? du[0] : (i == n ? du[n - 1] : 0.5 * (du[i - 1] + du[i]));
    Vec2 d = radial_[static_cast<std::size_t>(i)];
    if (i > frontFirst_ && i <= frontLast_) {  // interior front vertex: the ray from the centre
      const Vec2 r = vertices_[static_cast<std::size_t>(i)] - centre;
      if (r.norm() > 0.0) d = r.normalized();
    }
    vertices_[static_cast<std::size_t>(i)] += m * d;
  }
}

IngotProfile IngotProfile::moveRadialFromCopy(std::span<const double> du,
                                              const Vec2& centre) const {
  IngotProfile copy = *this;
  copy.moveRadialFrom(du, centre);
  return copy;
}

void IngotProfile::setVertices(std::vector<Vec2> vertices) {
  if (vertices.size() != vertices_.size())
    throw std::invalid_argument("IngotProfile::setVertices: the vertex count must not change");
  vertices_ = std::move(vertices);
}

IngotProfile IngotProfile::initialKerf(const Vec2& centre, double wireRadius, double gap0,
                                       int flankPartitions, int frontPartitions, double sideGap) {
  if (flankPartitions < 1 || frontPartitions < 1)
    throw std::invalid_argument("IngotProfile::initialKerf: need >= 1 flank and front partition");
  if (sideGap < 0.0) sideGap = gap0;
  if (sideGap > gap0)
    throw std::invalid_argument("IngotProfile::initialKerf: the side gap must not exceed gap0");
  const double r0 = wireRadius + sideGap;  // the front circle's radius
  if (!(r0 > 0.0)) throw std::invalid_argument("IngotProfile::initialKerf: R0 must be > 0");
  // The front circle's centre, (gap0 - sideGap) ahead of `centre` (exactly it for 1).
  const double shift = gap0 - sideGap;
  const Vec2 cf(centre.x(), centre.y() + shift);
  const double flankLength = r0 + shift;
  std::vector<Vec2> v;
  v.reserve(static_cast<std::size_t>(2 * flankPartitions + frontPartitions + 1));
  const double x0 = cf.x() - r0, x1 = cf.x() + r0, yBottom = centre.y() - r0;
  for (int i = 0; i < flankPartitions; ++i)  // left flank, bottom -> top (top added by front)
    v.emplace_back(x0, yBottom + flankLength * static_cast<double>(i) / flankPartitions);
  for (int j = 0; j <= frontPartitions; ++j) {  // front, angle pi -> 0
    const double a = std::numbers::pi * (1.0 - static_cast<double>(j) / frontPartitions);
    v.emplace_back(cf.x() + r0 * std::cos(a), cf.y() + r0 * std::sin(a));
  }
  // Exact junctions so that the flanks are exactly vertical (cos(pi), sin(0) round-off).
  v[static_cast<std::size_t>(flankPartitions)] = Vec2(x0, cf.y());
  v.back() = Vec2(x1, cf.y());
  for (int i = flankPartitions - 1; i >= 0; --i)  // right flank, top -> bottom
    v.emplace_back(x1, yBottom + flankLength * static_cast<double>(i) / flankPartitions);
  IngotProfile p(std::move(v), flankPartitions, flankPartitions + frontPartitions - 1);
  // Exact radial directions (MODEL.md 2): flank vertices (and the junctions, on the rays at
  // pi and 0) move along -x / +x, front vertices along the radius from the front centre.
  for (int i = 0; i <= p.partitionCount(); ++i) {
    Vec2& d = p.radial_[static_cast<std::size_t>(i)];
    if (i <= flankPartitions) {
      d = Vec2(-1.0, 0.0);
    } else if (i >= flankPartitions + frontPartitions) {
      d = Vec2(1.0, 0.0);
    } else {
      const double a =
          std::numbers::pi * (1.0 - static_cast<double>(i - flankPartitions) / frontPartitions);
      d = Vec2(std::cos(a), std::sin(a));
    }
  }
  return p;
}

Vec2 IngotProfile::normal(int k) const {
  return segmentNormal(vertices_[k], vertices_[k + 1]);
}

double IngotProfile::angle(int k) const {
  const Vec2 n = normal(k);
  double a = std::atan2(n.y(), n.x());
  if (a < -0.5 * std::numbers::pi) a += 2.0 * std::numbers::pi;  // left flank: pi, not -pi
  return a;
}

std::array<Vec2, 4> IngotProfile::element(int k, double thickness) const {
  const Vec2 a = vertices_[k], b = vertices_[k + 1], d = thickness * normal(k);
  // a->b has the material on its left (normal = +90 deg), so a, b, b+d, a+d is CCW.
  return {a, b, b + d, a + d};
}

void IngotProfile::offset(std::span<const double> du) {
  const int n = partitionCount();
  if (static_cast<int>(du.size()) != n)
    throw std::invalid_argument("IngotProfile::offset: du must have one value per partition");
  oldTangent_.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) oldTangent_[k] = vertices_[k + 1] - vertices_[k];
  // Normals of the unmoved profile; vertex i+1 is still unmoved when vertex i is computed.
  Vec2 nPrev = normal(0);
  vertices_[0] += du[0] * nPrev;
  for (int i = 1; i < n; ++i) {
    const Vec2 origCur = vertices_[i];
    const Vec2 nCur = segmentNormal(origCur, vertices_[i + 1]);
    const double da = du[i - 1], db = du[i];
    const double det = cross(nPrev, nCur);
    Vec2 d;
    bool useAverage = std::abs(det) < kParallelSine;
    if (!useAverage) {
      // Solve nPrev . d = da, nCur . d = db (Cramer).
      d = Vec2((da * nCur.y() - db * nPrev.y()) / det, (nPrev.x() * db - nCur.x() * da) / det);
      useAverage = d.norm() > kMiterLimit * std::max(std::abs(da), std::abs(db));
    }
    if (useAverage) d = 0.5 * (da * nPrev + db * nCur);
    vertices_[i] = origCur + d;
    nPrev = nCur;
  }
  vertices_[n] += du[n - 1] * nPrev;
  // No fold: a partition shortened below the floor or turned round is collapsed about the
  // midpoint of its moved ends. Collapsing moves its end vertices, which can shorten a
  // neighbour, so repeat until nothing changes (each pass fixes at least one partition).
  for (int pass = 0; pass <= n; ++pass) {
    bool changed = false;
    for (int k = 0; k < n; ++k) {
      const Vec2& t0 = oldTangent_[k];
      const double len0 = t0.norm();
      if (!(len0 > 0.0)) continue;
      const Vec2 u0 = t0 / len0;
      const double along = (vertices_[k + 1] - vertices_[k]).dot(u0);
      const double minLen = minLength_[k];
      if (along >= minLen * (1.0 - 1e-9)) continue;
      const Vec2 mid = 0.5 * (vertices_[k] + vertices_[k + 1]);
      vertices_[k] = mid - 0.5 * minLen * u0;
      vertices_[k + 1] = mid + 0.5 * minLen * u0;
      changed = true;
    }
    if (!changed) break;
  }
}

namespace {
// An angle difference wrapped into (-pi, pi].
double wrapAngle(double a) {
  constexpr double kPi = std::numbers::pi;
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// The x where the polyline `v` crosses the height y nearest to cx on one side (left: the
// largest x <= cx; right: the smallest x >= cx). `fallback` where it does not cross.
double flankCrossing(std::span<const Vec2> v, double y, double cx, bool left, double fallback) {
  bool found = false;
  double best = fallback;
  for (std::size_t k = 0; k + 1 < v.size(); ++k) {
    const Vec2& a = v[k];
    const Vec2& b = v[k + 1];
    const double lo = std::min(a.y(), b.y()), hi = std::max(a.y(), b.y());
    if (y < lo || y > hi || !(hi > lo)) continue;
    const double x = a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
    if (left ? x > cx : x < cx) continue;
    if (!found || (left ? x > best : x < best)) best = x;
    found = true;
  }
  return best;
}

// The radius at which the ray from c at angle theta crosses the polyline `v`, nearest to c,
// interpolated linearly in the angle along each crossed segment; `fallback` where none is.
double frontCrossing(std::span<const Vec2> v, const Vec2& c, double theta, double fallback) {
  bool found = false;
  double best = fallback;
  for (std::size_t k = 0; k + 1 < v.size(); ++k) {
    const Vec2 a = v[k] - c, b = v[k + 1] - c;
    const double ta = std::atan2(a.y(), a.x());
    const double span = wrapAngle(std::atan2(b.y(), b.x()) - ta);
    if (!(std::abs(span) > 0.0)) continue;
    const double t = wrapAngle(theta - ta) / span;
    if (t < 0.0 || t > 1.0) continue;
    const double r = a.norm() + t * (b.norm() - a.norm());
    if (!found || r < best) best = r;
    found = true;
  }
  return best;
}
}  // namespace

void IngotProfile::remeshWindow(const Vec2& centre, double flankLength) {
  if (!(flankLength > 0.0))
    throw std::invalid_argument("IngotProfile::remeshWindow: the flank length must be > 0");
  const int n = partitionCount();
  const int left = frontFirst_, front = frontLast_ - frontFirst_ + 1, right = n - frontLast_ - 1;
  if (left < 1 || right < 1 || front < 1)
    throw std::invalid_argument("IngotProfile::remeshWindow: needs two flanks and a front");
  oldVertices_.assign(vertices_.begin(), vertices_.end());
  const std::span<const Vec2> old(oldVertices_);
  const double cy = centre.y();
  // The front, both junctions included: on the rays at the layout's angles.
  for (int j = 0; j <= front; ++j) {
    const double theta = std::numbers::pi * (1.0 - static_cast<double>(j) / front);
    // The junctions exactly level with the centre (sin(pi) is 1.2e-16, not 0).
    const Vec2 u = j == 0       ? Vec2(-1.0, 0.0)
                   : j == front ? Vec2(1.0, 0.0)
                                : Vec2(std::cos(theta), std::sin(theta));
    const std::size_t i = static_cast<std::size_t>(frontFirst_ + j);
    const double r = frontCrossing(old, centre, theta, (old[i] - centre).norm());
    vertices_[i] = centre + r * u;
  }
  // The flanks keep their vertices where the material put them (a resampled flank would
  // diffuse its shape: linear interpolation of a wall shifted by a fraction of its spacing
  // each step smooths a 5 um bump to 1.4 um in 100 steps). When the feed has stretched the
  // top flank partition (top vertex to junction) beyond kWindowSplit spacings, a vertex is
  // inserted at its middle, on the old polyline, and the lowest one drops out; a wire that
  // moved back pushes the top one out and a vertex is added below the bottom.
  auto flank = [&](int count, bool isLeft) {
    const double spacing = flankLength / count;
    // Flank vertex k (0 = bottom) of this side, and the junction above the top one.
    auto at = [&](int k) -> Vec2& {
      return vertices_[static_cast<std::size_t>(isLeft ? k : n - k)];
    };
    const double fallbackX = isLeft ? old.front().x() : old.back().x();
    for (int guard = 0; guard <= count; ++guard) {
      const double gap = cy - at(count - 1).y();
      if (gap > kWindowSplit * spacing) {  // insert at the top, drop the bottom
        for (int k = 0; k + 1 < count; ++k) at(k) = at(k + 1);
        const double y = cy - 0.5 * gap;
        const double below = count > 1 ? at(count - 2).x() : fallbackX;
        at(count - 1) = Vec2(flankCrossing(old, y, centre.x(), isLeft, below), y);
      } else if (gap < 0.05 * spacing) {  // the wire moved back: push the top one out
        for (int k = count - 1; k > 0; --k) at(k) = at(k - 1);
        at(0) = Vec2(count > 1 ? at(1).x() : fallbackX, at(1).y() - spacing);
      } else {
        break;
      }
    }
  };
  flank(left, true);
  flank(right, false);
}

IngotProfile IngotProfile::offsetCopy(std::span<const double> du) const {
  IngotProfile copy = *this;
  copy.offset(du);
  return copy;
}

void IngotProfile::translate(const Vec2& d) {
  for (Vec2& v : vertices_) v += d;
}

double pointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

double IngotProfile::distanceTo(const Vec2& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < vertices_.size(); ++k)
    best = std::min(best, pointSegmentDistance(p, vertices_[k], vertices_[k + 1]));
  return best;
}

double IngotProfile::kerfWidth() const {
  double lo = vertices_.front().x(), hi = lo;
  for (const Vec2& v : vertices_) {
    lo = std::min(lo, v.x());
    hi = std::max(hi, v.x());
  }
  return hi - lo;
}

}  // namespace kerf::saw
