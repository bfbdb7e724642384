// Grain generator and grit size distributions (MODEL.md 5).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "kerf/geom/grains.hpp"

using namespace kerf;
using namespace kerf::geom;

namespace {

void expectClosedConvex(const ConvexPolyhedron& p) {
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p.eulerCharacteristic(), 2);
  const double tol = 1e-9 * p.circumradius();  // the construction tolerance
  for (const auto& f : p.faces())
    for (const auto& v : p.vertices()) ASSERT_LE(f.plane.signedDistance(v), tol);
  for (const auto& ef : p.edgeFaces()) ASSERT_GE(ef.second, 0);  // every edge has two faces
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(Grits, TableHasTheModelValues) {
  // MODEL.md 5 table (FEPA 42-2 sedimentation values).
  struct Row {
    const char* name;
    double ds3, ds50, ds94;
  };
  for (const Row& r : {Row{"F400", 32, 17.3, 8}, Row{"F500", 25, 12.8, 5}, Row{"F600", 19, 9.3, 3},
                       Row{"F800", 14, 6.5, 2}}) {
    const GritSpec* g = findGrit(r.name);
    ASSERT_NE(g, nullptr) << r.name;
    EXPECT_EQ(g->ds3_max_um, r.ds3);
    EXPECT_EQ(g->ds50_um, r.ds50);
    EXPECT_EQ(g->ds94_min_um, r.ds94);
  }
  EXPECT_EQ(findGrit("f800"), findGrit("F800"));
  EXPECT_EQ(findGrit("F801"), nullptr);
  EXPECT_EQ(findGrit(""), nullptr);
  // Coarse to fine, and ds94 < ds50 < ds3 in every row.
  const auto& all = knownGrits();
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_LT(all[i].ds94_min_um, all[i].ds50_um);
    EXPECT_LT(all[i].ds50_um, all[i].ds3_max_um);
    if (i > 0) {
      EXPECT_LT(all[i].ds50_um, all[i - 1].ds50_um);
    }
  }
}

TEST(Grits, LogNormalParameters) {
  const GritDistribution d(*findGrit("F800"));
  // sigma = min(ln(14/6.5)/1.881, ln(6.5/2)/1.555) = min(0.40783, 0.75798).
  EXPECT_NEAR(d.sigmaLn(), std::log(14.0 / 6.5) / 1.881, 1e-15);
  EXPECT_DOUBLE_EQ(d.median(), 6.5e-6);
  EXPECT_DOUBLE_EQ(d.lower(), 2e-6);
  EXPECT_DOUBLE_EQ(d.upper(), 14e-6);
  const GritDistribution debris(*findGrit("F800"), 0.5);
  EXPECT_DOUBLE_EQ(debris.median(), 3.25e-6);
  EXPECT_DOUBLE_EQ(debris.upper(), 7e-6);
  EXPECT_DOUBLE_EQ(debris.sigmaLn(), d.sigmaLn());
}

TEST(Grits, SamplesInsideLimitsWithTheMedian) {
  const GritDistribution dist(*findGrit("F800"));
  Rng rng(1);
  std::vector<double> d;
  for (int i = 0; i < 4000; ++i) d.push_back(dist.sample(rng));
  for (double x : d) {
    ASSERT_GE(x, 2e-6);
    ASSERT_LE(x, 14e-6);
  }
  // Truncation shifts the median by -1.4 % (quantile (0.002+0.970)/2 of the log-normal);
  // its sampling error is ~1.25 sigma/sqrt(n) = 0.8 %: +-5 % is the FEPA check.
  EXPECT_NEAR(median(d), 6.5e-6, 0.05 * 6.5e-6);
  // ds3 is the 97 % quantile of the untruncated law: ~3 % of draws were rejected above it,
  // so the kept sample reaches close to it but not past it.
  EXPECT_GT(*std::max_element(d.begin(), d.end()), 11e-6);
  // Log-spread: the standard deviation of ln d, from the truncated law ~0.37 (sigma 0.408
  // cut at +1.88 sigma); a rough band so that a wrong sigma (say 0.76) fails.
  double m = 0, m2 = 0;
  for (double x : d) {
    m += std::log(x);
    m2 += std::log(x) * std::log(x);
  }
  m /= d.size();
  const double sd = std::sqrt(m2 / d.size() - m * m);
  EXPECT_GT(sd, 0.32);
  EXPECT_LT(sd, 0.42);
}

