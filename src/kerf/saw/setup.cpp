#include "kerf/saw/setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "kerf/dem/contact_law.hpp"
#include "kerf/geom/intersection.hpp"
#include "kerf/saw/inflow.hpp"

namespace kerf::saw {
namespace {
// Random positions tried per grain before it counts as not fitting.
constexpr int kPlacementTries = 20000;
// The same in one sector ahead of the wire (grains.inflow_fill): a sector below the
// inflow's 5-10 % takes a grain that fits within tens of tries, and one that does not fit
// must not cost a whole gap's search in every sector.
constexpr int kSectorPlacementTries = 2000;

// Inside the kerf: the polygon of the profile closed by its bottom chord.
bool insideKerf(const Vec2& p, std::span<const Vec2> v) {
  bool inside = false;
  const std::size_t n = v.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    if (((v[i].y() > p.y()) != (v[j].y() > p.y())) &&
        (p.x() < (v[j].x() - v[i].x()) * (p.y() - v[i].y()) / (v[j].y() - v[i].y()) + v[i].x()))
      inside = !inside;
  }
  return inside;
}

double polygonArea(std::span<const Vec2> v) {
  double a = 0.0;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
    a += v[j].x() * v[i].y() - v[i].x() * v[j].y();
  return 0.5 * std::abs(a);
}

double maxEffectiveModulus(int material, const dem::PairTable& t) {
  double e = 0.0;
  for (int m = 0; m < dem::kMaterialCount; ++m) e = std::max(e, t(material, m).effectiveModulus);
  return e;
}

// A grain's centre: outside the wire and inside the kerf (the cheap reject before its
// vertices are tested).
bool centreInGap(const Vec2& q, const Vec2& wireCentre, double wireRadius,
                 std::span<const Vec2> v) {
  return (q - wireCentre).norm() >= wireRadius && insideKerf(q, v);
}

// A vertex: in the gap with kPlacementMargin to the wire, the profile and the zone's end
// (the grain is small against the kerf's curvature, so its vertices decide; the margin
// covers the chords' sag).
bool vertexInGap(const Vec2& q, const Vec2& wireCentre, double wireRadius, std::span<const Vec2> v,
                 double zoneEnd) {
  if ((q - wireCentre).norm() < wireRadius + kPlacementMargin) return false;
  if (!insideKerf(q, v)) return false;
  if (q.y() < zoneEnd + kPlacementMargin) return false;
  for (std::size_t k = 0; k + 1 < v.size(); ++k)
    if (pointSegmentDistance(q, v[k], v[k + 1]) < kPlacementMargin) return false;
  return true;
}

// No overlap with the grains placed so far: bounding spheres first, then exact, and a
// thin gap kept (the candidate grown slightly and tested again: cheap, rare).
bool clearOfGrains(const dem::World& world, const geom::ConvexPolyhedron& shape, const Pose& pose,
                   double r, double L) {
  const dem::GrainStore& g = world.grains();
  for (std::size_t j = 0; j < g.size(); ++j) {
    Vec3 d = g.pos[j] - pose.position;
    const double shift = L * std::round(d.z() / L);
    d.z() -= shift;
    if (d.norm() >= g.radius[j] + r + kPlacementMargin) continue;
    Pose other{g.pos[j], g.rot[j]};
    other.position.z() -= shift;
    const geom::ConvexPolyhedron& s = world.shapes()[g.shape[j]];
    const geom::ContactGeometry cg = geom::intersect(shape, pose, s, other);
    if (cg.overlapping && cg.volume > 0.0) return false;
    const geom::ConvexPolyhedron grown = shape.scaled(1.0 + kPlacementMargin / r);
    const geom::ContactGeometry cg2 = geom::intersect(grown, pose, s, other);
    if (cg2.overlapping && cg2.volume > 0.0) return false;
  }
  return true;
}

// The box to draw positions from: the profile's bounding box above the zone's end.
struct PlacementBox {
  double xmin, xmax, ymin, ymax;
};
PlacementBox placementBox(std::span<const Vec2> v, double zoneEnd) {
  PlacementBox b{v[0].x(), v[0].x(), v[0].y(), v[0].y()};
  for (const Vec2& p : v) {
    b.xmin = std::min(b.xmin, p.x());
    b.xmax = std::max(b.xmax, p.x());
    b.ymin = std::min(b.ymin, p.y());
    b.ymax = std::max(b.ymax, p.y());
  }
  b.ymin = std::max(b.ymin, zoneEnd);
  return b;
}
}  // namespace

