#pragma once
// Grain shapes (MODEL.md 5, paper section 6) and grit size distributions
// (FEPA 42-2 micrograins, sedimentation values).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kerf/geom/convex_polyhedron.hpp"
#include "kerf/geom/random.hpp"

namespace kerf::geom {

enum class ShapeClass : std::uint8_t { Normal = 0, Prolate = 1, Oblate = 2 };
enum class ShapeMode : std::uint8_t { Normal, Prolate, Oblate, Mixture };
std::optional<ShapeMode> parseShapeMode(std::string_view name);  // "normal", ...
const char* shapeClassName(ShapeClass c);

struct GritSpec {
  std::string name;
  double ds3_max_um;   // 3 % of grains are larger
  double ds50_um;      // median
  double ds94_min_um;  // 94 % are larger
};
/// Known grits, coarse to fine.
const std::vector<GritSpec>& knownGrits();
const GritSpec* findGrit(std::string_view name);

/// Log-normal with median ds50, sigma_ln = min(ln(ds3/ds50)/1.881, ln(ds50/ds94)/1.555),
/// truncated to [ds94, ds3] (MODEL.md 5). Diameters in metres.
class GritDistribution {
 public:
  explicit GritDistribution(const GritSpec& spec, double sizeFactor = 1.0);
  double sample(Rng& rng) const;  // volume-equivalent diameter [m]
  double median() const { return median_; }
  double sigmaLn() const { return sigma_; }
  double lower() const { return lo_; }
  double upper() const { return hi_; }
  /// Raises the lower truncation (reduced models drop the finest grains); never below ds94.
  void setLowerBound(double d) { lo_ = std::min(std::max(lo_, d), hi_); }
  /// Lowers the upper truncation (a diagnostic: drop the coarsest grains); never above ds3
  /// nor below the lower bound.
  void setUpperBound(double d) { hi_ = std::max(std::min(hi_, d), lo_); }

 private:
  double median_, sigma_, lo_, hi_;
};

struct ShapeParams {
  int cuts = 8;
  double cutDepthNormal = 0.3;
  double cutDepthElongated = 0.1;
};

struct Grain {
  ConvexPolyhedron shape;  // centroid at origin, principal axes = x, y, z
  ShapeClass shapeClass = ShapeClass::Normal;
  double dEq = 0.0;  // volume-equivalent diameter [m]
};

/// One grain: start from a cube / 2x1x1 / 2x2x1 cuboid, cut with random planes, scale
/// to volume-equivalent diameter d. Deterministic for a given rng state.
Grain makeGrain(ShapeClass shapeClass, double d, const ShapeParams& params, Rng& rng);
/// Draws the shape class of `mode` (mixture: equal chances) and the size, then makeGrain.
Grain drawGrain(ShapeMode mode, const GritDistribution& sizes, const ShapeParams& params, Rng& rng);

/// Longest / shortest principal extent (extents along the principal axes).
double aspectRatio(const ConvexPolyhedron& centredPrincipal);

}  // namespace kerf::geom
