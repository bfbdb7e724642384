#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "kerf/geom/random.hpp"
#include "kerf/saw/ingot_profile.hpp"

namespace kerf::saw {
namespace {

constexpr double kPi = std::numbers::pi;
const Vec2 kCentre(3e-6, -2e-6);  // off the origin so that no formula hides a centre at 0
constexpr double kWireRadius = 70e-6, kGap = 28e-6, kR0 = kWireRadius + kGap;
// Positions are ~1e-4 m: double round-off ~1e-20 m per operation; 1e-15 m (1 fm) is far
// above that and far below any physical length here.
constexpr double kPosTol = 1e-15;

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

IngotProfile defaultKerf() {
  return IngotProfile::initialKerf(kCentre, kWireRadius, kGap, 8, 25);
}

TEST(IngotProfile, InitialKerfLayout) {
  const IngotProfile p = defaultKerf();
  ASSERT_EQ(p.partitionCount(), 41);
  ASSERT_EQ(p.vertices().size(), 42u);
  EXPECT_EQ(p.frontFirst(), 8);  // partition 9
  EXPECT_EQ(p.frontLast(), 32);  // partition 33
  EXPECT_FALSE(p.isFront(7));
  EXPECT_TRUE(p.isFront(8));
  EXPECT_TRUE(p.isFront(32));
  EXPECT_FALSE(p.isFront(33));
  // Left flank bottom -> top, one radius below the centre up to the centre.
  EXPECT_NEAR(p.vertices()[0].x(), kCentre.x() - kR0, kPosTol);
  EXPECT_NEAR(p.vertices()[0].y(), kCentre.y() - kR0, kPosTol);
  EXPECT_NEAR(p.vertices()[8].y(), kCentre.y(), kPosTol);
  EXPECT_NEAR(p.vertices()[41].x(), kCentre.x() + kR0, kPosTol);
  EXPECT_NEAR(p.vertices()[41].y(), kCentre.y() - kR0, kPosTol);
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(p.length(k), kR0 / 8, kPosTol);
    EXPECT_NEAR(p.angle(k), kPi, 1e-15);  // exactly vertical: atan2(0, -1)
    EXPECT_NEAR(p.angle(40 - k), 0.0, 1e-15);
    EXPECT_NEAR(p.normal(k).x(), -1.0, 1e-15);
  }
  // Front: chords of the circle R0, mid-angles pi (1 - (j + 1/2)/25), outward radial normals.
  const double delta = kPi / 25;
  for (int j = 0; j < 25; ++j) {
    const int k = 8 + j;
    const double mid = kPi * (1.0 - (j + 0.5) / 25);
    EXPECT_NEAR(p.angle(k), mid, 1e-14);  // atan2 of a normalised difference: ~10 ulp
    EXPECT_NEAR(p.length(k), 2 * kR0 * std::sin(delta / 2), kPosTol);
    EXPECT_NEAR((p.midpoint(k) - kCentre).norm(), kR0 * std::cos(delta / 2), kPosTol);
    EXPECT_NEAR((p.vertices()[k] - kCentre).norm(), kR0, kPosTol);
  }
  EXPECT_NEAR(p.angle(20), kPi / 2, 1e-14);  // partition 21: the apex
  EXPECT_NEAR(p.kerfWidth(), 2 * kR0, kPosTol);
}

TEST(IngotProfile, NarrowerSidesKeepTheApexGapAndAContinuousFront) {
  // ingot.side_gap_ratio 0.4: the front circle Rs = r_w + 0.4 gap0 about a centre
  // 0.6 gap0 ahead of the wire; the wire-ingot gap is gap0 at the apex and 0.4 gap0 at the
  // sides; flanks vertical, joined to the circle without a step.
  const double side = 0.4 * kGap, rs = kWireRadius + side;
  const Vec2 cf = kCentre + Vec2(0.0, kGap - side);
  const IngotProfile p = IngotProfile::initialKerf(kCentre, kWireRadius, kGap, 8, 25, side);
  ASSERT_EQ(p.partitionCount(), 41);
  EXPECT_NEAR(p.kerfWidth(), 2 * rs, kPosTol);
  // The apex vertex (front vertex 12.5 is a chord midpoint: take the apex partition's
  // midpoint, at R cos(delta/2) from the circle's centre).
  const double delta = kPi / 25;
  EXPECT_NEAR(p.midpoint(20).y() - kCentre.y(), kGap - side + rs * std::cos(delta / 2), kPosTol);
  EXPECT_NEAR(p.midpoint(20).x(), kCentre.x(), kPosTol);
  // Sides: the junctions at the circle centre's height, a side gap of `side` from the
  // wire's axis line x = centre.x.
  EXPECT_NEAR(p.vertices()[8].x(), kCentre.x() - rs, kPosTol);
  EXPECT_NEAR(p.vertices()[8].y(), cf.y(), kPosTol);
  EXPECT_NEAR(p.vertices()[33].x(), kCentre.x() + rs, kPosTol);
  EXPECT_NEAR(p.vertices()[33].y(), cf.y(), kPosTol);
  // Flanks from one radius Rs below the wire's centre, vertical, in equal segments.
  EXPECT_NEAR(p.vertices()[0].y(), kCentre.y() - rs, kPosTol);
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(p.length(k), (rs + kGap - side) / 8, kPosTol);
    EXPECT_NEAR(p.angle(k), kPi, 1e-15);
    EXPECT_NEAR(p.angle(40 - k), 0.0, 1e-15);
  }
  // Every front vertex on the circle; every point of the front at least the side gap
  // from the wire's surface (the front is nearest the wire at its ends).
  for (int i = 8; i <= 33; ++i) {
    EXPECT_NEAR((p.vertices()[i] - cf).norm(), rs, kPosTol) << i;
    EXPECT_GE((p.vertices()[i] - kCentre).norm() - kWireRadius, side - kPosTol) << i;
  }
  // A side gap equal to gap0 is the semicircle, bit for bit.
  const IngotProfile same = IngotProfile::initialKerf(kCentre, kWireRadius, kGap, 8, 25, kGap);
  const IngotProfile semi = defaultKerf();
  for (std::size_t i = 0; i < semi.vertices().size(); ++i) {
    EXPECT_EQ(same.vertices()[i].x(), semi.vertices()[i].x()) << i;
    EXPECT_EQ(same.vertices()[i].y(), semi.vertices()[i].y()) << i;
  }
  EXPECT_THROW(IngotProfile::initialKerf(kCentre, kWireRadius, kGap, 8, 25, 1.5 * kGap),
               std::invalid_argument);
}