TEST(Grits, UpperBoundCapsTheDrawsAndStaysInsideTheLimits) {
  GritDistribution dist(*findGrit("F800"));
  dist.setUpperBound(8e-6);
  EXPECT_DOUBLE_EQ(dist.upper(), 8e-6);
  Rng rng(3);
  double largest = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const double x = dist.sample(rng);
    ASSERT_GE(x, 2e-6);
    ASSERT_LE(x, 8e-6);
    largest = std::max(largest, x);
  }
  // Of the log-normal truncated to [2, 8] um, 1.6 % lies in 7.9-8 um (Phi(0.509) -
  // Phi(0.478) over Phi(0.509) - Phi(-2.889)): 2000 draws all miss it with probability e^-32.
  EXPECT_GT(largest, 7.9e-6);
  dist.setUpperBound(20e-6);  // never above ds3 ...
  EXPECT_DOUBLE_EQ(dist.upper(), 8e-6);
  dist.setUpperBound(1e-6);  // ... nor below the lower bound
  EXPECT_DOUBLE_EQ(dist.upper(), 2e-6);
}

TEST(Grains, ThousandsOfF800AreClosedConvexAndSized) {
  const GritDistribution dist(*findGrit("F800"));
  Rng rng(42);
  std::vector<double> d;
  for (int i = 0; i < 2000; ++i) {
    const Grain g = drawGrain(ShapeMode::Normal, dist, ShapeParams{}, rng);
    ASSERT_NO_FATAL_FAILURE(expectClosedConvex(g.shape)) << "grain " << i;
    EXPECT_EQ(g.shapeClass, ShapeClass::Normal);
    // Scaled to the volume-equivalent diameter: exact up to round-off.
    EXPECT_NEAR(g.shape.equivalentDiameter(), g.dEq, 1e-12 * g.dEq);
    EXPECT_NEAR(g.shape.centroid().norm(), 0.0, 1e-12 * g.dEq);
    const Mat3 I = g.shape.massProperties().inertia;
    EXPECT_NEAR(I(0, 1), 0.0, 1e-10 * I.norm());
    EXPECT_NEAR(I(0, 2), 0.0, 1e-10 * I.norm());
    EXPECT_NEAR(I(1, 2), 0.0, 1e-10 * I.norm());
    EXPECT_GE(g.shape.faces().size(), 6u);
    EXPECT_LE(g.shape.faces().size(), 14u);  // 6 box faces + 8 cuts at most
    d.push_back(g.dEq);
  }
  for (double x : d) {
    EXPECT_GE(x, 2e-6);
    EXPECT_LE(x, 14e-6);
  }
  EXPECT_NEAR(median(d), 6.5e-6, 0.05 * 6.5e-6);
}