std::vector<GrainTemplate> drawGrains(const GrainDrawParams& p, geom::Rng& rng, dem::World& world,
                                      SetupInfo& setup, double& maxRadius) {
  geom::GritDistribution sic(*p.grit);
  if (p.minDiameter > 0.0) sic.setLowerBound(p.minDiameter);
  if (p.maxDiameter > 0.0) sic.setUpperBound(p.maxDiameter);
  geom::GritDistribution debris(*p.grit, p.debrisD50Ratio);
  if (p.debrisMinDiameter > 0.0) debris.setLowerBound(p.debrisMinDiameter);
  std::vector<GrainTemplate> templates;
  maxRadius = 0.0;
  auto add = [&](geom::Grain grain, std::uint8_t material) {
    const double volume = grain.shape.massProperties().volume;
    maxRadius = std::max(maxRadius, grain.shape.circumradius());
    (material == dem::kSiliconCarbide ? setup.sicVolume : setup.debrisVolume) += volume;
    GrainTemplate t;
    t.material = material;
    t.shapeClass = static_cast<std::uint8_t>(grain.shapeClass);
    t.dEq = grain.dEq;
    t.shape = world.addShape(std::move(grain.shape));
    templates.push_back(t);
  };
  for (int i = 0; i < p.count; ++i)
    add(geom::drawGrain(p.mode, sic, p.shape, rng), dem::kSiliconCarbide);
  setup.sicGrains = p.count;
  const double debrisTarget = p.debrisVolumeFraction * setup.sicVolume;
  while (setup.debrisVolume < debrisTarget) {
    add(geom::drawGrain(geom::ShapeMode::Normal, debris, p.shape, rng), dem::kSilicon);
    ++setup.debrisGrains;
  }
  world.grains().reserve(templates.size());
  return templates;
}

void addWire(const ProcessParams& p, double zMargin, dem::World& world, SetupInfo& setup) {
  const double L = p.periodLength, rw = p.wireRadius;
  dem::Piece wirePiece;
  wirePiece.shape =
      world.addShape(geom::ConvexPolyhedron::prism(p.wireSides, rw, 0.5 * L + zMargin));
  wirePiece.material = dem::kSteel;
  wirePiece.kind = dem::PieceKind::Wire;
  wirePiece.pose.position = Vec3::Zero();  // relative to the wire centre (z = L/2)
  wirePiece.spansZ = true;
  world.pieces().push_back(wirePiece);
  dem::WireState& w = world.wire();
  w.mass = dem::kMaterials[dem::kSteel].density * M_PI * rw * rw * p.wireInertiaLength;
  w.damping = w.mass / p.wireDampingTime;
  w.position = Vec3(0, 0, 0.5 * L);
  w.velocity = Vec3(0, 0, p.wireSpeed);
  w.appliedForce = Vec3(0, p.lappingForce, 0);
  setup.wireMass = w.mass;
  setup.lappingForce = w.appliedForce.y();
}

double zoneEndY(const IngotProfile& profile, double wireY, double zoneBehindWire) {
  const auto v = profile.vertices();
  const double flankEnd = std::max(v.front().y(), v.back().y());
  if (zoneBehindWire <= 0.0) return flankEnd;
  return std::max(flankEnd, wireY - zoneBehindWire);
}