TEST(IngotProfile, ElementsAreConvexCounterClockwiseRectangles) {
  const IngotProfile p = defaultKerf();
  const double t = 10e-6;
  for (int k = 0; k < p.partitionCount(); ++k) {
    const auto q = p.element(k, t);
    double area2 = 0.0;
    for (int i = 0; i < 4; ++i) {
      const Vec2 e0 = q[(i + 1) % 4] - q[i], e1 = q[(i + 2) % 4] - q[(i + 1) % 4];
      EXPECT_GT(cross(e0, e1), 0.0) << k;  // every turn left: convex and CCW
      area2 += cross(q[i], q[(i + 1) % 4]);
    }
    // Shoelace area = length x thickness (relative round-off ~1e-15, allow 1e-12).
    EXPECT_NEAR(0.5 * area2, p.length(k) * t, 1e-12 * p.length(k) * t) << k;
    // The brick lies on the material side: its far edge is along the outward normal.
    EXPECT_NEAR(p.normal(k).dot(q[3] - q[0]), t, 1e-18);
  }
}

TEST(IngotProfile, UniformOffsetOfAFineSemicircleIsALargerSemicircle) {
  const int nFront = 200;
  const double du = 2e-6, delta = kPi / nFront;
  IngotProfile p = IngotProfile::initialKerf(kCentre, kWireRadius, kGap, 8, nFront);
  const IngotProfile before = p;
  std::vector<double> d(static_cast<std::size_t>(p.partitionCount()), du);
  p.offset(d);
  // Chords of R0 sit R0 cos(delta/2) from the centre; moved by du their vertices lie at
  // R0 + du / cos(delta/2) and their midpoints at R0 cos(delta/2) + du. So every point is
  // within sag = R0 (1 - cos(delta/2)) + du (1/cos(delta/2) - 1) of the circle R0 + du
  // (3.0 nm + 0.25 pm here).
  const double c = std::cos(delta / 2);
  const double sag = kR0 * (1 - c) + du * (1 / c - 1);
  for (int k = p.frontFirst(); k <= p.frontLast(); ++k) {
    EXPECT_NEAR((p.midpoint(k) - kCentre).norm(), kR0 + du, sag + kPosTol);
    EXPECT_NEAR((p.vertices()[k] - kCentre).norm(), kR0 + du, sag + kPosTol);
    // Exact forms of the same statements for the interior chords (the end chords share a
    // vertex with the flank, which sits at its own junction point, tested below).
    if (k > p.frontFirst() && k < p.frontLast()) {
      EXPECT_NEAR((p.midpoint(k) - kCentre).norm(), kR0 * c + du, kPosTol);
      EXPECT_NEAR((p.vertices()[k] - kCentre).norm(), kR0 + du / c, kPosTol);
    }
    // Each chord moved along its own normal by du, direction kept.
    EXPECT_NEAR(before.normal(k).dot(p.midpoint(k) - before.midpoint(k)), du, kPosTol);
    EXPECT_NEAR(cross(before.normal(k), p.normal(k)), 0.0, 1e-12);
  }
  // Flanks moved outward by du; the kerf is 2 (R0 + du) wide.
  for (int k = 0; k < p.frontFirst(); ++k) {
    EXPECT_NEAR(p.vertices()[k].x(), kCentre.x() - kR0 - du, kPosTol);
    EXPECT_NEAR(p.vertices()[k].y(), before.vertices()[k].y(), kPosTol);
  }
  EXPECT_NEAR(p.vertices().back().x(), kCentre.x() + kR0 + du, kPosTol);
  EXPECT_NEAR(p.kerfWidth(), 2 * (kR0 + du), kPosTol);
}

