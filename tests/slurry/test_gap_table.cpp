// The wire-ingot gap along radial rays (src/kerf/slurry/gap_table.hpp), against analytic
// ray-circle and ray-line intersections.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include "kerf/geom/random.hpp"
#include "kerf/slurry/gap_table.hpp"

namespace {
using kerf::Vec2;
using kerf::Vec3;
using kerf::geom::Rng;
using kerf::slurry::GapTable;
constexpr double kPi = std::numbers::pi;

// A closed polygon of n vertices on the circle (centre 0, radius R0), as a polyline whose
// last vertex repeats the first.
std::vector<Vec2> circlePolyline(double R0, int n) {
  std::vector<Vec2> p;
  for (int k = 0; k <= n; ++k) {
    const double a = 2.0 * kPi * k / n;
    p.emplace_back(R0 * std::cos(a), R0 * std::sin(a));
  }
  return p;
}

// Ray from c in direction d against the circle |x| = R0 (c inside): the positive root of
// |c + t d|^2 = R0^2.
double rayCircle(const Vec2& c, const Vec2& d, double R0) {
  const double b = c.dot(d);
  return -b + std::sqrt(b * b - c.squaredNorm() + R0 * R0);
}

TEST(GapTable, ConcentricCircleGivesTheAnnulusWidth) {
  const double R0 = 90e-6, rw = 70e-6;
  const int n = 200;
  GapTable table;
  table.build(Vec2::Zero(), rw, circlePolyline(R0, n));
  ASSERT_TRUE(table.hasHits());
  ASSERT_EQ(table.bins(), 1024);
  // A chord of the n-gon lies inside the circle by at most the sag R0 (1 - cos(pi/n))
  // = 1.1e-8 m here (0.06 % of the gap): every ray hits between R0 cos(pi/n) and R0.
  const double sag = R0 * (1.0 - std::cos(kPi / n));
  Rng rng(1);
  for (int i = 0; i < 2000; ++i) {
    const double a = rng.uniform(-kPi, kPi);
    const Vec2 p = (rw + rng.uniform(0.0, 20e-6)) * Vec2(std::cos(a), std::sin(a));
    const double g = table.gap(p);
    ASSERT_LE(g, R0 - rw + 1e-18);  // + round-off of R0 - rw
    ASSERT_GE(g, R0 - rw - sag - 1e-18);
  }
  // At the node angles the value is the exact ray-chord intersection:
  // t = R0 cos(pi/n) / cos(theta - phi_mid), phi_mid the middle of the chord's arc.
  for (int i = 0; i < table.bins(); i += 7) {
    const double theta = 2.0 * kPi * i / table.bins();
    const double chord = std::floor(theta / (2.0 * kPi / n));
    const double mid = (chord + 0.5) * 2.0 * kPi / n;
    const double t = R0 * std::cos(kPi / n) / std::cos(theta - mid);
    EXPECT_NEAR(table.binGaps()[static_cast<std::size_t>(i)], t - rw, 1e-17) << "node " << i;
  }
  EXPECT_NEAR(table.surfaceDistance(Vec2(75e-6, 0.0)), 5e-6, 1e-18);
  EXPECT_EQ(table.centre(), Vec2::Zero());
}

TEST(GapTable, OffCentreWireMatchesRayCircleIntersection) {
  const double R0 = 90e-6, rw = 70e-6;
  const Vec2 c(3e-6, 8e-6);  // wire pressed towards +y (feed) and a little to +x
  const int n = 4000;
  GapTable table;
  table.build(c, rw, circlePolyline(R0, n));
  // Tolerance: the chord sag R0 (1 - cos(pi/n)) = 2.8e-11 m, stretched along an oblique
  // ray by 1/cos(alpha) with sin(alpha) <= |c|/R0; plus the linear interpolation in angle,
  // dtheta^2/8 max|t''| with dtheta = 2 pi / bins, t'' taken from the analytic t(theta).
  const double sag = R0 * (1.0 - std::cos(kPi / n)) / std::sqrt(1.0 - c.squaredNorm() / (R0 * R0));
  double maxCurv = 0.0;
  for (double a = 0.0; a < 2.0 * kPi; a += 1e-3) {
    const double e = 1e-4;
    const auto t = [&](double x) { return rayCircle(c, Vec2(std::cos(x), std::sin(x)), R0); };
    maxCurv = std::max(maxCurv, std::abs(t(a + e) - 2.0 * t(a) + t(a - e)) / (e * e));
  }
  const double dtheta = 2.0 * kPi / table.bins();
  const double tol = sag + dtheta * dtheta / 8.0 * maxCurv * 1.01;  // 1 % for the FD t''
  ASSERT_LT(tol, 1e-9);  // it is a sharp test: 1e-9 m against a gap of ~10-30 um
  Rng rng(2);
  double worst = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const double a = rng.uniform(-kPi, kPi);
    const Vec2 d(std::cos(a), std::sin(a));
    const Vec2 p = c + (rw + 5e-6) * d;
    const double expected = rayCircle(c, d, R0) - rw;
    worst = std::max(worst, std::abs(table.gap(p) - expected));
  }
  EXPECT_LT(worst, tol);
  // The gap really varies around the wire: 90 - 70 - 8.5 um on the +c side, +8.5 opposite.
  const Vec2 towards = c.normalized();
  EXPECT_NEAR(table.gap(c + towards * 80e-6), R0 - rw - c.norm(), 1e-9);
  EXPECT_NEAR(table.gap(c - towards * 80e-6), R0 - rw + c.norm(), 1e-9);
}

