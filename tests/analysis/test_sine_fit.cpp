#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "kerf/analysis/sine_fit.hpp"
#include "kerf/geom/random.hpp"

namespace kerf::analysis {
namespace {

constexpr double kPi = std::numbers::pi;

// Front partition angles as in the default profile: 25 chords from pi to 0, mid-angles.
std::vector<double> frontAngles(int n) {
  std::vector<double> t;
  for (int j = 0; j < n; ++j) t.push_back(kPi * (1.0 - (j + 0.5) / n));
  return t;
}

TEST(SineFit, ExactForNoiselessDataOnTheFront) {
  const double a = 3.0e-3, b = -0.4e-3, c = 0.5e-3;
  const auto theta = frontAngles(25);
  std::vector<double> r;
  for (double t : theta) r.push_back(a * std::sin(t) + b * std::cos(t) + c);
  const SineFit f = fitSine(theta, r);
  // Only round-off: QR on a 25x3 system of O(1) entries, values ~1e-3 -> ~1e-18 absolute.
  EXPECT_NEAR(f.a, a, 1e-15);
  EXPECT_NEAR(f.b, b, 1e-15);
  EXPECT_NEAR(f.c, c, 1e-15);
  EXPECT_NEAR(f.maximum, c + std::hypot(a, b), 1e-15);
  EXPECT_NEAR(f.thetaAtMax, std::atan2(a, b), 1e-12);
  EXPECT_LT(f.rms, 1e-17);
  // The maximum is really the peak of the fitted curve.
  EXPECT_NEAR(evaluate(f, f.thetaAtMax), f.maximum, 1e-15);
}

TEST(SineFit, RecoversSineFromNoisySamplesOverAPeriod) {
  // n equally spaced angles over [0, 2 pi): the columns sin, cos, 1 are orthogonal with
  // squared norms n/2, n/2, n, so the estimates have standard errors sigma sqrt(2/n) (a, b)
  // and sigma / sqrt(n) (c). Tolerance: 5 standard errors (false alarm ~ 6e-7 per value).
  const int n = 400;
  const double a = 2.0, b = 1.0, c = 5.0, sigma = 0.3;
  geom::Rng rng(42);
  std::vector<double> theta, r;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * kPi * i / n;
    theta.push_back(t);
    r.push_back(a * std::sin(t) + b * std::cos(t) + c + sigma * rng.normal());
  }
  const SineFit f = fitSine(theta, r);
  const double seAB = sigma * std::sqrt(2.0 / n), seC = sigma / std::sqrt(double(n));
  EXPECT_NEAR(f.a, a, 5 * seAB);
  EXPECT_NEAR(f.b, b, 5 * seAB);
  EXPECT_NEAR(f.c, c, 5 * seC);
  // max = c + R: error at most seC + seAB in quadrature per component -> 5 (seC + seAB).
  EXPECT_NEAR(f.maximum, c + std::hypot(a, b), 5 * (seC + seAB));
  // rms^2 ~ sigma^2 chi2_{n-3} / n: relative spread of rms ~ 1/sqrt(2n) = 3.5 %; allow 5 of
  // them (18 %).
  EXPECT_NEAR(f.rms, sigma * std::sqrt((n - 3.0) / n), 5.0 * sigma / std::sqrt(2.0 * n));
}

TEST(SineFit, NoisyFrontWithinItsStandardErrors) {
  // On the front [0, pi] sin and 1 are correlated; the standard errors come from
  // sigma^2 (X^T X)^-1 with X = [sin, cos, 1], evaluated here with the normal-equation
  // inverse (independent of the QR used by the fit). Averaged over many partitions' worth
  // of samples: 25 angles repeated 8 times, as 8 steps would give.
  const auto base = frontAngles(25);
  const double a = 4.0, b = 0.7, c = -1.0, sigma = 0.5;
  geom::Rng rng(7);
  std::vector<double> theta, r;
  for (int rep = 0; rep < 8; ++rep)
    for (double t : base) {
      theta.push_back(t);
      r.push_back(a * std::sin(t) + b * std::cos(t) + c + sigma * rng.normal());
    }
  Eigen::Matrix3d xtx = Eigen::Matrix3d::Zero();
  for (double t : theta) {
    const Eigen::Vector3d row(std::sin(t), std::cos(t), 1.0);
    xtx += row * row.transpose();
  }
  const Eigen::Matrix3d cov = sigma * sigma * xtx.inverse();
  const SineFit f = fitSine(theta, r);
  EXPECT_NEAR(f.a, a, 5 * std::sqrt(cov(0, 0)));
  EXPECT_NEAR(f.b, b, 5 * std::sqrt(cov(1, 1)));
  EXPECT_NEAR(f.c, c, 5 * std::sqrt(cov(2, 2)));
}

TEST(SineFit, RejectsBadInput) {
  const std::vector<double> two{0.0, 1.0}, three{0.0, 1.0, 2.0};
  EXPECT_THROW(fitSine(two, two), std::invalid_argument);
  EXPECT_THROW(fitSine(three, two), std::invalid_argument);
}

}  // namespace
}  // namespace kerf::analysis
