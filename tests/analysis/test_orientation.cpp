#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "kerf/analysis/orientation.hpp"
#include "kerf/geom/random.hpp"

namespace kerf::analysis {
namespace {

TEST(Orientation, AlignedGivesOne) {
  std::vector<Eigen::Vector3d> axes{{0, 0, 1}, {0, 0, -1}, {0, 0, 2}};  // sign, length free
  const auto s = orientationStats(axes);
  EXPECT_EQ(s.count, 3);
  EXPECT_DOUBLE_EQ(s.order, 1.0);
  EXPECT_DOUBLE_EQ(s.meanAbsCos, 1.0);
  EXPECT_DOUBLE_EQ(s.histogram.front(), 1.0);
}

TEST(Orientation, PerpendicularGivesMinusHalf) {
  std::vector<Eigen::Vector3d> axes;
  for (int i = 0; i < 12; ++i) {
    const double p = 2.0 * std::numbers::pi * i / 12;
    axes.emplace_back(std::cos(p), std::sin(p), 0.0);
  }
  const auto s = orientationStats(axes);
  EXPECT_NEAR(s.order, -0.5, 1e-15);  // round-off of |a.w| ~ 1e-17
  EXPECT_NEAR(s.meanAbsCos, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.histogram.back(), 1.0);  // 90 deg lands in the last bin
}

TEST(Orientation, IsotropicGivesZeroOrder) {
  // cos = u uniform on [-1, 1]: P2(u) has mean 0 and variance 1/5; |u| has mean 1/2 and
  // variance 1/12. N = 20000 -> standard errors 0.0032 and 0.0020; tolerance 5 of them.
  const int n = 20000;
  geom::Rng rng(11);
  std::vector<Eigen::Vector3d> axes;
  for (int i = 0; i < n; ++i) axes.push_back(rng.unitVector());
  const auto s = orientationStats(axes, Eigen::Vector3d::UnitZ(), 9);
  EXPECT_NEAR(s.order, 0.0, 5.0 * std::sqrt(0.2 / n));
  EXPECT_NEAR(s.meanAbsCos, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / n));
  // Bin [a, b] (degrees from the axis) holds cos a - cos b of an isotropic population;
  // binomial standard error sqrt(p (1 - p) / n), 5 of them.
  ASSERT_EQ(s.histogram.size(), 9u);
  for (int k = 0; k < 9; ++k) {
    const double lo = 10.0 * k * std::numbers::pi / 180,
                 hi = 10.0 * (k + 1) * std::numbers::pi / 180;
    const double p = std::cos(lo) - std::cos(hi);
    EXPECT_NEAR(s.histogram[k], p, 5.0 * std::sqrt(p * (1 - p) / n)) << "bin " << k;
  }
}

TEST(Orientation, OtherWireAxis) {
  std::vector<Eigen::Vector3d> axes{{1, 0, 0}};
  EXPECT_DOUBLE_EQ(orientationStats(axes, Eigen::Vector3d(3, 0, 0)).order, 1.0);
  // 45 deg: cos^2 = 1/2 -> S = 1/4.
  std::vector<Eigen::Vector3d> diag{{1, 0, 1}};
  EXPECT_NEAR(orientationStats(diag).order, 0.25, 1e-15);
}

TEST(Orientation, LongAxisOfAProlateBox) {
  // Box 2 x 1 x 1 along a rotated direction: I_long = m (1 + 1)/12 is the smallest moment.
  const Eigen::Vector3d dims(2.0, 1.0, 1.0);
  Eigen::Matrix3d body = Eigen::Matrix3d::Zero();
  body(0, 0) = (dims.y() * dims.y() + dims.z() * dims.z()) / 12;
  body(1, 1) = (dims.x() * dims.x() + dims.z() * dims.z()) / 12;
  body(2, 2) = (dims.x() * dims.x() + dims.y() * dims.y()) / 12;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d axis = longAxis(R * body * R.transpose());
  EXPECT_NEAR(std::abs(axis.dot(R.col(0))), 1.0, 1e-12);  // eigen-solver accuracy
}

}  // namespace
}  // namespace kerf::analysis