// The kerf: a semicircular front of radius R0 about the wire centre at +y, straight flanks
// x = -R0 and x = +R0 down to y = -depth, open towards -y (MODEL.md 7).
std::vector<Vec2> kerfProfile(double R0, double depth, int frontSegments) {
  std::vector<Vec2> p;
  p.emplace_back(-R0, -depth);
  for (int k = 0; k <= frontSegments; ++k) {
    const double a = kPi - kPi * k / frontSegments;
    p.emplace_back(R0 * std::cos(a), R0 * std::sin(a));
  }
  p.emplace_back(R0, -depth);
  return p;
}

TEST(GapTable, RaysThroughTheOpenEndTakeTheNearestHit) {
  const double R0 = 90e-6, rw = 70e-6, depth = 0.9 * R0;
  GapTable table;
  const int bins = 1024;
  table.build(Vec2::Zero(), rw, kerfProfile(R0, depth, 400), bins);
  // Rays below the flank ends miss: the left flank ends at angle pi + atan(depth/R0).
  const double cornerL = kPi + std::atan(depth / R0);
  const int iL = static_cast<int>(std::floor(cornerL / (2.0 * kPi) * bins));  // last hit
  ASSERT_GT(cornerL / (2.0 * kPi) * bins - iL, 1e-6);  // the corner is not on a node
  const double thetaL = 2.0 * kPi * iL / bins;
  const double flankGap = [&](double theta) { return -R0 / std::cos(theta) - rw; }(thetaL);
  // On the flank the hit is exact (a straight segment: t = R0 / |cos theta|).
  EXPECT_NEAR(table.binGaps()[static_cast<std::size_t>(iL)], flankGap, 1e-18);
  const double theta = thetaL - 10.0 * 2.0 * kPi / bins;
  EXPECT_NEAR(table.gap(Vec2(std::cos(theta), std::sin(theta)) * 80e-6), -R0 / std::cos(theta) - rw,
              1e-17);
  // Just past the corner (nodes iL+3, iL+4, nearer to iL than to the right flank): the
  // value of node iL.
  const double past = 2.0 * kPi * (iL + 3.5) / bins;
  EXPECT_NEAR(table.gap(Vec2(std::cos(past), std::sin(past))), flankGap, 1e-18);
  // Straight down (-y), halfway between the flanks: both sides are equally near and, by
  // symmetry, equal; the mean is that value again.
  EXPECT_NEAR(table.gap(Vec2(0.0, -1.0)), flankGap, 1e-17);
  // Mirror symmetry of the whole table about the y axis: theta -> pi - theta.
  for (int i = 1; i < bins; ++i) {
    const int mirror = (bins / 2 - i + bins) % bins;
    ASSERT_NEAR(table.binGaps()[static_cast<std::size_t>(i)],
                table.binGaps()[static_cast<std::size_t>(mirror)], 1e-15)
        << "node " << i;  // round-off of cos/sin at mirrored angles
  }
  // The front: R0 - rw up to the chord sag of 400 segments over pi (2.8e-10 m).
  EXPECT_NEAR(table.gap(Vec2(0.3, 1.0)), R0 - rw, R0 * (1.0 - std::cos(kPi / 800.0)) + 1e-18);
}