TEST(IngotProfile, FrontChordsWiden) {
  // Default 25 chords, uniform du: interior chords scale by (R0 cos + du) / (R0 cos), i.e.
  // the factor (R0 + du)/R0 up to du/R0 (1/cos(delta/2) - 1) = 4e-5 relative for du = 2 um.
  const double du = 2e-6, delta = kPi / 25, c = std::cos(delta / 2);
  IngotProfile p = defaultKerf();
  const IngotProfile before = p;
  p.offset(std::vector<double>(41, du));
  for (int k = p.frontFirst() + 1; k < p.frontLast(); ++k) {
    const double ratio = p.length(k) / before.length(k);
    EXPECT_NEAR(ratio, (kR0 * c + du) / (kR0 * c), 1e-12);  // exact relation, round-off only
    EXPECT_NEAR(ratio, (kR0 + du) / kR0, du / kR0 * (1 / c - 1) + 1e-12);
    EXPECT_GT(ratio, 1.0);
  }
  // Junction: the offset flank x = -(R0 + du) meets the offset first chord at height
  // du tan(delta/4) above the centre (n . p = R0 cos(delta/2) + du, n at pi - delta/2).
  const Vec2 j = p.vertices()[8] - kCentre;
  EXPECT_NEAR(j.x(), -(kR0 + du), kPosTol);
  EXPECT_NEAR(j.y(), du * std::tan(delta / 4), kPosTol);
  EXPECT_GT(p.length(8), before.length(8));  // end chords widen too
  EXPECT_GT(p.length(32), before.length(32));
}

TEST(IngotProfile, EachPartitionMovesByItsOwnDepth) {
  // Differing depths on the front (within the miter limit): every partition ends up on its
  // offset line, parallel to where it was, at distance du_k; the profile stays a single
  // chain whose segments keep their direction (no folds).
  geom::Rng rng(9);
  IngotProfile p = defaultKerf();
  const IngotProfile before = p;
  std::vector<double> du(41, 1e-6);
  for (int k = 8; k <= 32; ++k) du[static_cast<std::size_t>(k)] = rng.uniform(1.0e-6, 1.05e-6);
  p.offset(du);
  for (int k = 0; k < 41; ++k) {
    const Vec2 n = before.normal(k);
    const auto uk = du[static_cast<std::size_t>(k)];
    EXPECT_NEAR(n.dot(p.vertices()[k] - before.vertices()[k]), uk, kPosTol) << k;
    EXPECT_NEAR(n.dot(p.vertices()[k + 1] - before.vertices()[k + 1]), uk, kPosTol) << k;
    EXPECT_GT((p.vertices()[k + 1] - p.vertices()[k])
                  .dot(before.vertices()[k + 1] - before.vertices()[k]),
              0.0);
  }
}

TEST(IngotProfile, OnlyFrontOffsetKeepsTheFlanks) {
  const double du = 1e-6, delta = kPi / 25;
  IngotProfile p = defaultKerf();
  const IngotProfile before = p;
  std::vector<double> d(41, 0.0);
  for (int k = 8; k <= 32; ++k) d[static_cast<std::size_t>(k)] = du;
  p.offset(d);
  // Flank vertices other than the two junctions do not move (bit for bit: du = 0 there).
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(p.vertices()[i], before.vertices()[i]) << i;
    EXPECT_EQ(p.vertices()[41 - i], before.vertices()[41 - i]) << i;
  }
  // Interior front vertices: radius R0 + du / cos(delta/2).
  for (int i = 9; i <= 32; ++i)
    EXPECT_NEAR((p.vertices()[i] - kCentre).norm(), kR0 + du / std::cos(delta / 2), kPosTol);
  // Junction: the exact intersection of x = -R0 with the first chord moved by du lies
  // du / sin(delta/2) = 16 du up the flank, past the chord's far end (a fold); the miter
  // limit takes the average of the two offset points instead: half a du along the chord's
  // normal.
  const Vec2 expected = before.vertices()[8] + 0.5 * du * before.normal(8);
  EXPECT_NEAR((p.vertices()[8] - expected).norm(), 0.0, kPosTol);
  for (int k = 0; k < 41; ++k)  // no fold anywhere
    EXPECT_GT((p.vertices()[k + 1] - p.vertices()[k])
                  .dot(before.vertices()[k + 1] - before.vertices()[k]),
              0.0);
  // The first chord is 3.6 deg from vertical: moving it widens the kerf by ~du/2 per side.
  EXPECT_NEAR(p.kerfWidth(), 2 * (kR0 + 0.5 * du * std::cos(delta / 2)), kPosTol);
}

