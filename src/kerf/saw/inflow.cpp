#include "kerf/saw/inflow.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "kerf/dem/materials.hpp"
#include "kerf/saw/inflow_fill.hpp"
#include "kerf/saw/setup.hpp"

namespace kerf::saw {
namespace {
// Samples per sector of the gap's area integral (midpoint rule in the angle): the profile's
// distance from the wire varies smoothly over a sector, and 32 samples put the rule's error
// far below a grain's volume.
constexpr int kSamplesPerSector = 32;
// Donors in a row that may miss a sector before it takes no more in this step.
constexpr int kMaxSectorMisses = 3;
}  // namespace

double rayToProfile(std::span<const Vec2> v, const Vec2& origin, double theta) {
  const Vec2 d(std::cos(theta), std::sin(theta));
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < v.size(); ++k) {
    // origin + t d = a + u (b - a): t along the ray, u along the segment.
    const Vec2 a = v[k], e = v[k + 1] - v[k], w = a - origin;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-30) continue;  // parallel: the neighbouring segments decide
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

int inflowSector(const Vec2& p, const Vec2& wireCentre, int sectors) {
  const Vec2 r = p - wireCentre;
  if (r.y() < 0.0) return -1;
  const double a = std::atan2(r.y(), r.x());  // in [0, pi]
  return std::clamp(static_cast<int>(a / inflowSectorAngle(sectors)), 0, sectors - 1);
}

double grainVolume(const dem::GrainStore& grains, std::size_t i) {
  return grains.mass[i] / dem::kMaterials[grains.material[i]].density;
}

SectorFill sectorFill(std::span<const Vec2> profile, const Vec2& wireCentre, double wireRadius,
                      double length, const dem::GrainStore& grains, int sectors) {
  SectorFill f;
  const auto n = static_cast<std::size_t>(sectors);
  f.gap.assign(n, 0.0);
  f.grains.assign(n, 0.0);
  f.widest.assign(n, 0.0);
  const double angle = inflowSectorAngle(sectors), dTheta = angle / kSamplesPerSector;
  for (int s = 0; s < sectors; ++s) {
    double area = 0.0;
    for (int j = 0; j < kSamplesPerSector; ++j) {
      const double theta = s * angle + (j + 0.5) * dTheta;
      const double r = rayToProfile(profile, wireCentre, theta);
      if (!(std::isfinite(r) && r > wireRadius)) continue;
      area += 0.5 * (r * r - wireRadius * wireRadius);
      f.widest[static_cast<std::size_t>(s)] =
          std::max(f.widest[static_cast<std::size_t>(s)], r - wireRadius);
    }
    f.gap[static_cast<std::size_t>(s)] = area * dTheta * length;
  }
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const int s = inflowSector(Vec2(grains.pos[i].x(), grains.pos[i].y()), wireCentre, sectors);
    if (s >= 0) f.grains[static_cast<std::size_t>(s)] += grainVolume(grains, i);
  }
  return f;
}

InflowFill fillAhead(dem::World& world, const IngotProfile& profile, const ProcessParams& p,
                     std::span<const GrainTemplate> templates, double inflowFraction,
                     std::vector<std::size_t>& waiting, geom::Rng& rng) {
  InflowFill out;
  dem::GrainStore& g = world.grains();
  auto volumeOf = [&](std::size_t id) {
    return world.shapes()[templates[id].shape].massProperties().volume;
  };
  const Vec2 wc(world.wire().position.x(), world.wire().position.y());
  const int sectors = p.inflowSectors;
  const SectorFill f = sectorFill(profile.vertices(), wc, p.wireRadius, p.periodLength, g, sectors);
  double deficit = 0.0;
  std::vector<double> need(static_cast<std::size_t>(sectors), 0.0);
  for (std::size_t k = 0; k < need.size(); ++k) {
    need[k] = inflowFraction * f.gap[k] - f.grains[k];
    deficit += std::max(need[k], 0.0);
  }
  if (!(deficit > 0.0)) return out;
  std::vector<std::size_t> donors = std::move(waiting);
  waiting.clear();
  double offered = 0.0;
  for (const std::size_t id : donors) offered += volumeOf(id);
  std::vector<std::size_t> behind;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.pos[i].y() < wc.y()) behind.push_back(i);
  std::stable_sort(behind.begin(), behind.end(),
                   [&g](std::size_t a, std::size_t b) { return g.pos[a].y() < g.pos[b].y(); });
  std::vector<std::uint8_t> keep(g.size(), 1);
  for (const std::size_t i : behind) {
    if (!(offered < deficit)) break;
    keep[i] = 0;
    donors.push_back(g.id[i]);
    offered += volumeOf(g.id[i]);
    ++out.movedFromBehind;
  }
  if (out.movedFromBehind > 0) world.remapGrains(g.compact(keep));
  // Each donor goes to the open sector with the largest deficit that exceeds half its
  // volume, else the next such sector; a sector closes after kMaxSectorMisses donors in a
  // row did not fit there (its gap is thinner than what is on offer). A donor is not tried
  // where half its equivalent diameter exceeds the sector's widest gap less the placement's
  // clearances: it cannot fit there lying flat (a cube's side is 0.81 d_eq, a prolate or
  // oblate grain's smallest extent about 0.6 d_eq), so it would only close the sector.
  std::vector<int> misses(static_cast<std::size_t>(sectors), 0), order(misses.size());
  std::vector<std::size_t> rest;
  for (const std::size_t id : donors) {
    const double v = volumeOf(id);
    const double half = 0.5 * templates[id].dEq;
    for (int k = 0; k < sectors; ++k) order[static_cast<std::size_t>(k)] = k;
    std::stable_sort(order.begin(), order.end(), [&need](int a, int b) {
      return need[static_cast<std::size_t>(a)] > need[static_cast<std::size_t>(b)];
    });
    bool placed = false;
    for (const int sct : order) {
      const auto k = static_cast<std::size_t>(sct);
      if (!(need[k] > 0.5 * v)) break;  // sorted: no later sector needs it either
      if (misses[k] >= kMaxSectorMisses || half > f.widest[k] - 2.0 * kPlacementMargin) continue;
      if (placeInSector(world, profile, p, templates, id, sct, sectors, rng)) {
        need[k] -= v;
        misses[k] = 0;
        placed = true;
        break;
      }
      ++misses[k];
    }
    if (placed)
      ++out.placedAhead;
    else
      rest.push_back(id);
  }
  waiting = std::move(rest);
  return out;
}

}  // namespace kerf::saw
