// The post-processing of MODEL.md 3 from step records alone (evaluateRun): the window,
// the sine fit and its robust companions, on records whose answers are known exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "kerf/saw/config.hpp"
#include "kerf/saw/evaluate.hpp"
#include "kerf/saw/removal.hpp"

namespace kerf::saw {
namespace {

TEST(EvaluateRun, WindowSineFitAndRobustCompanions) {
  Config c;  // paper defaults: window 30, 8 + 25 + 8 partitions
  const IngotProfile profile = IngotProfile::initialKerf(Vec2(0, 0), 70e-6, 22e-6, 8, 25);
  const int np = profile.partitionCount(), nSteps = 40, window = c.process.window_steps;
  // Window steps: front partition k removes at r = A sin(theta_k) + C exactly, one event of
  // 5 mN each; the steps before the window have 10x the rate, more events and 50 mN, which
  // must not count.
  // The front advances at the fitted maximum A + C = 20 mm/s of process time, and the
  // window's removed volume V a step makes v_eq = V / (dT W L) the same speed.
  const double A = 16e-3, C = 4e-3;  // [m/s]
  const double length = c.domain.length_mm * 1e-3;
  const double V = (A + C) * 25e-6 * profile.kerfWidth() * length;  // [m^3] per window step
  std::vector<StepRecord> steps(nSteps);
  std::vector<std::vector<PartitionRecord>> parts(nSteps, std::vector<PartitionRecord>(np));
  for (int s = 0; s < nSteps; ++s) {
    const bool inWindow = s >= nSteps - window;
    steps[s].step = s + 1;
    steps[s].kerfWidth = profile.kerfWidth();
    steps[s].moved = true;
    steps[s].time = (s + 1) * 25e-6;  // paper period
    steps[s].removedVolume = (inWindow ? 1.0 : 3.0) * V;
    // The wire on the ingot in the first 10 steps and in 3 window steps (the stop rule
    // allows 10 % of 30).
    steps[s].wireGap = (s < 10 || (inWindow && s % 10 == 0)) ? -0.2e-6 : 1e-6;
    // The front advances with the wire: (A + C) s dT = 1 um of feed a step, the gap
    // holding; each step stands for s dT = 2 x 25 us of process time.
    steps[s].feed = (s + 1) * (A + C) * 50e-6;
    steps[s].scale = 2.0;
    for (int k = profile.frontFirst(); k <= profile.frontLast(); ++k) {
      const double r = A * std::sin(profile.angle(k)) + C;
      parts[s][k].rate = inWindow ? r : 10.0 * r;
      parts[s][k].depth = parts[s][k].rate * steps[s].scale * 25e-6;  // eq. 6
      parts[s][k].events = inWindow ? 1 : 3;
      parts[s][k].maxForce = inWindow ? 5e-3 : 50e-3;
    }
  }
  const Results r = evaluateRun(ProcessParams(c), steps, parts, profile, {}, {}, 0);
  EXPECT_EQ(r.windowSteps, window);
  // Width constant, every step moved, wire off, front advancing, the rates agreeing.
  EXPECT_TRUE(r.converged) << r.stopDetail;
  EXPECT_EQ(r.stopReason, "stationary_sawing");
  // Time-consistent rates: 30 um of feed in 30 x 2 x 25 us; the depths' sine is the rates'.
  // Sums of 30 terms of order 1e-6 (1e-15 absolute) and a least-squares fit (1e-12
  // relative, as for the sawing rate above).
  EXPECT_NEAR(r.windowProcessTime, 30 * 2 * 25e-6, 1e-15);
  EXPECT_NEAR(r.feedRate, A + C, 1e-12 * (A + C));
  // v_eq: V per 25 us of DEM time over W L (sums of 30 terms, 1e-12 relative).
  EXPECT_NEAR(r.equivalentFeedRate, A + C, 1e-12 * (A + C));
  // The fit's offset is the sine's C (uniform growth), exact as the maximum below.
  EXPECT_NEAR(r.fit.c, C, 1e-12 * (A + C));
  EXPECT_NEAR(r.timeWeightedSawingRate, A + C, 1e-12 * (A + C));
  // An exact sine: the fit returns it (QR round-off ~1e-16 relative; 1e-12 leaves room).
  EXPECT_NEAR(r.sawingRate, A + C, 1e-12 * (A + C));
  EXPECT_NEAR(r.ratePerWireSpeed, (A + C) / c.wire.speed_m_s, 1e-12 * (A + C));
  double mean = 0.0;
  for (int k = profile.frontFirst(); k <= profile.frontLast(); ++k)
    mean += A * std::sin(profile.angle(k)) + C;
  mean /= 25.0;
  EXPECT_NEAR(r.frontMeanRate, mean, 1e-12 * mean);
  EXPECT_LT(r.frontMeanRate, r.sawingRate);  // the mean of a sine lies below its maximum
  EXPECT_EQ(r.windowEvents, 25 * window);
  EXPECT_EQ(r.windowWireContactSteps, 3);  // steps 10, 20, 30 (0-based) of 10..39
  EXPECT_EQ(r.windowWireBearingSteps, 3);  // no load share set: the same steps
  // Removed volume per time: V per 25 us in the window; (10*3 + 30*1) V in 1 ms.
  EXPECT_NEAR(r.windowRemovalRate, V / 25e-6, 1e-12 * V / 25e-6);
  EXPECT_NEAR(r.runRemovalRate, 60 * V / 1e-3, 1e-12 * 60 * V / 1e-3);
  EXPECT_NEAR(r.removedVolume, 60 * V, 1e-12 * 60 * V);
  EXPECT_DOUBLE_EQ(r.maxEventForce, 5e-3);
  // Crack depth of the largest window force on every front partition.
  const double lc = RemovalModel(removalParams(c.removal)).crackDepth(5e-3);
  EXPECT_DOUBLE_EQ(r.crackDepth[profile.frontFirst()], lc);
  EXPECT_DOUBLE_EQ(r.crackDepth[0], 0.0);  // flanks had no events
  EXPECT_DOUBLE_EQ(r.kerfWidth, profile.kerfWidth());
  EXPECT_GT(r.crackWidth, r.kerfWidth);
}

// Records of a run whose kerf width is constant and which moves every step; `resting`
// window steps end with the wire on the ingot; the feed grows by `feedPerStep` and the
// wire-ingot gap (of the other steps) by `gapPerStep` from `gap0`.
std::vector<StepRecord> records(int n, int resting, double feedPerStep, double gapPerStep,
                                double gap0 = 40e-6) {
  std::vector<StepRecord> steps(n);
  for (int s = 0; s < n; ++s) {
    steps[s].step = s + 1;
    steps[s].kerfWidth = 190e-6;
    steps[s].moved = true;
    steps[s].scale = 1.0;
    steps[s].feed = (s + 1) * feedPerStep;
    steps[s].wireGap = s >= n - resting ? -1e-7 : gap0 + s * gapPerStep;
  }
  return steps;
}

// Partition records of the steps that agree with their feed, and the steps' removal and
// time to match: each front partition removes at v sin(theta_k), v the window's feed rate
// (so the fitted maximum is v), and each step removes v W L dT in dT of DEM time (so
// v_eq = v). The stop rule's earlier conditions are then what the records decide.
std::vector<std::vector<PartitionRecord>> agreeing(const Config& c, std::vector<StepRecord>& steps,
                                                   double rateFactor = 1.0) {
  const double period = c.process.period_us * 1e-6, length = c.domain.length_mm * 1e-3;
  const int n = static_cast<int>(steps.size());
  const int np = c.ingot.front_partitions + 2 * c.ingot.flank_partitions;
  const int window = std::min(c.process.window_steps, n);
  const double feed = steps.back().feed - (n > window ? steps[n - window - 1].feed : 0.0);
  double processTime = 0.0;
  for (int s = n - window; s < n; ++s) processTime += steps[s].scale * period;
  const double v = processTime > 0.0 ? feed / processTime : 0.0;
  std::vector<std::vector<PartitionRecord>> parts(n, std::vector<PartitionRecord>(np));
  for (int s = 0; s < n; ++s) {
    steps[s].time = (s + 1) * period;
    steps[s].removedVolume = v * steps[s].kerfWidth * length * period;
    for (int j = 0; j < c.ingot.front_partitions; ++j)
      parts[s][c.ingot.flank_partitions + j].rate =
          rateFactor * v * std::sin(IngotProfile::nominalFrontAngle(j, c.ingot.front_partitions));
  }
  return parts;
}

// The stop rule on `steps` with agreeing partition records (the front's rates scaled by
// `rateFactor`).
StopCheck stop(const Config& c, std::vector<StepRecord> steps, double rateFactor = 1.0) {
  const auto parts = agreeing(c, steps, rateFactor);
  return stopCheck(ProcessParams(c), steps, parts);
}

TEST(StopRule, StationarySawingNeedsTheWireOffTheIngot) {
  Config c;
  // 3 of 30 allowed. A 2 um gap otherwise: the resting steps at the end give a fitted
  // front lag of 0.038 (0.049 with four), far within 0.2, so the resting rule decides.
  EXPECT_TRUE(stop(c, records(40, 3, 1e-6, 0.0, 2e-6)).stationary);
  const StopCheck resting = stop(c, records(40, 4, 1e-6, 0.0, 2e-6));
  EXPECT_FALSE(resting.stationary);
  EXPECT_NE(resting.reason.find("in 4 of 30 window steps"), std::string::npos) << resting.reason;
  // The message says what counted: by default any load through the contact; a share the
  // rule was given is named.
  EXPECT_NE(resting.reason.find("or carried load through it) in 4"), std::string::npos)
      << resting.reason;
  c.process.wire_bearing_share = 0.1;
  const StopCheck share = stop(c, records(40, 4, 1e-6, 0.0, 2e-6));
  EXPECT_NE(share.reason.find("wire_bearing_share = 0.1 of"), std::string::npos) << share.reason;
}

TEST(StopRule, AWireCarryingPartOfTheLoadRestsEvenIfTheStepEndsOffTheIngot) {
  // With the Preston closure the contact removes what it presses on, so the wire may end
  // the step a hair off the ingot after carrying load through it all period. Four such
  // steps of 30 are more than max_wire_contact_fraction's three.
  Config c;
  auto steps = records(40, 0, 1e-6, 0.0, 2e-6);
  for (int s = 30; s < 34; ++s) steps[s].wireLoadShare = 0.3;  // a measured run's seed 3
  EXPECT_FALSE(stop(c, steps).stationary);
  c.process.wire_bearing_share = 0.5;  // a share of 0.5: passes
  EXPECT_TRUE(stop(c, steps).stationary);
  // A wire that touches the ingot while the grains carry 95 % of the load: by default
  // (0, any load counts) it rests; a share of 0.1 lets it pass, and with it a measured
  // 0.5 MPa run whose wire brushed the front in 7 of 30 window steps, 0.01 um off it.
  for (int s = 30; s < 34; ++s) steps[s].wireLoadShare = 0.05;
  c.process.wire_bearing_share = 0.0;
  EXPECT_FALSE(stop(c, steps).stationary);
  c.process.wire_bearing_share = 0.1;
  EXPECT_TRUE(stop(c, steps).stationary);
}

TEST(StopRule, TheFrontMustAdvanceWithTheWire) {
  Config c;
  // The wire does not advance: a constant width alone is not sawing.
  EXPECT_FALSE(stop(c, records(40, 0, 0.0, 0.0)).stationary);
  // The wire advances but the front stays behind: the gap shrinks by 0.8 um a step
  // against 1 um of feed (a fitted lag of 0.8, beyond the default 0.2).
  const StopCheck lag = stop(c, records(40, 0, 1e-6, -0.8e-6));
  EXPECT_FALSE(lag.stationary);
  EXPECT_NE(lag.reason.find("front did not advance"), std::string::npos) << lag.reason;
  EXPECT_NE(lag.reason.find("is 0.8 of the wire's feed"), std::string::npos) << lag.reason;
  // Measured 0.5 MPa runs at step 40: the front at 0.43-0.69 of the wire's
  // speed. A third of the feed is now too much; 0.15 is sawing; a front that runs away
  // from the wire (the gap opening by 0.25 of the feed) is not stationary either.
  EXPECT_FALSE(stop(c, records(40, 0, 1e-6, -0.33e-6)).stationary);
  EXPECT_TRUE(stop(c, records(40, 0, 1e-6, -0.15e-6)).stationary);
  EXPECT_FALSE(stop(c, records(40, 0, 1e-6, 0.25e-6)).stationary);
  // The limit is the key's: at 0.5 the third passes.
  c.process.max_front_lag_fraction = 0.5;
  EXPECT_TRUE(stop(c, records(40, 0, 1e-6, -0.33e-6)).stationary);
}

TEST(StopRule, TheFrontLagIsFittedOverTheWholeWindow) {
  // A gap that holds for most of the window and falls in its middle third: the means of
  // the first and last quarters (the earlier rule) differ by 6 um, under
  // half of the 30 um feed, but the least-squares drift is 0.29 of the feed per step
  // (over a window of 30: -sum((i - 14.5) g_i) / sum((i - 14.5)^2) with the fall of 6 um
  // over steps 10-19), beyond 0.2.
  Config c;
  auto steps = records(40, 0, 1e-6, 0.0, 20e-6);
  for (int s = 10; s < 40; ++s) {
    const int i = s - 10;  // window index
    steps[s].wireGap = 20e-6 - 6e-6 * std::clamp((i - 9) / 10.0, 0.0, 1.0);
  }
  const StopCheck r = stop(c, steps);
  EXPECT_FALSE(r.stationary);
  EXPECT_NE(r.reason.find("front did not advance"), std::string::npos) << r.reason;
}

TEST(StopRule, AKerfStillWideningAgainstTheFeedIsNotStationary) {
  Config c;
  // 1 um of feed a step (30 um over the window) and a width that grows by 0.05 um a step
  // from 160 um: 1.45 um over the window, 0.9 % of the width (the relative rule accepts
  // it) and 0.048 um per um of feed: stationary at the default 0.1, not at 0.04.
  auto steps = records(40, 0, 1e-6, 0.0);
  for (int s = 0; s < 40; ++s) steps[s].kerfWidth = 160e-6 + 0.05e-6 * s;
  EXPECT_TRUE(stop(c, steps).stationary);
  c.process.max_kerf_widening_per_feed = 0.04;
  const StopCheck w = stop(c, steps);
  EXPECT_FALSE(w.stationary);
  EXPECT_NE(w.reason.find("max_kerf_widening_per_feed"), std::string::npos) << w.reason;
  // A slow front: 0.1 um of feed a step (3 um over the window) against the same widening,
  // 0.48 um per um of feed: still widening at the default.
  c = Config{};
  auto slow = records(40, 0, 0.1e-6, 0.0);
  for (int s = 0; s < 40; ++s) slow[s].kerfWidth = 160e-6 + 0.05e-6 * s;
  EXPECT_FALSE(stop(c, slow).stationary);
  // A constant width passes whatever the feed (the front-lag rule checks the feed).
  EXPECT_TRUE(stop(c, records(40, 0, 0.1e-6, 0.0)).stationary);
}

TEST(StopRule, TheWindowsRatesMustAgree) {
  Config c;
  const auto steps = records(40, 0, 1e-6, 0.0);
  EXPECT_TRUE(stop(c, steps).stationary);
  // The front's rates at 1.2 / 0.85 of the feed rate are within the default 1.25; at 1.4
  // or 0.7 the sine's maximum disagrees with the feed rate.
  EXPECT_TRUE(stop(c, steps, 1.2).stationary);
  EXPECT_TRUE(stop(c, steps, 0.85).stationary);
  const StopCheck high = stop(c, steps, 1.4);
  EXPECT_FALSE(high.stationary);
  EXPECT_NE(high.reason.find("rates disagree"), std::string::npos) << high.reason;
  EXPECT_NE(high.reason.find("maximum is 1.4 "), std::string::npos) << high.reason;
  EXPECT_FALSE(stop(c, steps, 0.7).stationary);
  c.process.max_rate_ratio = 1.5;  // the key's factor
  EXPECT_TRUE(stop(c, steps, 1.4).stationary);
  EXPECT_TRUE(stop(c, steps, 0.7).stationary);
  // v_eq a third of the feed rate (the removal going into something else than the advance,
  // or the process time stretched by steps of few events): not stationary.
  c.process.max_rate_ratio = 1.25;
  auto s3 = steps;
  auto parts = agreeing(c, s3);
  for (auto& r : s3) r.removedVolume /= 3.0;
  const StopCheck veq = stopCheck(ProcessParams(c), s3, parts);
  EXPECT_FALSE(veq.stationary);
  EXPECT_NE(veq.reason.find("feed rate 0.333 times"), std::string::npos) << veq.reason;
  // Without partition records of the same steps the rates cannot be compared.
  EXPECT_FALSE(stopCheck(ProcessParams(c), s3, {}).stationary);
}

TEST(StopRule, WithTheWindowTheInitialKerfMustHaveLeftBeforeTheStopWindow) {
  // R0 = 70 + 22 = 92 um and 8 flank partitions: the window length is 92 x 9/8 = 103.5 um.
  // 1 um of feed a step: the feed before the stop window's first step is (n - 30) um.
  Config c;
  c.ingot.remesh = "window";
  auto steps = records(133, 0, 1e-6, 0.0);  // 103 um before the window: 0.5 um short
  const StopCheck shortFed = stop(c, steps);
  EXPECT_FALSE(shortFed.stationary);
  EXPECT_NE(shortFed.reason.find("fed 103.0 um"), std::string::npos) << shortFed.reason;
  EXPECT_NE(shortFed.reason.find("= 103.5 um"), std::string::npos) << shortFed.reason;
  EXPECT_TRUE(stop(c, records(134, 0, 1e-6, 0.0)).stationary);  // 104 um
  // Off by the key, and no condition with the material profile (the initial kerf never
  // leaves it, so the rule could never be met).
  c.process.require_window_fed = false;
  EXPECT_TRUE(stop(c, steps).stationary);
  c.process.require_window_fed = true;
  c.ingot.remesh = "material";
  EXPECT_TRUE(stop(c, steps).stationary);
}

TEST(StopRule, AShortRunIsNotStationaryAndSaysWhy) {
  Config c;
  const StopCheck s = stop(c, records(20, 0, 1e-6, 0.0));
  EXPECT_FALSE(s.stationary);
  EXPECT_FALSE(s.reason.empty());
}

TEST(EvaluateRun, FrontLagFractionIsTheFittedGapClosingPerFeed) {
  Config c;
  const IngotProfile profile = IngotProfile::initialKerf(Vec2(0, 0), 70e-6, 22e-6, 8, 25);
  std::vector<std::vector<PartitionRecord>> parts(40, std::vector<PartitionRecord>(41));
  // The gap closes by 0.3 um a step against 1 um of feed a step: 0.3 (a straight line, so
  // the fit is exact up to the round-off of sums of ~1e-5 m values, 1e-9 relative).
  Results r =
      evaluateRun(ProcessParams(c), records(40, 0, 1e-6, -0.3e-6), parts, profile, {}, {}, 0);
  EXPECT_NEAR(r.frontLagFraction, 0.3, 1e-9);
  // A gap that opens: negative. A constant gap: 0.
  r = evaluateRun(ProcessParams(c), records(40, 0, 1e-6, 0.1e-6), parts, profile, {}, {}, 0);
  EXPECT_NEAR(r.frontLagFraction, -0.1, 1e-9);
  r = evaluateRun(ProcessParams(c), records(40, 0, 1e-6, 0.0), parts, profile, {}, {}, 0);
  EXPECT_NEAR(r.frontLagFraction, 0.0, 1e-9);
  // The wire did not advance: no feed to compare with.
  r = evaluateRun(ProcessParams(c), records(40, 0, 0.0, -0.3e-6), parts, profile, {}, {}, 0);
  EXPECT_TRUE(std::isnan(r.frontLagFraction));
}

TEST(EvaluateRun, InitialKerfWidthIsTheInitialProfiles) {
  // Results::initialKerfWidth is derived from the config; it must be the width of the
  // profile the process starts from, for the semicircle and for narrower sides.
  std::vector<std::vector<PartitionRecord>> parts(40, std::vector<PartitionRecord>(41));
  for (const double ratio : {1.0, 0.4}) {
    Config c;
    c.ingot.side_gap_ratio = ratio;
    const IngotProfile start = IngotProfile::initialKerf(
        Vec2(0, 0), 0.5e-6 * c.wire.diameter_um, 1e-6 * c.ingot.initial_gap_um,
        c.ingot.flank_partitions, c.ingot.front_partitions, ratio * 1e-6 * c.ingot.initial_gap_um);
    const Results r =
        evaluateRun(ProcessParams(c), records(40, 0, 1e-6, 0.0), parts, start, {}, {}, 0);
    // um -> m conversions of the config's values against the profile's vertices: round-off
    // of a few ulps of 1e-4 m, far below 1e-15 m.
    EXPECT_NEAR(r.initialKerfWidth, start.kerfWidth(), 1e-15) << ratio;
  }
}

TEST(EvaluateRun, StopReasonIsMaxStepsWhenTheLimitEndsAnUnsteadyRun) {
  Config c;
  c.process.max_steps = 40;
  auto steps = records(40, 10, 1e-6, 0.0);
  const IngotProfile profile = IngotProfile::initialKerf(Vec2(0, 0), 70e-6, 22e-6, 8, 25);
  std::vector<std::vector<PartitionRecord>> parts(40, std::vector<PartitionRecord>(41));
  const Results r = evaluateRun(ProcessParams(c), steps, parts, profile, {}, {}, 0);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.stopReason, "max_steps");
  EXPECT_NE(r.stopDetail.find("rested on the ingot"), std::string::npos) << r.stopDetail;
}

TEST(WireOnIngot, CountsAStepByTheBearingShareOrByEndingOnTheIngot) {
  StepRecord s;
  s.wireGap = 0.24e-6;  // off the ingot at the step's end
  s.wireLoadShare = 0.3;
  EXPECT_TRUE(wireOnIngot(s, 0.1));   // the default: 30 % of the load through the wire
  EXPECT_FALSE(wireOnIngot(s, 0.5));  // the earlier rule (0.5) let it pass
  s.wireLoadShare = 0.1;
  EXPECT_FALSE(wireOnIngot(s, 0.1));  // "more than" the share
  s.wireGap = 0.0;
  s.wireLoadShare = 0.0;
  EXPECT_TRUE(wireOnIngot(s, 1.0));  // ending on the ingot counts at any share
}

}  // namespace
}  // namespace kerf::saw