TEST(GapTable, OpenEndOfAnOffCentreWireFillsFromEachSide) {
  // Wire shifted to +x: the two flanks are at different distances, so each side of the
  // opening must take the value of its own flank end.
  const double R0 = 90e-6, rw = 70e-6, depth = 0.9 * R0;
  const Vec2 c(6e-6, 0.0);
  const int bins = 1024;
  GapTable table;
  table.build(c, rw, kerfProfile(R0, depth, 400), bins);
  const auto nodeAngle = [&](int i) { return 2.0 * kPi * i / bins; };
  const auto positive = [](double a) { return a < 0.0 ? a + 2.0 * kPi : a; };
  const double cornerL = positive(std::atan2(-depth - c.y(), -R0 - c.x()));
  const double cornerR = positive(std::atan2(-depth - c.y(), R0 - c.x()));
  const int iL = static_cast<int>(std::floor(cornerL / (2.0 * kPi) * bins));  // last hit
  const int iR = static_cast<int>(std::ceil(cornerR / (2.0 * kPi) * bins));   // first hit
  const double gapL = (-R0 - c.x()) / std::cos(nodeAngle(iL)) - rw;
  const double gapR = (R0 - c.x()) / std::cos(nodeAngle(iR)) - rw;
  ASSERT_GT(std::abs(gapL - gapR), 1e-6);  // the sides differ by ~2 |c| / cos(45 deg)
  const auto at = [&](double a) { return table.gap(c + 80e-6 * Vec2(std::cos(a), std::sin(a))); };
  EXPECT_NEAR(at(nodeAngle(iL) + 2.5 * 2.0 * kPi / bins), gapL, 1e-17);
  EXPECT_NEAR(at(nodeAngle(iR) - 2.5 * 2.0 * kPi / bins), gapR, 1e-17);
  // The node halfway, if the run has odd length, holds the mean; either way the values in
  // the run are gapL up to the middle and gapR beyond it.
  const int run = iR - iL - 1;
  for (int q = 1; q <= run; ++q) {
    const double v = table.binGaps()[static_cast<std::size_t>(iL + q)];
    const double want = q < iR - (iL + q) ? gapL : (q > iR - (iL + q) ? gapR : 0.5 * (gapL + gapR));
    ASSERT_NEAR(v, want, 1e-17) << "node " << iL + q;
  }
}

TEST(GapTable, FloorAndNoIngot) {
  // Profile inside the wire (the ingot cuts into it): the gap is floored, not negative.
  GapTable table;
  table.build(Vec2::Zero(), 70e-6, circlePolyline(60e-6, 64));
  EXPECT_LT(table.binGaps()[0], 0.0);
  EXPECT_EQ(table.gap(Vec2(1, 0)), table.minGap());
  EXPECT_GT(table.minGap(), 0.0);
  table.setMinGap(1e-6);
  EXPECT_EQ(table.gap(Vec2(0, 1)), 1e-6);
  // No profile: no ingot, infinite gap, and hence still fluid moving with the wire.
  table.build(Vec2::Zero(), 70e-6, {});
  EXPECT_FALSE(table.hasHits());
  EXPECT_TRUE(std::isinf(table.gap(Vec2(1, 1))));
  const auto s = kerf::slurry::sampleCouette(table, Vec3(80e-6, 0, 0), 5.0, false);
  EXPECT_EQ(s.velocity, Vec3(0, 0, 5.0));
  EXPECT_EQ(s.rotation, Vec3::Zero());
}