TEST(Grains, ShapeClassesHaveTheirAspectRatios) {
  Rng rng(9);
  const ShapeParams params;
  auto stats = [&](ShapeClass c) {
    double ar = 0, maxMid = 0, midMin = 0;
    const int n = 400;
    for (int i = 0; i < n; ++i) {
      const Grain g = makeGrain(c, 6.5e-6, params, rng);
      EXPECT_NO_FATAL_FAILURE(expectClosedConvex(g.shape));
      // Principal axes ascend in moment: x is the long axis, z the short one.
      const double ex = g.shape.extent(Vec3::UnitX()), ey = g.shape.extent(Vec3::UnitY()),
                   ez = g.shape.extent(Vec3::UnitZ());
      ar += aspectRatio(g.shape);
      maxMid += ex / ey;
      midMin += ey / ez;
    }
    return std::array<double, 3>{ar / n, maxMid / n, midMin / n};
  };
  const auto normal = stats(ShapeClass::Normal);
  const auto prolate = stats(ShapeClass::Prolate);
  const auto oblate = stats(ShapeClass::Oblate);
  // Measured (seed 9): normal 1.43; prolate 1.54 (x/y 1.52, y/z 1.00); oblate 2.58
  // (x/y 1.02, y/z 2.52). Extents are taken along the principal axes: where two moments
  // are nearly equal (the square cross-section of a 2x1x1 body) those axes turn freely in
  // that plane, so a 1 x 1 section can measure up to 1.41 and the prolate ratio reads
  // below 2, the oblate one above. Per-grain spread 0.14-0.20, so the difference of two
  // means over 400 grains has a standard error of 0.012: the measured gap 0.11 is 9 sigma,
  // and requiring 0.05 leaves 5 sigma of margin while a class-blind generator (gap 0) fails.
  EXPECT_GT(prolate[0], normal[0] + 0.05);
  EXPECT_GT(oblate[0], normal[0] + 0.5);
  EXPECT_LT(normal[0], 1.6);
  // Prolate: one long axis (x/y > 1, y/z ~ 1); oblate: one short axis (x/y ~ 1, y/z ~ 2).
  EXPECT_GT(prolate[1], 1.35);
  EXPECT_LT(prolate[2], 1.15);
  EXPECT_LT(oblate[1], 1.15);
  EXPECT_GT(oblate[2], 1.8);
}

TEST(Grains, SameSeedSameGrains) {
  const GritDistribution dist(*findGrit("F600"));
  auto draw = [&](std::uint64_t seed) {
    Rng rng(seed);
    std::vector<Grain> gs;
    for (int i = 0; i < 50; ++i)
      gs.push_back(drawGrain(ShapeMode::Mixture, dist, ShapeParams{}, rng));
    return gs;
  };
  const auto a = draw(123), b = draw(123), c = draw(124);
  bool anyDifferent = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].shapeClass, b[i].shapeClass);
    EXPECT_EQ(a[i].dEq, b[i].dEq);
    ASSERT_EQ(a[i].shape.vertices().size(), b[i].shape.vertices().size());
    for (std::size_t k = 0; k < a[i].shape.vertices().size(); ++k)
      EXPECT_EQ(a[i].shape.vertices()[k], b[i].shape.vertices()[k]);
    anyDifferent |= a[i].dEq != c[i].dEq;
  }
  EXPECT_TRUE(anyDifferent);
}

TEST(Grains, MixtureDrawsClassesWithEqualChances) {
  const GritDistribution dist(*findGrit("F800"));
  Rng rng(5);
  int count[3] = {0, 0, 0};
  const int n = 3000;
  for (int i = 0; i < n; ++i)
    ++count[static_cast<int>(drawGrain(ShapeMode::Mixture, dist, ShapeParams{}, rng).shapeClass)];
  // Binomial sigma sqrt(n p (1-p)) = 25.8 for p = 1/3: 5 sigma = 129.
  for (int c : count) EXPECT_NEAR(c, n / 3.0, 129);
}

TEST(Grains, ShapeNames) {
  EXPECT_EQ(parseShapeMode("normal"), ShapeMode::Normal);
  EXPECT_EQ(parseShapeMode("prolate"), ShapeMode::Prolate);
  EXPECT_EQ(parseShapeMode("oblate"), ShapeMode::Oblate);
  EXPECT_EQ(parseShapeMode("mixture"), ShapeMode::Mixture);
  EXPECT_FALSE(parseShapeMode("cubic").has_value());
  EXPECT_STREQ(shapeClassName(ShapeClass::Prolate), "prolate");
  EXPECT_STREQ(shapeClassName(ShapeClass::Oblate), "oblate");
  EXPECT_STREQ(shapeClassName(ShapeClass::Normal), "normal");
}