TEST(IngotProfile, ParallelNeighboursAverage) {
  // Two collinear flank partitions moved by 1 and 3 um: their joint is the average of the
  // two offset points, 2 um out; the ends move with their own partition.
  IngotProfile p({Vec2(0, 0), Vec2(0, 1e-5), Vec2(0, 2e-5)}, 0, -1);
  p.offset(std::vector<double>{1e-6, 3e-6});
  EXPECT_NEAR(p.vertices()[0].x(), -1e-6, kPosTol);
  EXPECT_NEAR(p.vertices()[1].x(), -2e-6, kPosTol);
  EXPECT_NEAR(p.vertices()[2].x(), -3e-6, kPosTol);
  EXPECT_NEAR(p.vertices()[1].y(), 1e-5, kPosTol);
}

bool segmentsCross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return d1 * d2 < 0.0 && d3 * d4 < 0.0;
}

TEST(IngotProfile, ARidgeWhoseTipIsRemovedCollapsesInsteadOfFolding) {
  // Material lies above the polyline (+x travel, normal +y). A ridge points down into the
  // kerf: 45-deg sides and a 0.2 um tip. A uniform 0.3 um offset into the material shortens
  // the tip by 2 du tan(22.5 deg) = 0.249 um, more than its length: the exact offset loses the
  // tip face and the two sides meet. The profile must collapse the tip, not fold it.
  constexpr double um = 1e-6;
  IngotProfile p(
      {Vec2(-2 * um, 1 * um), Vec2(0, -1 * um), Vec2(0.2 * um, -1 * um), Vec2(2.2 * um, 1 * um)}, 0,
      -1);
  const double tip0 = p.length(1);  // the floor is kMinLengthFraction of this
  p.offset(std::vector<double>{0.3 * um, 0.3 * um, 0.3 * um});
  const auto v = p.vertices();
  // The tip keeps its direction and the floor length (within round-off of 1e-9 relative).
  EXPECT_GT((v[2] - v[1]).x(), 0.0);
  EXPECT_NEAR(p.length(1), IngotProfile::kMinLengthFraction * tip0, 1e-9 * tip0);
  EXPECT_FALSE(segmentsCross(v[0], v[1], v[2], v[3]));
  // Where the two offset side lines meet: x = 0.1 um by symmetry; the left side line
  // y = -x - 1 um shifted up by 0.3 sqrt(2) um. The collapsed tip sits on the offset tip
  // line y = -0.7 um, 0.024 um below that point: the bound 0.05 um allows for that.
  const Vec2 meet(0.1 * um, -1.1 * um + 0.3 * std::sqrt(2.0) * um);
  EXPECT_NEAR(p.midpoint(1).x(), 0.1 * um, 1e-9 * um);
  EXPECT_LT((p.midpoint(1) - meet).norm(), 0.05 * um);
}

TEST(IngotProfile, RandomJaggedOffsetsNeverFoldTheKerf) {
  // 400 steps of random depths, most partitions barely moving and three moving 0.5-2 um (the
  // reduced model's few-events regime that folded the profile): no two non-adjacent
  // partitions may cross, and every partition keeps its orientation within 90 deg of the
  // step before, and none may become shorter than its floor.
  IngotProfile p = defaultKerf();
  std::vector<double> lengths0(41);
  for (int k = 0; k < 41; ++k) lengths0[k] = p.length(k);
  geom::Rng rng(7);
  std::vector<double> du(41);
  for (int step = 0; step < 400; ++step) {
    for (double& d : du) d = 0.02e-6 * rng.uniform();
    for (const double big : {2e-6, 1e-6, 0.5e-6})
      du[static_cast<std::size_t>(rng.uniform() * 41.0) % 41] = big;
    std::vector<Vec2> before(p.vertices().begin(), p.vertices().end());
    p.offset(du);
    const auto v = p.vertices();
    for (int k = 0; k < 41; ++k) {
      ASSERT_GT((v[k + 1] - v[k]).dot(before[k + 1] - before[k]), 0.0) << "step " << step;
      ASSERT_GE(p.length(k), (1.0 - 1e-6) * IngotProfile::kMinLengthFraction * lengths0[k]);
    }
    for (int a = 0; a < 41; ++a)
      for (int b = a + 2; b < 41; ++b)
        ASSERT_FALSE(segmentsCross(v[a], v[a + 1], v[b], v[b + 1]))
            << "partitions " << a + 1 << " and " << b + 1 << " cross at step " << step;
  }
}

