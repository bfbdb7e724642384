#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kerf/analysis/stationarity.hpp"
#include "kerf/geom/random.hpp"

namespace kerf::analysis {
namespace {

TEST(SampleStats, KnownValuesAndTheEdgeCases) {
  // Seeds of a sweep point: 1, 2, 4 -> mean 7/3, squares about it 14/3, n - 1 = 2.
  const std::vector<double> x{1.0, 2.0, 4.0};
  const SampleStats s = sampleStats(x);
  EXPECT_EQ(s.count, 3);
  EXPECT_DOUBLE_EQ(s.mean, 7.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.stddev, std::sqrt(7.0 / 3.0));
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 4.0);
  const std::vector<double> one{5.0};
  EXPECT_EQ(sampleStats(one).stddev, 0.0);  // no spread from one value
  EXPECT_EQ(sampleStats(one).mean, 5.0);
  EXPECT_EQ(sampleStats(std::vector<double>{}).count, 0);
  // A field a summary lacks is NaN: it makes the mean NaN, not a number.
  const std::vector<double> gap{1.0, std::nan("")};
  EXPECT_TRUE(std::isnan(sampleStats(gap).mean));
  // Nearly constant values: the two-pass spread has no cancellation. Here every step is
  // exact in doubles (the mean and the deviations are whole ulps of 1e9), so the result is
  // the exact spread of the two stored values; a one-pass sum of squares loses it.
  const double a = 1e9, b = 1e9 + 1e-6;
  EXPECT_DOUBLE_EQ(sampleStats(std::vector<double>{a, b}).stddev, (b - a) / std::sqrt(2.0));
}

TEST(WindowStats, IsSampleStatsOfTheWindow) {
  const std::vector<double> s{100.0, 1.0, 2.0, 3.0, 4.0};
  const WindowStats w = windowStats(s, 3);
  const SampleStats t = sampleStats(std::vector<double>{2.0, 3.0, 4.0});
  EXPECT_EQ(w.mean, t.mean);
  EXPECT_EQ(w.stddev, t.stddev);
  EXPECT_EQ(w.count, 3);
}

TEST(WindowStats, KnownValues) {
  const std::vector<double> s{100.0, 1.0, 2.0, 3.0, 4.0};
  const WindowStats w = windowStats(s, 4);  // the 100 lies outside the window
  EXPECT_EQ(w.count, 4);
  EXPECT_DOUBLE_EQ(w.mean, 2.5);
  EXPECT_DOUBLE_EQ(w.min, 1.0);
  EXPECT_DOUBLE_EQ(w.max, 4.0);
  EXPECT_DOUBLE_EQ(w.stddev, std::sqrt(5.0 / 3.0));  // sum of squares 5, n - 1 = 3
  const WindowStats all = windowStats(s, 50);        // shorter series: all values
  EXPECT_EQ(all.count, 5);
  EXPECT_DOUBLE_EQ(all.mean, 22.0);
}

// Kerf-width-like series in metres: ~200 um.
std::vector<double> constantSeries(int n, double v) {
  return std::vector<double>(n, v);
}

TEST(Stationarity, ConstantSeriesIsStationary) {
  EXPECT_TRUE(isStationary(constantSeries(40, 200e-6), 30, 0.01));
}

TEST(Stationarity, TooShortIsNot) {
  EXPECT_FALSE(isStationary(constantSeries(29, 200e-6), 30, 0.01));
  EXPECT_TRUE(isStationary(constantSeries(30, 200e-6), 30, 0.01));
}

TEST(Stationarity, DriftingIsNotUntilItSettles) {
  // Grows 0.1 um per step: over 30 steps 3 um = 1.5 % of 200 um > 1 %.
  std::vector<double> s;
  for (int i = 0; i < 60; ++i) s.push_back(200e-6 + 0.1e-6 * i);
  EXPECT_FALSE(isStationary(s, 30, 0.01));
  // Then it settles: 30 further constant steps.
  for (int i = 0; i < 30; ++i) s.push_back(s.back());
  EXPECT_TRUE(isStationary(s, 30, 0.01));
  // A slower drift, 0.05 um/step -> 29 * 0.05 = 1.45 um = 0.7 % < 1 %: stationary by rule.
  std::vector<double> slow;
  for (int i = 0; i < 30; ++i) slow.push_back(200e-6 + 0.05e-6 * i);
  EXPECT_TRUE(isStationary(slow, 30, 0.01));
}

TEST(Stationarity, NoiseAgainstTheTolerance) {
  // Uniform noise of full width w: max - min over 30 values is just under w (expected
  // w * 29/31). Width 0.5 % of the mean -> always stationary; 3 % -> the range of 30
  // samples is below 1 % only with probability ~ 30 (1/3)^29 ~ 4e-13: never.
  geom::Rng rng(3);
  std::vector<double> quiet, loud;
  for (int i = 0; i < 30; ++i) {
    quiet.push_back(200e-6 * (1.0 + 0.005 * (rng.uniform() - 0.5)));
    loud.push_back(200e-6 * (1.0 + 0.03 * (rng.uniform() - 0.5)));
  }
  EXPECT_TRUE(isStationary(quiet, 30, 0.01));
  EXPECT_FALSE(isStationary(loud, 30, 0.01));
}

TEST(Stationarity, OneStepOutsideTheBandBreaksIt) {
  auto s = constantSeries(30, 200e-6);
  s[5] = 200e-6 * 1.011;  // 1.1 % jump inside the window
  EXPECT_FALSE(isStationary(s, 30, 0.01));
  s[5] = 200e-6 * 1.009;  // 0.9 % (mean ~ 1.0003 x): inside
  EXPECT_TRUE(isStationary(s, 30, 0.01));
}

TEST(WindowColumnMeans, AveragesTheLastRows) {
  const std::vector<std::vector<double>> rows{{9, 9}, {1, 2}, {3, 6}};
  const auto m = windowColumnMeans(rows, 2);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(m[0], 2.0);
  EXPECT_DOUBLE_EQ(m[1], 4.0);
}

}  // namespace
}  // namespace kerf::analysis