TEST(GapTable, RebuildReusesStorageAndSampleCouetteCombines) {
  const double R0 = 90e-6, rw = 70e-6;
  const auto profile = kerfProfile(R0, 0.9 * R0, 50);
  GapTable table;
  table.build(Vec2(0.0, 1e-6), rw, profile);
  const double* data = table.binGaps().data();
  table.build(Vec2(0.0, 2e-6), rw, profile);
  EXPECT_EQ(table.binGaps().data(), data);  // no allocation once warm
  // A grain straight ahead of the wire (+y): h = R0 - rw - 2 um (up to the sag of 50
  // segments, 4e-8 m), s = 6 um, u = v_w (1 - s/h), Omega along -x (e_theta at e_r = +y).
  const Vec3 pos(0.0, 2e-6 + rw + 6e-6, 3e-4);
  const auto sample = kerf::slurry::sampleCouette(table, pos, 5.0, false);
  const double h = R0 - rw - 2e-6;
  EXPECT_NEAR(sample.gap, h, R0 * (1.0 - std::cos(kPi / 100.0)));
  EXPECT_NEAR(sample.s, 6e-6, 1e-18);
  EXPECT_NEAR(sample.velocity.z(), 5.0 * (1.0 - 6e-6 / sample.gap), 1e-12);
  EXPECT_NEAR(sample.rotation.x(), -5.0 / (2.0 * sample.gap), 1e-6);
  EXPECT_NEAR(sample.rotation.y(), 0.0, 1e-6);
}

// The branch-free polar angle of the per-grain lookup against libm's atan2, in ulps of the
// result. Bound 2 ulp: q = min/max, the reduced argument r and the octant's pi/2 - t and
// pi - t each round once (half an ulp each, and r's error enters scaled by at most 1/16);
// measured: at most 2, about 29 % of the points differ from glibc's correctly rounded value
// in the last bit.
TEST(PolarAngle, IsWithinTwoUlpOfAtan2InEveryOctantAndExactOnTheAxes) {
  auto ulps = [](double a, double b) {
    std::int64_t ia = 0, ib = 0;
    std::memcpy(&ia, &a, sizeof a);
    std::memcpy(&ib, &b, sizeof b);
    return static_cast<std::int64_t>(std::llabs(ia - ib));
  };
  Rng rng(17);
  std::int64_t worst = 0;
  for (int k = 0; k < 400000; ++k) {
    // Every octant, scales from a grain to the wire, and points near the axes and diagonals.
    const double scale = std::pow(10.0, rng.uniform(-9.0, -2.0));
    double x = rng.uniform(-1.0, 1.0) * scale, y = rng.uniform(-1.0, 1.0) * scale;
    if (k % 4 == 1) y = x * (1.0 + rng.uniform(-1e-9, 1e-9));  // near the diagonal
    if (k % 4 == 2) y = x * rng.uniform(-1e-6, 1e-6);          // near the x axis
    if (k % 4 == 3) x = y * rng.uniform(-1e-6, 1e-6);          // near the y axis
    const double mine = kerf::slurry::polarAngle(y, x), ref = std::atan2(y, x);
    ASSERT_EQ(std::signbit(mine), std::signbit(ref)) << x << " " << y;
    worst = std::max(worst, ulps(mine, ref));
  }
  EXPECT_LE(worst, 2);
  EXPECT_EQ(kerf::slurry::polarAngle(0.0, 3.0), 0.0);
  EXPECT_EQ(kerf::slurry::polarAngle(3.0, 0.0), kPi / 2);
  EXPECT_EQ(kerf::slurry::polarAngle(0.0, -3.0), kPi);
  EXPECT_EQ(kerf::slurry::polarAngle(-0.0, -3.0), -kPi);
  EXPECT_EQ(kerf::slurry::polarAngle(-3.0, 0.0), -kPi / 2);
  EXPECT_EQ(kerf::slurry::polarAngle(2.0, 2.0), kPi / 4);
  EXPECT_EQ(kerf::slurry::polarAngle(-2.0, -2.0), -3 * kPi / 4);
  EXPECT_EQ(kerf::slurry::polarAngle(0.0, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(kerf::slurry::polarAngle(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(kerf::slurry::polarAngle(1.0, std::nan(""))));
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(kerf::slurry::polarAngle(inf, 1.0), kPi / 2);
  EXPECT_EQ(kerf::slurry::polarAngle(1.0, -inf), kPi);
}

}  // namespace