TEST(IngotProfile, DistanceToAPointIsTheNearestChord) {
  const IngotProfile p = defaultKerf();
  // From the centre, the front chords are nearest: R0 cos(pi / 50) (25 chords on a half
  // circle); the flanks are at R0.
  EXPECT_NEAR(p.distanceTo(kCentre), kR0 * std::cos(kPi / 50.0), kPosTol);
  // 5 um left of the left flank's middle (outside the kerf): 5 um, to the flank.
  EXPECT_NEAR(p.distanceTo(kCentre + Vec2(-kR0 - 5e-6, -0.5 * kR0)), 5e-6, kPosTol);
  // Below the open end of the left flank: the distance to its end vertex.
  const Vec2 end = p.vertices()[0];
  EXPECT_NEAR(p.distanceTo(end + Vec2(3e-6, -4e-6)), 5e-6, kPosTol);
  // The segment distance on its own (3-4-5 triangles), a degenerate segment included.
  const Vec2 a(0, 0), b(10e-6, 0);
  EXPECT_NEAR(pointSegmentDistance(Vec2(4e-6, 3e-6), a, b), 3e-6, kPosTol);    // interior
  EXPECT_NEAR(pointSegmentDistance(Vec2(13e-6, 4e-6), a, b), 5e-6, kPosTol);   // past b
  EXPECT_NEAR(pointSegmentDistance(Vec2(-3e-6, -4e-6), a, a), 5e-6, kPosTol);  // a point
}

TEST(IngotProfile, OffsetCopyLeavesTheOriginal) {
  const IngotProfile p = defaultKerf();
  const std::vector<Vec2> original(p.vertices().begin(), p.vertices().end());
  std::vector<double> crack(41, 0.0);
  for (int k = 0; k < 41; ++k) crack[static_cast<std::size_t>(k)] = 0.5e-6 + 0.01e-6 * k;
  const IngotProfile c = p.offsetCopy(crack);
  for (std::size_t i = 0; i < original.size(); ++i) EXPECT_EQ(p.vertices()[i], original[i]);
  IngotProfile q = p;
  q.offset(crack);
  for (std::size_t i = 0; i < original.size(); ++i) EXPECT_EQ(c.vertices()[i], q.vertices()[i]);
  EXPECT_GT(c.kerfWidth(), p.kerfWidth());
}

TEST(IngotProfile, OffsetReusesStorageAndTranslateShifts) {
  IngotProfile p = defaultKerf();
  const Vec2* data = p.vertices().data();
  const std::vector<double> du(41, 1e-7);
  for (int i = 0; i < 10; ++i) p.offset(du);
  EXPECT_EQ(p.vertices().data(), data);
  const double w = p.kerfWidth();
  const Vec2 v5 = p.vertices()[5];
  p.translate(Vec2(1e-6, -4e-6));
  EXPECT_NEAR(p.kerfWidth(), w, kPosTol);
  EXPECT_NEAR((p.vertices()[5] - v5 - Vec2(1e-6, -4e-6)).norm(), 0.0, kPosTol);
}

TEST(IngotProfile, LeftFlankAngleStaysNearPi) {
  // A left flank tilted either way reads just below or above pi, never near -pi.
  const IngotProfile a({Vec2(0, 0), Vec2(1e-9, 1e-5)}, 0, -1);
  const IngotProfile b({Vec2(0, 0), Vec2(-1e-9, 1e-5)}, 0, -1);
  EXPECT_NEAR(a.angle(0), kPi, 1e-3);
  EXPECT_NEAR(b.angle(0), kPi, 1e-3);
}

// --- The paper's radial update (MODEL.md 2) ------------------------------------------

// Tolerances: kPosTol for positions (see above); unit directions and angles from a few
// operations on ~1e-4 m coordinates, 1e-12 / 1e-13 (1e4 ulp of round-off, far below any
// geometric error that would matter); cross products of 1e-6 m steps with unit rays, 1e-20.
TEST(IngotProfileRadial, DirectionsAreRadialOnTheFrontAndAlongXOnTheFlanks) {
  const IngotProfile p = defaultKerf();
  for (int i = 0; i <= 8; ++i) EXPECT_EQ(p.radialDirection(i), Vec2(-1.0, 0.0)) << i;
  for (int i = 33; i <= 41; ++i) EXPECT_EQ(p.radialDirection(i), Vec2(1.0, 0.0)) << i;
  for (int i = 9; i < 33; ++i) {
    const Vec2 r = (p.vertices()[i] - kCentre).normalized();
    EXPECT_NEAR(p.radialDirection(i).x(), r.x(), 1e-12) << i;  // positions ~1e-4, tol ~ 1e-16/1e-4
    EXPECT_NEAR(p.radialDirection(i).y(), r.y(), 1e-12) << i;
  }
}