namespace {
// Grain `t` at a random spot drawn by `draw(rng, c)` (a centre c; false: no room on that
// draw), tried up to `tries` times: the centre in the gap, every vertex in the gap and ahead of the
// zone's end, clear of the other grains. Adds it and returns true when it fits.
template <class Draw>
bool placeOne(dem::World& world, const IngotProfile& profile, const ProcessParams& p,
              std::span<const GrainTemplate> templates, std::size_t t, double zoneEnd, int tries,
              geom::Rng& rng, Draw draw) {
  const double L = p.periodLength, rw = p.wireRadius;
  const auto v = profile.vertices();
  const Vec2 wc(world.wire().position.x(), world.wire().position.y());
  const GrainTemplate& tp = templates[t];
  const geom::ConvexPolyhedron& shape = world.shapes()[tp.shape];
  const double r = shape.circumradius();
  for (int attempt = 0; attempt < tries; ++attempt) {
    Vec3 c;
    if (!draw(rng, c) || !centreInGap(Vec2(c.x(), c.y()), wc, rw, v)) continue;
    const Quat rot = rng.rotation();
    const bool inside =
        std::all_of(shape.vertices().begin(), shape.vertices().end(), [&](const Vec3& vb) {
          const Vec3 vw = rot * vb + c;
          return vertexInGap(Vec2(vw.x(), vw.y()), wc, rw, v, zoneEnd);
        });
    if (!inside || !clearOfGrains(world, shape, Pose{c, rot}, r, L)) continue;
    const double rho = dem::kMaterials[tp.material].density;
    const auto& mp = shape.massProperties();
    world.grains().add(static_cast<std::uint32_t>(t), tp.shape, tp.material, tp.shapeClass,
                       rho * mp.volume, r, 0.5 * tp.dEq, rho * mp.principalMoments, c, rot);
    return true;
  }
  return false;
}
}  // namespace

std::size_t placeGrains(dem::World& world, const IngotProfile& profile, const ProcessParams& p,
                        std::span<const GrainTemplate> templates,
                        std::span<const std::size_t> which, geom::Rng& rng,
                        std::vector<std::size_t>* unplaced) {
  const double L = p.periodLength;
  const auto v = profile.vertices();
  const double zoneEnd = zoneEndY(profile, world.wire().position.y(), p.zoneBehindWire);
  const PlacementBox box = placementBox(v, zoneEnd);
  auto draw = [&](geom::Rng& g, Vec3& c) {
    c = Vec3(g.uniform(box.xmin, box.xmax), g.uniform(box.ymin, box.ymax), g.uniform(0.0, L));
    return true;
  };
  std::size_t count = 0;
  for (std::size_t t : which) {
    if (!placeOne(world, profile, p, templates, t, zoneEnd, kPlacementTries, rng, draw)) {
      if (unplaced == nullptr) break;  // initial placement: the caller decides
      unplaced->push_back(t);          // re-insertion: the others still get their turn
      continue;
    }
    ++count;
  }
  return count;
}

bool placeInSector(dem::World& world, const IngotProfile& profile, const ProcessParams& p,
                   std::span<const GrainTemplate> templates, std::size_t t, int sector, int sectors,
                   geom::Rng& rng) {
  const double L = p.periodLength, rw = p.wireRadius;
  const auto v = profile.vertices();
  const Vec2 wc(world.wire().position.x(), world.wire().position.y());
  const double zoneEnd = zoneEndY(profile, wc.y(), p.zoneBehindWire);
  const double angle = inflowSectorAngle(sectors), a0 = sector * angle;
  // The centre uniform by area in the sector's part of the gap: an angle in the sector,
  // then a radius between the wire and the profile along that ray (the vertex tests decide
  // whether the grain fits there: a flat-lying grain fits where its bounding sphere does
  // not).
  auto draw = [&](geom::Rng& g, Vec3& c) {
    const double theta = a0 + g.uniform(0.0, angle);
    const double rOut = rayToProfile(v, wc, theta);
    const double u = g.uniform(0.0, 1.0);
    const double z = g.uniform(0.0, L);
    if (!(rOut > rw)) return false;
    const double rad = std::sqrt(rw * rw + u * (rOut * rOut - rw * rw));
    c = Vec3(wc.x() + rad * std::cos(theta), wc.y() + rad * std::sin(theta), z);
    return true;
  };
  return placeOne(world, profile, p, templates, t, zoneEnd, kSectorPlacementTries, rng, draw);
}

void placeInitialGrains(dem::World& world, const IngotProfile& profile, const ProcessParams& p,
                        std::span<const GrainTemplate> templates, geom::Rng& rng,
                        SetupInfo& setup) {
  // Random order first (each grain's spot is independent of its size); where that jams
  // before all grains fit, start again from the same random state with the largest grains
  // first, which packs far denser (the small ones fill the holes between the large).
  std::vector<std::size_t> all(templates.size());
  std::iota(all.begin(), all.end(), 0);
  const auto rngStart = rng.state();
  std::size_t placed = placeGrains(world, profile, p, templates, all, rng);
  if (placed < all.size()) {
    world.grains().compact(std::vector<std::uint8_t>(world.grains().size(), 0));
    rng.setState(rngStart);
    std::stable_sort(all.begin(), all.end(), [&templates](std::size_t a, std::size_t b) {
      return templates[a].dEq > templates[b].dEq;
    });
    setup.placement = "largest first";
    placed = placeGrains(world, profile, p, templates, all, rng);
  }
  if (placed < all.size())
    throw std::runtime_error(
        "could not place grain " + std::to_string(placed + 1) + " of " +
        std::to_string(all.size()) +
        " without overlap in the initial gap, even largest first: too many grains for "
        "ingot.initial_gap_um / domain.length_mm (a wider gap or fewer grains)");
}

