// grains.inflow_fill's move (saw/inflow_fill.hpp) on the `tiny` preset's initial placement,
// and the process with the key: the sectors ahead of the wire are filled towards a
// prescribed fraction from behind the wire, farthest behind first, without overlap, and
// the grain count is kept.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <vector>

#include "kerf/config/presets.hpp"
#include "kerf/saw/inflow.hpp"
#include "kerf/saw/inflow_fill.hpp"
#include "kerf/saw/process.hpp"
#include "process/grain_overlap.hpp"

using namespace kerf;

namespace {
// The set-up of SawingProcess's constructor, kept open for the test.
struct Scene {
  Config config;
  saw::ProcessParams params;
  geom::Rng rng;
  dem::World world;
  saw::IngotProfile profile;
  saw::IngotPieces ingot;
  std::vector<saw::GrainTemplate> templates;
  saw::SetupInfo setup;

  explicit Scene(const Config& c) : config(c), params(c), rng(params.seed), world(params.world) {
    profile = saw::IngotProfile::initialKerf(Vec2::Zero(), params.wireRadius, params.initialGap,
                                             params.flankPartitions, params.frontPartitions,
                                             params.initialSideGap);
    double maxRadius = 0.0;
    templates = saw::drawGrains(params.grains, rng, world, setup, maxRadius);
    const double zMargin = 2.0 * maxRadius + params.world.skin;
    saw::addWire(params, zMargin, world, setup);
    ingot.build(profile, params, zMargin, world);
    saw::placeInitialGrains(world, profile, params, templates, rng, setup);
  }
  saw::SectorFill fill() const {
    return saw::sectorFill(profile.vertices(), Vec2(0, 0), params.wireRadius, params.periodLength,
                           world.grains());
  }
  double aheadFraction() const {
    const saw::SectorFill f = fill();
    double gap = 0.0, grains = 0.0;
    for (int s = 0; s < saw::kInflowSectors; ++s) {
      gap += f.gap[s];
      grains += f.grains[s];
    }
    return grains / gap;
  }
};

}  // namespace

TEST(InflowFill, NoDeficitMovesNothing) {
  // At fraction 0 no sector has a deficit: nothing moves, nothing is drawn.
  Scene s(config::presetConfig("tiny"));
  const auto before = s.world.grains().pos;
  std::vector<std::size_t> waiting;
  const saw::InflowFill f =
      saw::fillAhead(s.world, s.profile, s.params, s.templates, 0.0, waiting, s.rng);
  EXPECT_EQ(f.movedFromBehind, 0);
  EXPECT_EQ(f.placedAhead, 0);
  EXPECT_TRUE(waiting.empty());
  ASSERT_EQ(s.world.grains().pos.size(), before.size());
  EXPECT_EQ(std::memcmp(before.data(), s.world.grains().pos.data(), before.size() * sizeof(Vec3)),
            0);
}

TEST(InflowFill, SectorsAheadFillFromTheFarthestBehind) {
  // Ask for twice the initial fraction ahead: the grains behind the wire's centre are
  // the donors, the farthest behind first; each sector ends at most half the largest
  // grain above its target; the count is kept (placed ahead or waiting); no overlap.
  Scene s(config::presetConfig("tiny"));
  const auto& g = s.world.grains();
  const double phi0 = s.aheadFraction();
  ASSERT_GT(phi0, 0.0);
  const std::size_t n = g.size();
  std::vector<std::pair<double, std::uint32_t>> behind;  // (y, id)
  for (std::size_t i = 0; i < n; ++i)
    if (g.pos[i].y() < 0.0) behind.emplace_back(g.pos[i].y(), g.id[i]);
  std::sort(behind.begin(), behind.end());
  ASSERT_GT(behind.size(), 10u);
  double vmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) vmax = std::max(vmax, saw::grainVolume(g, i));

  std::vector<std::size_t> waiting;
  const double target = 2.0 * phi0;
  const saw::SectorFill f0 = s.fill();
  const saw::InflowFill f =
      saw::fillAhead(s.world, s.profile, s.params, s.templates, target, waiting, s.rng);
  ASSERT_GT(f.movedFromBehind, 0);
  EXPECT_EQ(g.size() + waiting.size(), n);
  EXPECT_EQ(static_cast<std::size_t>(f.placedAhead) + waiting.size(),
            static_cast<std::size_t>(f.movedFromBehind));
  // The donors were the farthest behind: the ids moved are the first movedFromBehind of
  // the sorted list, and they are no longer behind (placed ahead or waiting).
  std::set<std::uint32_t> moved;
  for (int k = 0; k < f.movedFromBehind; ++k) moved.insert(behind[k].second);
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (moved.count(g.id[i])) {
      EXPECT_GE(g.pos[i].y(), 0.0) << "grain " << g.id[i];
    }
  }
  // The ahead volume grew by what was placed there, and no sector overshoots its target
  // by more than half a grain (a sector takes a grain only while its deficit exceeds half
  // of it).
  const saw::SectorFill f1 = s.fill();
  double grew = 0.0;
  for (int k = 0; k < saw::kInflowSectors; ++k) {
    grew += f1.grains[k] - f0.grains[k];
    EXPECT_LE(f1.grains[k], std::max(f0.grains[k], target * f1.gap[k]) + 0.5 * vmax) << k;
  }
  EXPECT_GT(grew, 0.0);
  // tiny's gap (12 um) takes its F800 grains (4-12 um) lying flat: 24 of the 25 taken
  // from behind went ahead, and the fraction ahead rose from 0.035 to 0.068 of the
  // target 0.070. At least three quarters must go ahead and the fraction rise by half.
  EXPECT_LE(4 * waiting.size(), static_cast<std::size_t>(f.movedFromBehind));
  EXPECT_GT(s.aheadFraction(), 1.5 * phi0);
  const kerf::testing::GrainOverlaps o =
      kerf::testing::grainOverlaps(s.world, s.params.periodLength);
  EXPECT_EQ(o.overlapping, 0) << "first: grains " << o.firstI << " and " << o.firstJ;
}

TEST(InflowFillSlow, KeepsTheGrainCountAndMovesGrainsAhead) {
  // tiny with a zone behind the wire, renewal and the inflow fill: after three steps every
  // grain is in the zone or waiting, and the fill has moved grains from behind (the
  // random placement leaves some sectors below the mean fraction, so it acts at once),
  // counted as lost on top of what the renewal alone loses.
  Config c = config::presetConfig("tiny");
  c.process.period_us = 0.3;
  c.grains.zone_behind_wire_um = 40.0;
  c.grains.replenish = true;
  saw::SawingProcess off(c);
  c.grains.inflow_fill = true;
  saw::SawingProcess on(c);
  EXPECT_GT(on.setup().inflowVolumeFraction, 0.0);
  EXPECT_EQ(on.setup().inflowVolumeFraction, off.setup().inflowVolumeFraction);
  for (int k = 0; k < 3; ++k) {
    off.runStep();
    on.runStep();
  }
  EXPECT_EQ(static_cast<int>(on.world().grains().size() + on.grainsWaiting()), c.grains.count);
  EXPECT_GT(on.steps().back().grainsLost, off.steps().back().grainsLost);
}