TEST(IngotProfileRadial, UniformDepthGivesTheLargerSemicircleAndWiderFlanks) {
  IngotProfile p = defaultKerf();
  const double du = 2e-6;
  p.moveRadialFrom(std::vector<double>(41, du), kCentre);
  for (int i = 8; i <= 33; ++i)  // front vertices (with the junctions) on the circle R0 + du
    EXPECT_NEAR((p.vertices()[i] - kCentre).norm(), kR0 + du, kPosTol) << i;
  for (int i = 0; i <= 8; ++i) EXPECT_NEAR(p.vertices()[i].x(), kCentre.x() - kR0 - du, kPosTol);
  for (int i = 33; i <= 41; ++i) EXPECT_NEAR(p.vertices()[i].x(), kCentre.x() + kR0 + du, kPosTol);
  // Front chords widen by the ratio of the radii; the partitions keep their nominal angles.
  for (int k = 8; k <= 32; ++k) {
    EXPECT_NEAR(p.length(k), 2 * (kR0 + du) * std::sin(kPi / 50), kPosTol);
    EXPECT_NEAR(p.angle(k), IngotProfile::nominalFrontAngle(k - 8, 25), 1e-14);
  }
  EXPECT_NEAR(p.kerfWidth(), 2 * (kR0 + du), kPosTol);
}

TEST(IngotProfileRadial, OnePartitionAloneMovesItsVerticesByHalfItsDepthAndNoOneElse) {
  IngotProfile p = defaultKerf();
  const IngotProfile before = p;
  std::vector<double> du(41, 0.0);
  du[20] = 2e-6;
  p.moveRadialFrom(du, kCentre);
  for (int i = 0; i <= 41; ++i) {
    const double moved = (p.vertices()[i] - before.vertices()[i]).norm();
    const double expect = (i == 20 || i == 21) ? 1e-6 : 0.0;
    EXPECT_NEAR(moved, expect, kPosTol) << i;
  }
  // The partition itself keeps its direction (both ends moved out by the same radial
  // distance, symmetric about its mid-ray); so it does not tilt.
  EXPECT_NEAR(p.angle(20), before.angle(20), 1e-13);
}

TEST(IngotProfileRadial, RemovedAreaIsTheSumOfDepthsTimesLengthsForSmoothDepths) {
  // For depths that vary slowly along the profile the swept area is sum du_k l_k to first
  // order: the radial move conserves what the removal step asks for.
  IngotProfile p = defaultKerf();
  auto area = [](const IngotProfile& q) {
    const auto v = q.vertices();
    double a = 0.0;
    for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
      a += v[j].x() * v[i].y() - v[i].x() * v[j].y();
    return 0.5 * std::abs(a);
  };
  std::vector<double> du(41);
  double expected = 0.0;
  for (int k = 0; k < 41; ++k) {
    du[k] = 1e-7 * (1.0 + 0.5 * std::sin(0.1 * k));
    expected += du[k] * p.length(k);
  }
  const double a0 = area(p);
  p.moveRadialFrom(du, kCentre);
  // Second-order terms: du^2 / R0 per chord and the flanks' open bottom, ~1e-3 relative here.
  EXPECT_NEAR(area(p) - a0, expected, 2e-3 * expected);
}

TEST(IngotProfileRadial, RandomDepthsNeverFoldAndKeepVerticesOnTheirRays) {
  geom::Rng rng(7);
  IngotProfile p = defaultKerf();
  for (int step = 0; step < 200; ++step) {
    std::vector<double> du(41);
    for (double& d : du) d = rng.uniform(0.0, 2e-6);
    p.moveRadialFrom(du, kCentre);
  }
  for (int i = 9; i < 33; ++i) {  // still on the vertex's own ray
    const Vec2 r = (p.vertices()[i] - kCentre).normalized();
    EXPECT_NEAR(std::abs(cross(r, p.radialDirection(i))), 0.0, 1e-12) << i;
  }
  for (int k = 0; k < 41; ++k) EXPECT_GT(p.length(k), 0.0) << k;
  // Consecutive front vertices keep their angular order (the front runs clockwise, from
  // the angle pi down to 0, so each cross product stays negative).
  for (int k = 8; k < 33; ++k)
    EXPECT_LT(cross(p.vertices()[k] - kCentre, p.vertices()[k + 1] - kCentre), 0.0) << k;
}