void IngotPieces::build(const IngotProfile& profile, const ProcessParams& p, double zMargin,
                        dem::World& world) {
  along_ = p.elementsAlongWire;
  L_ = p.periodLength;
  thickness_ = p.ingotThickness;
  zMargin_ = zMargin;
  first_.resize(static_cast<std::size_t>(profile.partitionCount()));
  area_.resize(static_cast<std::size_t>(profile.partitionCount()));
  update(profile, world, true);
}

void IngotPieces::rebuild(const IngotProfile& profile, dem::World& world) {
  update(profile, world, false);
}

void IngotPieces::update(const IngotProfile& profile, dem::World& world, bool firstTime) {
  const int np = profile.partitionCount();
  for (int k = 0; k < np; ++k) {
    const auto quad = profile.element(k, thickness_);
    area_[k] = profile.length(k) * L_;
    for (int e = 0; e < along_; ++e) {
      const bool spans = along_ == 1;
      const double z0 = spans ? -zMargin_ : L_ * e / along_;
      const double z1 = spans ? L_ + zMargin_ : L_ * (e + 1) / along_;
      auto shape = geom::ConvexPolyhedron::extrudedPolygon(quad, z0, z1);
      if (!firstTime) {
        world.replaceShape(world.pieces()[first_[k] + e].shape, std::move(shape));
        continue;
      }
      dem::Piece pc;
      pc.shape = world.addShape(std::move(shape));
      pc.material = dem::kSilicon;
      pc.kind = dem::PieceKind::Ingot;
      pc.partition = k;
      pc.spansZ = spans;
      if (e == 0) first_[k] = static_cast<std::uint32_t>(world.pieces().size());
      world.pieces().push_back(pc);
    }
  }
}

void chooseTimeStep(const dem::World& world, const ProcessParams& p, SetupInfo& setup) {
  // C min sqrt(m / k_ref) with the law's reference stiffness (E* L_c for the volumetric
  // law), or set; a whole number per period.
  const dem::GrainStore& g = world.grains();
  double dt = p.dtGiven;
  if (dt <= 0.0) {
    dt = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < g.size(); ++i)
      dt = std::min(dt, dem::contactTimeStep(p.world.normalLaw, g.mass[i],
                                             maxEffectiveModulus(g.material[i], p.world.pairs),
                                             g.lc[i], p.dtSafety));
  }
  // Checked before the conversion to int (which overflowed into nonsense step counts).
  const double perPeriod = p.period / dt;
  if (!(dt > 0.0) || !std::isfinite(dt) || !(perPeriod <= kMaxDemStepsPerPeriod)) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "the DEM time step dt = %.3g s (%s, contact.stiffness_scale = %.3g) gives "
                  "%.3g DEM steps per process step of process.period_us = %.6g; allowed: a "
                  "finite dt > 0 and at most %.0e DEM steps per process step (dt ~ "
                  "1/sqrt(contact.stiffness_scale); or set contact.dt_s)",
                  dt, p.dtGiven > 0.0 ? "contact.dt_s" : "from contact.dt_safety", p.stiffnessScale,
                  perPeriod, p.period * 1e6, kMaxDemStepsPerPeriod);
    throw SetupError(buf);
  }
  setup.demStepsPerPeriod = std::max(1, static_cast<int>(std::ceil(perPeriod - 1e-9)));
  setup.timeStep = p.period / setup.demStepsPerPeriod;
}

double gapVolume(const IngotProfile& profile, const ProcessParams& p) {
  const double rw = p.wireRadius;
  const double wireArea = 0.5 * p.wireSides * rw * rw * std::sin(2 * M_PI / p.wireSides);
  return (polygonArea(profile.vertices()) - wireArea) * p.periodLength;
}

}  // namespace kerf::saw
