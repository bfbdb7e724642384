// The post-processing of MODEL.md 6 from step records alone (evaluateRun): the window,
// the sine fit and its robust companions, on records whose answers are known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kerf/saw/config.hpp"
#include "kerf/saw/process.hpp"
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
  const double A = 2e-6, C = 0.5e-6;  // [m/s]
  std::vector<StepRecord> steps(nSteps);
  std::vector<std::vector<PartitionRecord>> parts(nSteps, std::vector<PartitionRecord>(np));
  for (int s = 0; s < nSteps; ++s) {
    const bool inWindow = s >= nSteps - window;
    steps[s].step = s + 1;
    steps[s].kerfWidth = profile.kerfWidth();
    steps[s].moved = true;
    steps[s].time = (s + 1) * 25e-6;                       // paper period
    steps[s].removedVolume = (inWindow ? 1.0 : 3.0) * 1e-18;  // 1 or 3 um^3 a step
    // The wire on the ingot in the first 10 steps and in 4 window steps.
    steps[s].wireGap = (s < 10 || (inWindow && s % 7 == 0)) ? -0.2e-6 : 1e-6;
    for (int k = profile.frontFirst(); k <= profile.frontLast(); ++k) {
      const double r = A * std::sin(profile.angle(k)) + C;
      parts[s][k].rate = inWindow ? r : 10.0 * r;
      parts[s][k].events = inWindow ? 1 : 3;
      parts[s][k].maxForce = inWindow ? 5e-3 : 50e-3;
    }
  }
  const Results r = evaluateRun(c, steps, parts, profile, {}, {}, 0);
  EXPECT_EQ(r.windowSteps, window);
  EXPECT_TRUE(r.converged);  // the width never changes and every step moved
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
  EXPECT_EQ(r.windowWireContactSteps, 4);  // steps 14, 21, 28, 35 (0-based) of 10..39
  // Removed volume per time: 1 um^3 per 25 us in the window; (10*3 + 30*1) um^3 in 1 ms.
  EXPECT_NEAR(r.windowRemovalRate, 1e-18 / 25e-6, 1e-12 * 1e-18 / 25e-6);
  EXPECT_NEAR(r.runRemovalRate, 60e-18 / 1e-3, 1e-12 * 60e-18 / 1e-3);
  EXPECT_NEAR(r.removedVolume, 60e-18, 1e-12 * 60e-18);
  EXPECT_DOUBLE_EQ(r.maxEventForce, 5e-3);
  // Crack depth of the largest window force on every front partition.
  const double lc = RemovalModel(c.removal).crackDepth(5e-3);
  EXPECT_DOUBLE_EQ(r.crackDepth[profile.frontFirst()], lc);
  EXPECT_DOUBLE_EQ(r.crackDepth[0], 0.0);  // flanks had no events
  EXPECT_DOUBLE_EQ(r.kerfWidth, profile.kerfWidth());
  EXPECT_GT(r.crackWidth, r.kerfWidth);
}

}  // namespace
}  // namespace kerf::saw