TEST(IngotProfileRadial, SetVerticesKeepsTheDirections) {
  IngotProfile p = defaultKerf();
  IngotProfile q = defaultKerf();
  std::vector<double> du(41, 1e-6);
  p.moveRadialFrom(du, kCentre);
  q.setVertices(std::vector<Vec2>(p.vertices().begin(), p.vertices().end()));
  p.moveRadialFrom(du, kCentre);
  q.moveRadialFrom(du, kCentre);
  for (int i = 0; i <= 41; ++i) EXPECT_EQ(p.vertices()[i], q.vertices()[i]);
}

TEST(IngotProfileRadial, NominalAnglesAreTheInitialNormals) {
  const IngotProfile p = defaultKerf();
  for (int j = 0; j < 25; ++j)
    EXPECT_NEAR(IngotProfile::nominalFrontAngle(j, 25), p.angle(8 + j), 1e-14);
}

TEST(IngotProfileRadial, FromTheWireCentreKeepsTheLayoutAttachedToTheWire) {
  // A wire 30 um ahead: an interior front vertex moves along the ray from the wire, the
  // junctions and flanks along x.
  IngotProfile c = defaultKerf();
  const IngotProfile before = c;
  const Vec2 wire = kCentre + Vec2(0.0, 30e-6);
  c.moveRadialFrom(std::vector<double>(41, 1e-6), wire);
  for (int i = 9; i < 33; ++i) {
    const Vec2 d = c.vertices()[i] - before.vertices()[i];
    const Vec2 ray = (before.vertices()[i] - wire).normalized();
    EXPECT_NEAR(d.norm(), 1e-6, kPosTol) << i;
    EXPECT_NEAR(std::abs(cross(d, ray)), 0.0, 1e-20) << i;  // parallel to the ray
  }
  EXPECT_NEAR((c.vertices()[8] - before.vertices()[8]).x(), -1e-6, kPosTol);
  EXPECT_NEAR((c.vertices()[33] - before.vertices()[33]).x(), 1e-6, kPosTol);
}

// The profile's window (ingot.remesh = "window"): the mesh attached to the wire's centre.
TEST(IngotProfileWindow, TheInitialKerfIsItsOwnWindow) {
  // Front vertices on the rays at the layout's angles, flanks at the layout's heights: the
  // resampled semicircle is the semicircle (polar interpolation keeps a circle about the
  // centre; cos/sin round-off of 1e-16 x 1e-4 m), the flanks straight at -/+ R0.
  IngotProfile p = defaultKerf();
  const IngotProfile before = p;
  p.remeshWindow(kCentre, kR0);
  for (int i = 0; i <= 41; ++i) {
    EXPECT_NEAR(p.vertices()[i].x(), before.vertices()[i].x(), kPosTol) << i;
    EXPECT_NEAR(p.vertices()[i].y(), before.vertices()[i].y(), kPosTol) << i;
  }
}

// One step of a front cut `step` ahead of the wire with radius r about the new centre: every
// vertex inside that circle moves out to it (a material surface only recedes), then the frame
// shifts by -step (re-centred on the wire) and the profile is remeshed about the centre.
void cutAheadAndRemesh(IngotProfile& p, double r, double step) {
  std::vector<Vec2> v(p.vertices().begin(), p.vertices().end());
  const Vec2 ahead = kCentre + Vec2(0.0, step);
  for (Vec2& q : v) {
    const Vec2 d = q - ahead;
    if (d.norm() < r) q = ahead + r * d.normalized();
    q.y() -= step;
  }
  p.setVertices(v);
  p.remeshWindow(kCentre, kR0);
}

