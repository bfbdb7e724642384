// Grain shapes and grit sizes (MODEL.md 5, paper section 6).
#include "kerf/geom/grains.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

namespace kerf::geom {

std::optional<ShapeMode> parseShapeMode(std::string_view name) {
  if (name == "normal") return ShapeMode::Normal;
  if (name == "prolate") return ShapeMode::Prolate;
  if (name == "oblate") return ShapeMode::Oblate;
  if (name == "mixture") return ShapeMode::Mixture;
  return std::nullopt;
}

const char* shapeClassName(ShapeClass c) {
  switch (c) {
    case ShapeClass::Normal:
      return "normal";
    case ShapeClass::Prolate:
      return "prolate";
    case ShapeClass::Oblate:
      return "oblate";
  }
  return "unknown";
}

const std::vector<GritSpec>& knownGrits() {
  // FEPA 42-2:2006 / ISO 8486-2 micrograins F230-F1200, sedimentation-tube values
  // (ds3 max, ds50 nominal, ds94 min) in um. F400-F800 as in MODEL.md 5; the others
  // are the same table's rows (verify against the standard before relying on them).
  static const std::vector<GritSpec> grits = {
      {"F230", 82.0, 53.0, 34.0}, {"F240", 70.0, 44.5, 28.0}, {"F280", 59.0, 36.5, 22.0},
      {"F320", 49.0, 29.2, 16.5}, {"F360", 40.0, 22.8, 12.0}, {"F400", 32.0, 17.3, 8.0},
      {"F500", 25.0, 12.8, 5.0},  {"F600", 19.0, 9.3, 3.0},   {"F800", 14.0, 6.5, 2.0},
      {"F1000", 10.0, 4.5, 1.0},  {"F1200", 7.0, 3.0, 1.0},
  };
  return grits;
}

const GritSpec* findGrit(std::string_view name) {
  auto upper = [](std::string_view s) {
    std::string r(s);
    for (auto& ch : r) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    return r;
  };
  const std::string key = upper(name);
  for (const auto& g : knownGrits())
    if (g.name == key) return &g;
  return nullptr;
}

GritDistribution::GritDistribution(const GritSpec& spec, double sizeFactor) {
  // sigma_ln from the two limits: ds3 is the 97 % quantile (z = 1.881), ds94 the 6 %
  // quantile (z = -1.555); the smaller sigma keeps both limits (MODEL.md 5, choice).
  const double um = 1e-6 * sizeFactor;
  median_ = spec.ds50_um * um;
  lo_ = spec.ds94_min_um * um;
  hi_ = spec.ds3_max_um * um;
  sigma_ = std::min(std::log(spec.ds3_max_um / spec.ds50_um) / 1.881,
                    std::log(spec.ds50_um / spec.ds94_min_um) / 1.555);
}

double GritDistribution::sample(Rng& rng) const {
  // Rejection: at most a few % of draws fall outside [lo, hi] (>= 3 % above ds3 by
  // construction), so the loop ends after one or two tries.
  for (;;) {
    const double d = median_ * std::exp(sigma_ * rng.normal());
    if (d >= lo_ && d <= hi_) return d;
  }
}

Grain makeGrain(ShapeClass shapeClass, double d, const ShapeParams& params, Rng& rng) {
  // Starting bodies (paper section 6): cube, 2x1x1 (prolate), 2x2x1 (oblate).
  Vec3 half(0.5, 0.5, 0.5);
  if (shapeClass == ShapeClass::Prolate) half = {1.0, 0.5, 0.5};
  if (shapeClass == ShapeClass::Oblate) half = {1.0, 1.0, 0.5};
  const double depth =
      shapeClass == ShapeClass::Normal ? params.cutDepthNormal : params.cutDepthElongated;
  ConvexPolyhedron body = ConvexPolyhedron::box(half);
  for (int k = 0; k < params.cuts; ++k) {
    const Vec3 n = rng.unitVector();
    const double frac = rng.uniform(0.0, depth);
    // Measured from the supporting plane: remove frac of the current extent along n.
    const auto& v = body.vertices();
    double lo = v.front().dot(n), hi = lo;
    for (const auto& p : v) {
      lo = std::min(lo, p.dot(n));
      hi = std::max(hi, p.dot(n));
    }
    ConvexPolyhedron cut = body.clipped({n, hi - frac * (hi - lo)});
    if (!cut.empty()) body = std::move(cut);
  }
  body = body.centredPrincipal();
  Grain g;
  g.shapeClass = shapeClass;
  g.dEq = d;
  g.shape = body.scaled(d / body.equivalentDiameter());
  return g;
}

Grain drawGrain(ShapeMode mode, const GritDistribution& sizes, const ShapeParams& params,
                Rng& rng) {
  ShapeClass c = ShapeClass::Normal;
  switch (mode) {
    case ShapeMode::Normal:
      c = ShapeClass::Normal;
      break;
    case ShapeMode::Prolate:
      c = ShapeClass::Prolate;
      break;
    case ShapeMode::Oblate:
      c = ShapeClass::Oblate;
      break;
    case ShapeMode::Mixture:
      c = static_cast<ShapeClass>(std::min<std::uint64_t>(2, rng.next() % 3));
      break;
  }
  const double d = sizes.sample(rng);
  return makeGrain(c, d, params, rng);
}

double aspectRatio(const ConvexPolyhedron& shape) {
  const double ex = shape.extent(Vec3::UnitX()), ey = shape.extent(Vec3::UnitY()),
               ez = shape.extent(Vec3::UnitZ());
  const double mn = std::min({ex, ey, ez}), mx = std::max({ex, ey, ez});
  return mn > 0.0 ? mx / mn : 0.0;
}

}  // namespace kerf::geom
