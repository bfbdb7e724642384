// grains.renewal_fraction (docs/MODEL.md 5, "Slurry renewal between steps"): after each
// process step that fraction of the grains in the zone is put back at random free spots.
// Against a twin run without renewal (the same DEM period, so every grain that is not
// renewed ends the step where the twin's does), exactly round(f N) grains have moved, none
// overlaps another, and the grain count is kept.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "kerf/config/presets.hpp"
#include "kerf/saw/process.hpp"
#include "process/grain_overlap.hpp"

using namespace kerf;

namespace {
std::map<std::uint32_t, Vec3> positionsById(const saw::SawingProcess& p) {
  std::map<std::uint32_t, Vec3> out;
  const dem::GrainStore& g = p.world().grains();
  for (std::size_t i = 0; i < g.size(); ++i) out[g.id[i]] = g.pos[i];
  return out;
}

// Grains of `a` that are not where `b` has them (or that `b` lacks).
int moved(const std::map<std::uint32_t, Vec3>& a, const std::map<std::uint32_t, Vec3>& b) {
  int n = 0;
  for (const auto& [id, pos] : a) {
    const auto it = b.find(id);
    if (it == b.end() || it->second != pos) ++n;
  }
  return n;
}

Config shortTiny() {
  Config c = config::presetConfig("tiny");
  c.process.period_us = 0.3;  // a short period: the test is about what happens after it
  return c;
}
}  // namespace

TEST(Renewal, RenewsTheGivenFractionAndKeepsTheCount) {
  Config c = shortTiny();
  saw::SawingProcess twin(c);
  c.grains.renewal_fraction = 0.5;
  saw::SawingProcess renewed(c);
  twin.runStep();
  renewed.runStep();
  ASSERT_EQ(twin.steps().back().grainsLost, 0) << "the test needs a step that loses none";
  const auto a = positionsById(renewed), b = positionsById(twin);
  // Every grain renewed finds a spot in tiny's wide initial gap (none waits), and a renewed
  // grain's new spot is a fresh random draw: it cannot coincide with its old one.
  EXPECT_EQ(renewed.grainsWaiting(), 0u);
  EXPECT_EQ(static_cast<int>(renewed.world().grains().size()), c.grains.count);
  EXPECT_EQ(moved(a, b), static_cast<int>(std::llround(0.5 * c.grains.count)));
  const kerf::testing::GrainOverlaps o =
      kerf::testing::grainOverlaps(renewed.world(), renewed.params().periodLength);
  EXPECT_EQ(o.overlapping, 0) << "first: grains " << o.firstI << " and " << o.firstJ;
}

TEST(Renewal, FullRenewalMovesEveryGrainAndZeroNone) {
  Config c = shortTiny();
  saw::SawingProcess twin(c);
  c.grains.renewal_fraction = 1.0;
  saw::SawingProcess full(c);
  c.grains.renewal_fraction = 0.0;
  saw::SawingProcess zero(c);
  twin.runStep();
  full.runStep();
  zero.runStep();
  const auto b = positionsById(twin);
  EXPECT_EQ(moved(positionsById(full), b) + static_cast<int>(full.grainsWaiting()), c.grains.count);
  EXPECT_EQ(moved(positionsById(zero), b), 0);
  // The next step runs from the new placement (the wire meets fresh grains) and is
  // deterministic: a second process with the same key ends it the same way.
  c.grains.renewal_fraction = 1.0;
  saw::SawingProcess again(c);
  again.runStep();
  full.runStep();
  again.runStep();
  EXPECT_EQ(full.steps().back().removedVolume, again.steps().back().removedVolume);
  EXPECT_EQ(full.steps().back().feed, again.steps().back().feed);
}