TEST(IngotProfileWindow, AFrontThatTranslatesWithTheWireKeepsItsShapeAndTheFlanksTheirs) {
  // The stationary state in the wire's frame: the front is cut with the same circle 1.3 um
  // ahead, step after step. The front comes back to the circle R0 about the centre (polar
  // interpolation keeps it exactly), the junctions at -/+ R0 level with the centre, the
  // flank vertices move back with the material and stay on x = -/+ R0 (no resampling
  // blurs them), a new one joining at the middle of the top flank partition whenever that
  // has stretched beyond kWindowSplit spacings (R0 / 8), the lowest leaving. No partition
  // grows beyond twice its length.
  IngotProfile p = defaultKerf();
  std::vector<double> l0(41);
  for (int k = 0; k < 41; ++k) l0[k] = p.length(k);
  const double step = 1.3e-6, spacing = kR0 / 8;
  // The junction, shifted by -step, lies sqrt(R0^2 + step^2) - R0 = 8.6 nm outside the circle,
  // and the polar interpolation towards the first front vertex keeps about nine tenths of
  // that each step: it settles about 80 nm outside, and the flank vertices inserted below it
  // and the rays next to it take that much. 0.2 um leaves room for it.
  const double tol = 0.2e-6;
  for (int s = 0; s < 40; ++s) {
    cutAheadAndRemesh(p, kR0, step);
    const auto v = p.vertices();
    for (int i = 8; i <= 33; ++i) EXPECT_NEAR((v[i] - kCentre).norm(), kR0, tol) << s << " " << i;
    EXPECT_NEAR(v[8].y(), kCentre.y(), 1e4 * kPosTol);
    EXPECT_NEAR(v[33].y(), kCentre.y(), 1e4 * kPosTol);
    for (int i = 0; i < 8; ++i) {
      EXPECT_NEAR(v[i].x(), kCentre.x() - kR0, tol) << s << " " << i;
      EXPECT_NEAR(v[41 - i].x(), kCentre.x() + kR0, tol) << s << " " << i;
    }
    // The window: the top flank vertex within kWindowSplit spacings of the junction, the
    // bottom one within a spacing of R0 behind the centre (seven partitions of 0.95-1 spacing
    // below a top one of 0.95-1.9).
    EXPECT_LE(kCentre.y() - v[7].y(), IngotProfile::kWindowSplit * spacing) << s;
    EXPECT_NEAR(v[0].y(), kCentre.y() - kR0, spacing) << s;
    for (int k = 0; k < 41; ++k) EXPECT_LE(p.length(k), 2.0 * l0[k] * (1 + 1e-9)) << s << " " << k;
    EXPECT_NEAR(p.kerfWidth(), 2.0 * kR0, 2 * tol) << s;
  }
}

TEST(IngotProfileWindow, AWiderKerfFurtherBehindThanTheWindowLeavesTheProfile) {
  // A kerf whose two lowest flank vertices on each side stand 5 um further out (an old,
  // wider cut): the wire feeds 1.3 um a step with a front that keeps the circle R0. Once the
  // wire is R0 + a spacing past them they have left, and the width is the slot's, 2 R0.
  IngotProfile p = defaultKerf();
  std::vector<Vec2> v(p.vertices().begin(), p.vertices().end());
  for (int i : {0, 1, 40, 41}) v[i].x() += (v[i].x() < kCentre.x() ? -5e-6 : 5e-6);
  p.setVertices(v);
  EXPECT_NEAR(p.kerfWidth(), 2.0 * kR0 + 10e-6, kPosTol);
  for (int s = 0; s < 10; ++s) cutAheadAndRemesh(p, kR0, 1.3e-6);
  // Still in the window (13 um of feed splits no flank partition yet).
  EXPECT_NEAR(p.kerfWidth(), 2.0 * kR0 + 10e-6, kPosTol);
  for (int s = 10; s < 100; ++s) cutAheadAndRemesh(p, kR0, 1.3e-6);  // 130 um of feed
  // Every flank partition is about one spacing long (the top one up to kWindowSplit).
  for (int k : {0, 1, 2, 3, 4, 5, 6, 34, 35, 36, 37, 38, 39, 40})
    EXPECT_NEAR(p.length(k), kR0 / 8, 0.1 * kR0 / 8) << k;
  // The junction's 80 nm outside the circle (previous test), on each side.
  EXPECT_NEAR(p.kerfWidth(), 2.0 * kR0, 0.4e-6);
}

TEST(IngotProfileWindow, ANarrowerSlotCutAheadNarrowsTheKerfOnceTheWireIsPastTheOldOne) {
  // The wire advances by steps of 4 um into material it cuts with a front of radius
  // R1 < R0 about its centre: after each step the front is the circle R1 about the new
  // centre, the rest of the old profile stays. Once the wire is more than R0 and a spacing
  // past the old kerf, the profile holds only the new slot: width 2 R1. No partition grows
  // beyond twice its length in the layout.
  const double r1 = kR0 - 12e-6, step = 4e-6;
  IngotProfile p = defaultKerf();
  std::vector<double> l0(41);
  for (int k = 0; k < 41; ++k) l0[k] = p.length(k);
  for (int s = 0; s < 60; ++s) {
    cutAheadAndRemesh(p, r1, step);
    for (int k = 0; k < 41; ++k) EXPECT_LE(p.length(k), 2.0 * l0[k]) << s << " " << k;
  }
  // The flanks hold the junction's trace, r1 from the centre line, give or take the
  // junction's offset from a translating front, (pi / 25) x 4 um / 2 = 0.25 um a side
  // (docs/MODEL.md 2, "The profile's window"), hence 0.6 um on the width.
  EXPECT_NEAR(p.kerfWidth(), 2.0 * r1, 0.6e-6);
}

}  // namespace
}  // namespace kerf::saw
