#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "kerf/saw/params.hpp"
#include "kerf/saw/removal.hpp"

namespace kerf::saw {
namespace {

// The model specification's reference table for the formulas of MODEL.md 2 (its section 5;
// paper Table 2 parameters), in um and um^3.
struct Row {
  double force_mN, cL_um, h_um, v0_um3, lc_um;
  double cLTol, hTol, v0Tol, lcTol;  // half a unit of the table's last printed digit
};
// The 10 mN c_L entry: beta* F^n = 13.76 * 0.01^0.85 = 0.2745 um rounds to 0.27; the
// table's own V0 = 0.058 um^3 = pi/2 c_L^2 h needs c_L = 0.274 (0.28 would give 0.061).
// The test uses 0.27, as the table does.
const Row kTable[] = {
    {1, 0.039, 0.156, 3.7e-4, 0.33, 0.0005, 0.0005, 0.05e-4, 0.005},
    {3, 0.099, 0.270, 4.1e-3, 0.69, 0.0005, 0.0005, 0.05e-3, 0.005},
    {10, 0.27, 0.49, 0.058, 1.54, 0.005, 0.005, 0.0005, 0.005},
    {30, 0.70, 0.85, 0.65, 3.20, 0.005, 0.005, 0.005, 0.005},
    {100, 1.94, 1.56, 9.25, 7.13, 0.005, 0.005, 0.005, 0.005},
};

TEST(RemovalModel, MatchesReferenceTable) {
  const RemovalModel m{removalParams(RemovalConfig{})};
  for (const Row& r : kTable) {
    const double F = r.force_mN * 1e-3;
    SCOPED_TRACE(r.force_mN);
    EXPECT_NEAR(m.lateralCrack(F) * 1e6, r.cL_um, r.cLTol);
    EXPECT_NEAR(m.indentDepth(F) * 1e6, r.h_um, r.hTol);
    EXPECT_NEAR(m.removedVolume(F) * 1e18, r.v0_um3, r.v0Tol);
    EXPECT_NEAR(m.crackDepth(F) * 1e6, r.lc_um, r.lcTol);
  }
}

TEST(RemovalModel, ThresholdsInNewtons) {
  const RemovalModel m{removalParams(RemovalConfig{})};
  EXPECT_DOUBLE_EQ(m.criticalForce, 3e-3);
  EXPECT_DOUBLE_EQ(m.releaseForce, 1e-3);
}

TEST(RemovalModel, ClosedFormEq3EqualsHalfPiCL2h) {
  // Two independent evaluations of the same quantity: only round-off (a few ulp) between.
  RemovalConfig c;
  c.n = 0.7;  // also away from the defaults
  c.alpha = 1.3;
  c.half_angle_deg = 60.0;
  for (const RemovalConfig& cfg : {RemovalConfig{}, c}) {
    const RemovalModel m{removalParams(cfg)};
    for (double F : {1e-4, 3e-3, 0.05, 0.8}) {
      const double cL = m.lateralCrack(F), h = m.indentDepth(F);
      EXPECT_NEAR(m.removedVolume(F), std::numbers::pi / 2 * cL * cL * h,
                  1e-13 * m.removedVolume(F));
    }
  }
}

TEST(RemovalModel, PowerLaws) {
  // V0 ~ F^((4n+1)/2) = F^2.2 and l_c ~ F^(2/3): a decade of force multiplies by 10^2.2, 10^(2/3).
  const RemovalModel m{removalParams(RemovalConfig{})};
  EXPECT_NEAR(m.removedVolume(0.1) / m.removedVolume(0.01), std::pow(10.0, 2.2), 1e-9);
  EXPECT_NEAR(m.crackDepth(0.1) / m.crackDepth(0.01), std::pow(10.0, 2.0 / 3.0), 1e-12);
  EXPECT_EQ(m.removedVolume(0.0), 0.0);
  EXPECT_EQ(m.crackDepth(-1.0), 0.0);
}

TEST(ComputeRemoval, RatesScaleDepthsFromKnownEvents) {
  // Three partitions, dT = 25 us, du* = 2 um. Partition 0: area 12 um x 1 mm, one 30 mN
  // event; partition 1: same area, no event; partition 2: half the area, two 10 mN events.
  const RemovalModel m{removalParams(RemovalConfig{})};
  const double dT = 25e-6, duStar = 2e-6;
  const double A = 12e-6 * 1e-3;
  const std::vector<double> sumV0{m.removedVolume(0.030), 0.0, 2 * m.removedVolume(0.010)};
  const std::vector<double> area{A, A, A / 2};
  RemovalStep out;
  computeRemoval(sumV0, area, dT, duStar, out);
  ASSERT_TRUE(out.moved);
  // By hand: V0(30 mN) = 0.65447 um^3, V0(10 mN) = 0.058375 um^3 (eq. 3 on a calculator, 5 digits).
  const double r0 = 0.65447e-18 / (A * dT), r2 = 2 * 0.058375e-18 / (A / 2 * dT);
  EXPECT_NEAR(out.rate[0], r0, 1e-4 * r0);  // 5-digit hand values: rounding <= 1e-5 relative
  EXPECT_EQ(out.rate[1], 0.0);
  EXPECT_NEAR(out.rate[2], r2, 1e-4 * r2);
  EXPECT_DOUBLE_EQ(out.maxRate, out.rate[0]);
  EXPECT_DOUBLE_EQ(out.scale, duStar / (out.rate[0] * dT));
  EXPECT_EQ(out.depth[0], duStar);  // the largest depth is du* exactly (eq. 5-6)
  EXPECT_EQ(out.depth[1], 0.0);
  // du_2 = du* r2 / r0 = 2 um * (4 * 0.058375 / 0.65447) = 0.7136 um.
  EXPECT_NEAR(out.depth[2], 2e-6 * 4 * 0.058375 / 0.65447, 1e-4 * out.depth[2]);
  EXPECT_DOUBLE_EQ(out.depth[2], out.rate[2] * out.scale * dT);  // eq. 6 as written
}

TEST(ComputeRemoval, LargestDepthIsExactlyDuStarForAwkwardNumbers) {
  RemovalStep out;
  const std::vector<double> area{3.3e-9, 1.7e-9, 7.1e-9, 2.9e-9};
  for (double v : {1.234567e-19, 9.87e-21, 3.3e-18}) {
    const std::vector<double> sumV0{v, v * 0.3, v * 2.7, v / 7};
    computeRemoval(sumV0, area, 25e-6, 2e-6, out);
    double mx = 0.0;
    for (double d : out.depth) mx = std::max(mx, d);
    EXPECT_EQ(mx, 2e-6);
    // Depths are proportional to rates.
    for (std::size_t k = 0; k < 4; ++k)
      EXPECT_NEAR(out.depth[k] / 2e-6, out.rate[k] / out.maxRate, 1e-15);
  }
}

TEST(ComputeRemoval, NoEventMovesNothing) {
  RemovalStep out;
  const std::vector<double> area{1e-9, 1e-9};
  computeRemoval(std::vector<double>{1e-18, 0.0}, area, 25e-6, 2e-6, out);  // warm buffers
  ASSERT_TRUE(out.moved);
  const double* buffer = out.depth.data();
  computeRemoval(std::vector<double>{0.0, 0.0}, area, 25e-6, 2e-6, out);
  EXPECT_FALSE(out.moved);
  EXPECT_EQ(out.scale, 0.0);
  EXPECT_EQ(out.maxRate, 0.0);
  EXPECT_EQ(out.depth, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(out.rate, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(out.depth.data(), buffer);  // buffers reused, not reallocated
}

TEST(ComputeRemoval, RejectsMismatchedSizes) {
  RemovalStep out;
  EXPECT_THROW(
      computeRemoval(std::vector<double>{1.0}, std::vector<double>{1.0, 1.0}, 1.0, 1.0, out),
      std::invalid_argument);
}

// --- The footprint (removal.footprint_diameters) ----------------------------------------
// Shares are a subtraction, a multiplication and a division of numbers of order 1-40:
// round-off of a few 1e-16 each, so 1e-15 for one share and 1e-14 for a sum of five.

TEST(DepositFootprint, ZeroWidthGoesToThePartitionHit) {
  const std::vector<double> arc{0, 10, 20, 30};
  std::vector<double> v(3, 0.0);
  depositFootprint(arc, 1, 0.9, 0.0, 5.0, v);
  EXPECT_EQ(v, (std::vector<double>{0, 5, 0}));
}

TEST(DepositFootprint, SharesByTheLengthCoveredAndConservesTheVolume) {
  const std::vector<double> arc{0, 10, 20, 30, 40};
  std::vector<double> v(4, 0.0);
  // Centre at 12.5 (partition 1, a quarter along), width 10: [7.5, 17.5] -> 2.5 in p0, 7.5 in p1.
  depositFootprint(arc, 1, 0.25, 10.0, 4.0, v);
  EXPECT_NEAR(v[0], 1.0, 1e-15);
  EXPECT_NEAR(v[1], 3.0, 1e-15);
  EXPECT_EQ(v[2], 0.0);
  // A footprint three partitions wide centred in partition 2 (at 25): [10, 40], a third each.
  std::fill(v.begin(), v.end(), 0.0);
  depositFootprint(arc, 2, 0.5, 30.0, 5.0, v);
  EXPECT_EQ(v[0], 0.0);
  EXPECT_NEAR(v[1], 5.0 / 3, 1e-15);
  EXPECT_NEAR(v[2], 5.0 / 3, 1e-15);
  EXPECT_NEAR(v[3], 5.0 / 3, 1e-15);
  // Near the end: centred in partition 3 (at 35), [20, 50] clipped to [20, 40]: half each.
  std::fill(v.begin(), v.end(), 0.0);
  depositFootprint(arc, 3, 0.5, 30.0, 5.0, v);
  EXPECT_NEAR(v[2], 2.5, 1e-15);
  EXPECT_NEAR(v[3], 2.5, 1e-15);
  EXPECT_NEAR(v[0] + v[1] + v[2] + v[3], 5.0, 1e-14);
}

TEST(DepositFootprint, AGrainInThePartitionCentreNarrowerThanItStaysThere) {
  // The case the footprint does not change: a grain narrower than its partition, central.
  const std::vector<double> arc{0, 10, 20, 30};
  std::vector<double> v(3, 0.0);
  depositFootprint(arc, 1, 0.5, 6.0, 1.0, v);
  EXPECT_EQ(v[0], 0.0);
  EXPECT_NEAR(v[1], 1.0, 1e-15);
  EXPECT_EQ(v[2], 0.0);
}

TEST(DepositFootprint, UnequalPartitionsAndEveryPositionConserve) {
  const std::vector<double> arc{0, 3, 11, 12, 20, 37};
  for (int k = 0; k < 5; ++k)
    for (double along : {0.0, 0.3, 1.0})
      for (double w : {0.5, 4.0, 100.0}) {
        std::vector<double> v(5, 0.0);
        depositFootprint(arc, k, along, w, 2.0, v);
        double sum = 0.0;
        for (double x : v) {
          EXPECT_GE(x, 0.0);
          sum += x;
        }
        EXPECT_NEAR(sum, 2.0, 1e-14) << k << " " << along << " " << w;
      }
}

TEST(ComputeRemoval, DepthsFromRatesIsTheSecondHalfOfComputeRemoval) {
  // The same rates through depthsFromRates give computeRemoval's bits.
  const std::vector<double> v0 = {1e-18, 3e-18, 0.0, 2e-18}, area = {2e-9, 3e-9, 1e-9, 4e-9};
  RemovalStep full, half;
  computeRemoval(v0, area, 25e-6, 2e-6, full);
  depthsFromRates(full.rate, 25e-6, 2e-6, half);
  EXPECT_EQ(half.depth, full.depth);
  EXPECT_EQ(half.scale, full.scale);
  EXPECT_EQ(half.maxRate, full.maxRate);
  EXPECT_TRUE(half.moved);
  depthsFromRates(std::vector<double>(4, 0.0), 25e-6, 2e-6, half);
  EXPECT_FALSE(half.moved);
  EXPECT_EQ(half.scale, 0.0);
}

TEST(RememberedRates, TheMeanOverThisStepAndTheOnesBefore) {
  // Three recorded steps of two partitions and this one: the mean of the last N.
  std::vector<std::vector<PartitionRecord>> earlier(3, std::vector<PartitionRecord>(2));
  const double rates[3][2] = {{8.0, 0.0}, {1.0, 2.0}, {3.0, 4.0}};
  for (int s = 0; s < 3; ++s)
    for (int k = 0; k < 2; ++k) earlier[s][k].rate = rates[s][k];
  const std::vector<double> now = {5.0, 0.0};
  std::vector<double> out;
  rememberedRates(now, earlier, 1, out);  // the paper: this step alone, bit for bit
  EXPECT_EQ(out, now);
  rememberedRates(now, earlier, 2, out);  // (3 + 5) / 2, (4 + 0) / 2: exact in binary
  EXPECT_EQ(out, (std::vector<double>{4.0, 2.0}));
  rememberedRates(now, earlier, 3, out);
  EXPECT_EQ(out, (std::vector<double>{3.0, 2.0}));
  rememberedRates(now, earlier, 100, out);  // fewer steps recorded than N: all of them
  EXPECT_EQ(out, (std::vector<double>{17.0 / 4.0, 6.0 / 4.0}));
  // A partition that had events in the memory but none now still moves.
  RemovalStep step;
  rememberedRates(std::vector<double>{0.0, 0.0}, earlier, 2, out);
  depthsFromRates(out, 25e-6, 2e-6, step);
  EXPECT_TRUE(step.moved);
  EXPECT_EQ(step.depth[1], 2e-6);  // the larger remembered rate sets du*
  EXPECT_EQ(step.depth[0], 2e-6 * (1.5 / 2.0));
  // Records of another partition count are refused.
  earlier.back().resize(3);
  EXPECT_THROW(rememberedRates(now, earlier, 2, out), std::invalid_argument);
}

}  // namespace
}  // namespace kerf::saw
