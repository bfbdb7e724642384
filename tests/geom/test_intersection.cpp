// intersect() and provablySeparated() against analytic overlaps, an independent Monte
// Carlo reference, symmetry, bounds, and a battery of degenerate contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "kerf/geom/grains.hpp"
#include "kerf/geom/intersection.hpp"

using namespace kerf;
using namespace kerf::geom;

namespace {

Pose makePose(const Vec3& p, const Quat& q = Quat::Identity()) {
  Pose pose;
  pose.position = p;
  pose.rotation = q;
  return pose;
}

Quat axisAngle(double angle, const Vec3& axis) {
  return Quat(Eigen::AngleAxisd(angle, axis.normalized()));
}

// Point membership by plane tests in the body frame: the slow, independent reference.
bool inside(const ConvexPolyhedron& body, const Pose& pose, const Vec3& xWorld) {
  const Vec3 x = pose.toBody(xWorld);
  for (const auto& f : body.faces())
    if (f.plane.signedDistance(x) > 0.0) return false;
  return true;
}

bool finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

// Invariants every result must satisfy, whatever the configuration.
void expectSane(const ContactGeometry& g, const ConvexPolyhedron& a, const ConvexPolyhedron& b) {
  ASSERT_TRUE(std::isfinite(g.volume));
  ASSERT_TRUE(std::isfinite(g.area));
  ASSERT_TRUE(std::isfinite(g.surface));
  ASSERT_TRUE(std::isfinite(g.depth));
  ASSERT_TRUE(finite(g.normal));
  ASSERT_TRUE(finite(g.centroid));
  EXPECT_GE(g.volume, 0.0);
  EXPECT_GE(g.area, 0.0);
  EXPECT_GE(g.surface, 0.0);
  EXPECT_GE(g.depth, 0.0);
  // The overlap is inside both bodies; 1e-9 covers round-off of the volume sums.
  EXPECT_LE(g.volume, std::min(a.volume(), b.volume()) * (1.0 + 1e-9));
  if (g.overlapping) {
    EXPECT_GT(g.volume, 0.0);
    EXPECT_NEAR(g.normal.norm(), 1.0, 1e-12);
  } else {
    EXPECT_EQ(g.volume, 0.0);
  }
}

// intersect(b, a) must run the very same arithmetic as intersect(a, b).
void expectSymmetric(const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b,
                     const Pose& pb) {
  const auto g1 = intersect(a, pa, b, pb);
  const auto g2 = intersect(b, pb, a, pa);
  EXPECT_EQ(g1.overlapping, g2.overlapping);
  EXPECT_EQ(g1.volume, g2.volume);
  if (g1.overlapping) {
    EXPECT_EQ(g1.centroid, g2.centroid);
    EXPECT_EQ(g1.area, g2.area);
    EXPECT_EQ(g1.surface, g2.surface);
    EXPECT_EQ(g1.depth, g2.depth);
    EXPECT_EQ(g1.normal, Vec3(-g2.normal));
  }
}

Grain randomGrain(Rng& rng, double d = 6.5e-6) {
  const auto cls = static_cast<ShapeClass>(rng.next() % 3);
  return makeGrain(cls, d, ShapeParams{}, rng);
}

}  // namespace

TEST(Intersection, OffsetCubesAnalytic) {
  const auto cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 d(rng.uniform(0.05, 1.9), rng.uniform(0.05, 1.9), rng.uniform(0.05, 1.9));
    const Quat q = trial == 0 ? Quat::Identity() : rng.rotation();
    const Mat3 R = q.toRotationMatrix();
    const Vec3 t(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    const Pose pa = makePose(t, q), pb = makePose(t + R * d, q);
    const auto g = intersect(cube, pa, cube, pb);
    ASSERT_TRUE(g.overlapping);
    // Overlap box [d_i - 1, 1] per axis: V = prod (2 - d_i), centroid t + R d/2.
    const Vec3 e = Vec3::Constant(2.0) - d;
    EXPECT_NEAR(g.volume, e.prod(), 1e-12);
    EXPECT_NEAR((g.centroid - (t + R * d / 2)).norm(), 0.0, 1e-12);
    // A's faces inside B are its +x, +y, +z faces: area vector (e_y e_z, e_x e_z, e_x e_y).
    const Vec3 s(e.y() * e.z(), e.x() * e.z(), e.x() * e.y());
    EXPECT_NEAR(g.area, s.norm(), 1e-12);
    EXPECT_NEAR((g.normal - R * s.normalized()).norm(), 0.0, 1e-12);
    expectSymmetric(cube, pa, cube, pb);
  }
}

TEST(Intersection, FirstTouchFindsWhereTwoCubesMeet) {
  // Unit cubes, one moved along a direction from overlap (s = 0) to apart (s = 3): their
  // faces meet at s = 1 / cos(angle to x) (the moving cube slides off along y and z, which
  // does not part them sooner: its x extent reaches the other's first). intersect()
  // treats distances below kOnPlaneRel (1e-12) of the bodies' size as touching, so the
  // bracket may stop short of the exact touch by about that: 1e-11 covers it.
  const auto cube = ConvexPolyhedron::box(Vec3(0.5, 0.5, 0.5));
  const Pose fixed = makePose(Vec3(2, -1, 0.5));
  for (const Vec3& d : {Vec3(1, 0, 0), Vec3(1, 0.2, -0.1)}) {
    const Vec3 dir = d.normalized();
    const auto [lo, hi] =
        firstTouch(cube, makePose(Vec3::Zero()), cube, fixed, fixed.position, dir, 0.0, 3.0, 60);
    const double touch = 1.0 / dir.x();
    EXPECT_LT(lo, hi);
    // 60 halvings of 3 reach the spacing of doubles near s = 1 (2.2e-16) before they end.
    EXPECT_LE(hi - lo, 4.0 * std::numeric_limits<double>::epsilon() * hi);
    EXPECT_NEAR(hi, touch, 1e-11);
    EXPECT_TRUE(intersect(cube, makePose(fixed.position + lo * dir), cube, fixed).overlapping);
    EXPECT_FALSE(intersect(cube, makePose(fixed.position + hi * dir), cube, fixed).overlapping);
  }
}

TEST(Intersection, SymmetricContactNormalIsTheAxis) {
  // Two equal cubes offset along their common x axis: the normal is that axis, exactly up
  // to round-off, with the coplanar side faces counted for neither body.
  const auto cube = ConvexPolyhedron::box(Vec3(0.5, 0.5, 0.5));
  Rng rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Quat q = rng.rotation();
    const Vec3 x = q * Vec3::UnitX();
    const double dx = rng.uniform(0.01, 0.99);
    const Pose pa = makePose(Vec3(1, 2, 3), q), pb = makePose(Vec3(1, 2, 3) + dx * x, q);
    const auto g = intersect(cube, pa, cube, pb);
    ASSERT_TRUE(g.overlapping);
    EXPECT_NEAR((g.normal - x).norm(), 0.0, 1e-12);
    EXPECT_NEAR(g.area, 1.0, 1e-12);  // the 1 x 1 cross-section
    EXPECT_NEAR(g.volume, 1.0 - dx, 1e-12);
  }
}

TEST(Intersection, CubeAndCubeRotated45AboutZ) {
  // The square [-1,1]^2 and the same square turned 45 deg overlap in a regular octagon of
  // inradius 1: area 8 tan(pi/8) = 8 (sqrt2 - 1). With a z offset dz the prism is 2 - dz
  // tall; B's bottom face inside A gives the area vector along +z.
  const auto cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  const double oct = 8.0 * (std::sqrt(2.0) - 1.0);
  for (double dz : {0.1, 0.5, 1.0, 1.7}) {
    const Pose pa = makePose(Vec3::Zero());
    const Pose pb = makePose(Vec3(0, 0, dz), axisAngle(std::numbers::pi / 4, Vec3::UnitZ()));
    const auto g = intersect(cube, pa, cube, pb);
    ASSERT_TRUE(g.overlapping);
    EXPECT_NEAR(g.volume, oct * (2.0 - dz), 1e-12);
    EXPECT_NEAR((g.centroid - Vec3(0, 0, dz / 2)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((g.normal - Vec3::UnitZ()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(g.area, oct, 1e-12);
    expectSymmetric(cube, pa, cube, pb);
  }
  // Same centre: top and bottom coplanar, side faces cancel by symmetry; the result is a
  // clear overlap with a finite unit normal.
  const auto g = intersect(cube, makePose(Vec3::Zero()), cube,
                           makePose(Vec3::Zero(), axisAngle(std::numbers::pi / 4, Vec3::UnitZ())));
  ASSERT_TRUE(g.overlapping);
  EXPECT_NEAR(g.volume, 2.0 * oct, 1e-12);
  EXPECT_NEAR(g.normal.norm(), 1.0, 1e-12);
}

TEST(Intersection, GrainAgainstHalfSpaceMatchesClipped) {
  // A box far larger than the grain acts as a half-space {n.x <= o}: the overlap is the
  // grain clipped by that plane, the area is the grain's cross-section, the normal -n.
  Rng rng(17);
  for (int trial = 0; trial < 40; ++trial) {
    const Grain gr = randomGrain(rng);
    const double r = gr.shape.circumradius();
    const double L = 100.0 * r;
    const auto slab = ConvexPolyhedron::box(Vec3::Constant(L));
    const Quat q = rng.rotation();
    const Vec3 n = q * Vec3::UnitX();
    const Pose grainPose =
        makePose(Vec3(rng.uniform(-r, r), rng.uniform(-r, r), 0.0), rng.rotation());
    const double o = n.dot(grainPose.position) + rng.uniform(-0.8, 0.8) * r;
    const Pose slabPose = makePose((o - L) * n, q);  // slab face +x on the plane n.x = o
    const auto worldGrain = gr.shape.transformed(grainPose);
    const auto ref = worldGrain.clipped({n, o});
    const auto g = intersect(gr.shape, grainPose, slab, slabPose);
    if (ref.empty()) {
      EXPECT_FALSE(g.overlapping);
      continue;
    }
    ASSERT_TRUE(g.overlapping);
    // Relative 1e-10: both are exact; the slab's coordinates are 100x the grain's.
    EXPECT_NEAR(g.volume, ref.volume(), 1e-10 * ref.volume());
    EXPECT_NEAR((g.centroid - ref.centroid()).norm(), 0.0, 1e-10 * r);
    if (ref.volume() < 0.999999 * gr.shape.volume()) {
      // The cap face of the clipped grain lies on the plane: its area is A_c.
      double capArea = 0.0;
      for (const auto& f : ref.faces())
        if (f.plane.normal.dot(n) > 1.0 - 1e-12) {
          Vec3 s = Vec3::Zero();
          for (std::size_t k = 0; k < f.loop.size(); ++k)
            s += ref.vertices()[f.loop[k]].cross(ref.vertices()[f.loop[(k + 1) % f.loop.size()]]);
          capArea += 0.5 * s.norm();
        }
      EXPECT_NEAR(g.area, capArea, 1e-9 * capArea);
      EXPECT_NEAR((g.normal + n).norm(), 0.0, 1e-9);
    }
    expectSymmetric(gr.shape, grainPose, slab, slabPose);
  }
}

TEST(Intersection, RandomGrainPairsAgainstMonteCarlo) {
  // Independent reference: N uniform points in the overlap of the two bounding boxes,
  // membership by plane tests. The hit fraction p has the binomial standard error
  // sqrt(p(1-p)/N); 5 sigma makes a false alarm over 30 pairs ~1e-5 unlikely.
  Rng rng(2024);
  Rng mc(99);
  const int N = 200000;
  int checked = 0;
  for (int pair = 0; pair < 30; ++pair) {
    const Grain a = randomGrain(rng), b = randomGrain(rng);
    const double rs = a.shape.circumradius() + b.shape.circumradius();
    const Pose pa = makePose(Vec3::Zero(), rng.rotation());
    const Pose pb = makePose(rng.unitVector() * rng.uniform(0.2, 0.8) * rs, rng.rotation());
    const auto g = intersect(a.shape, pa, b.shape, pb);
    expectSane(g, a.shape, b.shape);
    const auto wa = a.shape.transformed(pa), wb = b.shape.transformed(pb);
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const auto& v : wa.vertices()) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    Vec3 lo2 = Vec3::Constant(1e300), hi2 = Vec3::Constant(-1e300);
    for (const auto& v : wb.vertices()) {
      lo2 = lo2.cwiseMin(v);
      hi2 = hi2.cwiseMax(v);
    }
    lo = lo.cwiseMax(lo2);
    hi = hi.cwiseMin(hi2);
    if ((hi - lo).minCoeff() <= 0.0) {
      EXPECT_FALSE(g.overlapping);
      continue;
    }
    const double boxV = (hi - lo).prod();
    int hits = 0;
    Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
    for (int s = 0; s < N; ++s) {
      const Vec3 x(mc.uniform(lo.x(), hi.x()), mc.uniform(lo.y(), hi.y()),
                   mc.uniform(lo.z(), hi.z()));
      if (inside(a.shape, pa, x) && inside(b.shape, pb, x)) {
        ++hits;
        sum += x;
        sum2 += x.cwiseProduct(x);
      }
    }
    const double p = static_cast<double>(hits) / N;
    const double sigmaV = boxV * std::sqrt(std::max(p * (1 - p), 1.0 / N) / N);
    EXPECT_NEAR(g.volume, p * boxV, 5.0 * sigmaV) << "pair " << pair;
    if (hits > 1000) {
      ASSERT_TRUE(g.overlapping);
      // Centroid: standard error of the mean of the hit points, per axis.
      const Vec3 mean = sum / hits;
      const Vec3 var = sum2 / hits - mean.cwiseProduct(mean);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(g.centroid[k], mean[k], 5.0 * std::sqrt(var[k] / hits) + 1e-15)
            << "pair " << pair << " axis " << k;
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);  // the poses were chosen to overlap substantially
}

TEST(Intersection, RandomGrainPairsAgainstHalfSpaceRoute) {
  // A second, exact reference through a different code path: A placed in the world and
  // cut by each of B's world planes with ConvexPolyhedron::clipped. Faces of the result
  // that lie on one of A's planes came from A's surface; half the difference of the
  // vector areas of A's and B's faces is the expected area vector (MODEL.md 1).
  Rng rng(555);
  int checked = 0;
  for (int pair = 0; pair < 300; ++pair) {
    const Grain a = randomGrain(rng), b = randomGrain(rng);
    const double rs = a.shape.circumradius() + b.shape.circumradius();
    const Pose pa = makePose(Vec3(rng.uniform(-1e-5, 1e-5), 0, 0), rng.rotation());
    const Pose pb =
        makePose(pa.position + rng.unitVector() * rng.uniform(0.1, 0.9) * rs, rng.rotation());
    const auto g = intersect(a.shape, pa, b.shape, pb);
    expectSane(g, a.shape, b.shape);
    const auto wa = a.shape.transformed(pa), wb = b.shape.transformed(pb);
    ConvexPolyhedron ref = wa;
    for (const auto& f : wb.faces()) ref = ref.clipped(f.plane);
    // clipped() drops slivers below its 1e-9 construction tolerance.
    if (ref.empty() || ref.volume() < 1e-6 * a.shape.volume()) {
      EXPECT_LT(g.volume, 1e-6 * a.shape.volume());
      continue;
    }
    ASSERT_TRUE(g.overlapping);
    // Both exact; 1e-9 relative allows for the construction tolerance of clipped().
    EXPECT_NEAR(g.volume, ref.volume(), 1e-9 * a.shape.volume());
    EXPECT_NEAR((g.centroid - ref.centroid()).norm(), 0.0, 1e-9 * rs);
    auto onPlaneOf = [](const Plane& p, const ConvexPolyhedron& body) {
      for (const auto& f : body.faces())
        if (f.plane.normal.dot(p.normal) > 1.0 - 1e-12 &&
            std::abs(f.plane.offset - p.offset) < 1e-15)
          return true;
      return false;
    };
    Vec3 sA = Vec3::Zero(), sB = Vec3::Zero();
    for (const auto& f : ref.faces()) {
      Vec3 s = Vec3::Zero();
      for (std::size_t k = 0; k < f.loop.size(); ++k)
        s += 0.5 * ref.vertices()[f.loop[k]].cross(ref.vertices()[f.loop[(k + 1) % f.loop.size()]]);
      const bool fromA = onPlaneOf(f.plane, wa), fromB = onPlaneOf(f.plane, wb);
      if (fromA && !fromB) sA += s;
      if (fromB && !fromA) sB += s;
    }
    const Vec3 area = 0.5 * (sA - sB);
    EXPECT_NEAR(g.area, area.norm(), 1e-8 * rs * rs);
    if (area.norm() > 1e-3 * rs * rs) {
      EXPECT_NEAR((g.normal - area.normalized()).norm(), 0.0, 1e-8);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(Intersection, SymmetryAndBoundsOverRandomPoses) {
  Rng rng(8);
  std::vector<Grain> grains;
  for (int k = 0; k < 20; ++k) grains.push_back(randomGrain(rng, rng.uniform(2e-6, 14e-6)));
  int overlaps = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const auto& a = grains[rng.next() % grains.size()];
    // Every 4th pair uses the same shape twice: the tie-break path.
    const auto& b = trial % 4 == 0 ? a : grains[rng.next() % grains.size()];
    const double rs = a.shape.circumradius() + b.shape.circumradius();
    const Pose pa = makePose(Vec3(rng.uniform(-1e-5, 1e-5), 0, 0), rng.rotation());
    const Pose pb =
        makePose(pa.position + rng.unitVector() * rng.uniform(0, 1.0) * rs, rng.rotation());
    const auto g = intersect(a.shape, pa, b.shape, pb);
    expectSane(g, a.shape, b.shape);
    expectSymmetric(a.shape, pa, b.shape, pb);
    overlaps += g.overlapping;
  }
  EXPECT_GT(overlaps, 1000);
}

TEST(Intersection, Containment) {
  const auto big = ConvexPolyhedron::box(Vec3(2, 2, 2));
  Rng rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    const Grain small = randomGrain(rng, 1.0);  // d = 1: circumradius < 1
    const Pose ps =
        makePose(Vec3(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0), rng.rotation());
    const Pose pbig = makePose(Vec3::Zero(), trial % 2 ? rng.rotation() : Quat::Identity());
    for (int order = 0; order < 2; ++order) {
      const auto g =
          order ? intersect(small.shape, ps, big, pbig) : intersect(big, pbig, small.shape, ps);
      ASSERT_TRUE(g.overlapping);
      EXPECT_NEAR(g.volume, small.shape.volume(), 1e-12 * small.shape.volume());
      EXPECT_NEAR((g.centroid - ps.toWorld(small.shape.centroid())).norm(), 0.0, 1e-12);
      EXPECT_NEAR(g.normal.norm(), 1.0, 1e-12);
      // The overlap is one whole closed surface: no net area vector.
      EXPECT_LT(g.area, 1e-9);
      expectSane(g, big, small.shape);
    }
  }
  // Identical bodies in identical poses: the overlap is the body.
  const Grain gr = randomGrain(rng);
  const Pose p = makePose(Vec3(1e-6, 0, 0), rng.rotation());
  const auto g = intersect(gr.shape, p, gr.shape, p);
  ASSERT_TRUE(g.overlapping);
  EXPECT_NEAR(g.volume, gr.shape.volume(), 1e-12 * gr.shape.volume());
  EXPECT_NEAR(g.normal.norm(), 1.0, 1e-12);
}

TEST(Intersection, TouchingAndDegenerateContacts) {
  const auto cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  const double s2 = std::sqrt(2.0);
  Rng rng(12);
  // Touching without overlap must not report a positive-volume overlap beyond round-off.
  auto expectTouch = [&](const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b,
                         const Pose& pb) {
    const auto g = intersect(a, pa, b, pb);
    expectSane(g, a, b);
    EXPECT_LT(g.volume, 1e-12 * std::min(a.volume(), b.volume()));
    expectSymmetric(a, pa, b, pb);
  };
  for (int trial = 0; trial < 200; ++trial) {
    const Quat q = trial == 0 ? Quat::Identity() : rng.rotation();
    const Mat3 R = q.toRotationMatrix();
    const Vec3 t(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
    const Pose pa = makePose(t, q);
    // Face on face, fully and partly shared; face on face shifted to share one edge only.
    expectTouch(cube, pa, cube, makePose(t + R * Vec3(2, 0, 0), q));
    expectTouch(cube, pa, cube, makePose(t + R * Vec3(2, 1, 0.5), q));
    expectTouch(cube, pa, cube, makePose(t + R * Vec3(2, 2, 0), q));
    expectTouch(cube, pa, cube, makePose(t + R * Vec3(2, 2, 2), q));  // corner on corner
    // Edge on face: B turned 45 deg about y touches A's +x face along a line.
    const Quat qy = q * axisAngle(std::numbers::pi / 4, Vec3::UnitY());
    expectTouch(cube, pa, cube, makePose(t + R * Vec3(1 + s2, 0.3, 0), qy));
    // Vertex on face: B turned so its body diagonal is along x.
    const Quat qd = q * Quat::FromTwoVectors(Vec3(1, 1, 1).normalized(), -Vec3::UnitX());
    expectTouch(cube, pa, cube, makePose(t + R * Vec3(1 + std::sqrt(3.0), 0.2, -0.4), qd));
    // Edge on edge: A's edge along z (A turned 45 about z), B's along y (turned about y).
    const Pose pa45 = makePose(t, q * axisAngle(std::numbers::pi / 4, Vec3::UnitZ()));
    expectTouch(cube, pa45, cube, makePose(t + R * Vec3(2 * s2, 0, 0), qy));
    // ... and the same a hair deeper / shallower: tiny overlaps stay sane and symmetric.
    // Edge-edge penetration delta: cross-section 4 u (delta - u) at depth u, V = 2/3 delta^3.
    // Face-face penetration delta: a slab 1.7 x 1.9 x delta. Below the on-plane tolerance
    // (1e-12 of the size) a penetration counts as touching: V = 0.
    for (double delta : {-1e-9, -1e-12, 1e-13, 1e-6}) {
      const Pose pb = makePose(t + R * Vec3(2 * s2 - delta, 0, 0), qy);
      const auto g = intersect(cube, pa45, cube, pb);
      expectSane(g, cube, cube);
      expectSymmetric(cube, pa45, cube, pb);
      const Pose pf = makePose(t + R * Vec3(2 - delta, 0.3, 0.1), q);
      const auto gf = intersect(cube, pa, cube, pf);
      expectSane(gf, cube, cube);
      expectSymmetric(cube, pa, cube, pf);
      if (delta <= 1e-13) {
        EXPECT_LT(g.volume, 1e-30);
        EXPECT_LT(gf.volume, 1e-12);
      } else {
        // Coordinates ~3 against a 1e-6 overlap: round-off ~1e-16 * (3/1e-6)^2 relative.
        EXPECT_NEAR(g.volume, 2.0 / 3.0 * delta * delta * delta, 1e-4 * g.volume);
        EXPECT_NEAR(gf.volume, 1.7 * 1.9 * delta, 1e-8 * gf.volume);
        // A's faces inside B: +x (1.7 x 1.9), +y (1.9 x delta), +z (1.7 x delta).
        const Vec3 sA(1.7 * 1.9, 1.9 * delta, 1.7 * delta);
        EXPECT_NEAR((gf.normal - R * sA.normalized()).norm(), 0.0, 1e-9);
        EXPECT_NEAR(gf.area, sA.norm(), 1e-8);
      }
    }
  }
}

TEST(Intersection, ThousandsOfRandomDegeneratePairs) {
  // Grain pairs put face-to-face (coplanar faces), vertex-to-face and at the edge of
  // contact found by bisection, then nudged by round-off-sized amounts.
  Rng rng(31);
  std::vector<Grain> grains;
  for (int k = 0; k < 12; ++k) grains.push_back(randomGrain(rng));
  int cases = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const auto& a = grains[rng.next() % grains.size()].shape;
    const auto& b = grains[rng.next() % grains.size()].shape;
    const double size = a.circumradius();
    const Pose pa = makePose(Vec3(rng.uniform(-size, size), 0, 0), rng.rotation());
    // Face-to-face: B's face g antiparallel to A's face f, touching the plane.
    const auto& f = a.faces()[rng.next() % a.faces().size()];
    const auto& gFace = b.faces()[rng.next() % b.faces().size()];
    const Vec3 nA = pa.rotation * f.plane.normal;
    const Quat qb = Quat::FromTwoVectors(gFace.plane.normal, -nA.normalized());
    const Quat spin = axisAngle(rng.uniform(0, 6.28), nA);
    const Quat qB = (spin * qb).normalized();
    // B's face plane offset in world: place it on A's face plane, at A's face centroid.
    Vec3 fc = Vec3::Zero();
    for (int i : f.loop) fc += a.vertices()[i];
    fc = pa.toWorld(fc / static_cast<double>(f.loop.size()));
    Vec3 gc = Vec3::Zero();
    for (int i : gFace.loop) gc += b.vertices()[i];
    gc /= static_cast<double>(gFace.loop.size());
    for (double delta : {0.0, 1e-15, 1e-12, 1e-9, -1e-12, 1e-3}) {
      const Pose pb = makePose(fc - qB * gc - delta * size * nA, qB);
      const auto g = intersect(a, pa, b, pb);
      expectSane(g, a, b);
      expectSymmetric(a, pa, b, pb);
      if (delta <= 0.0) {
        EXPECT_LT(g.volume, 1e-9 * a.volume());
      }
      ++cases;
    }
    // Vertex of B on A's face (B's vertex v at A's face centroid, B outside).
    const Vec3& v = b.vertices()[rng.next() % b.vertices().size()];
    const Quat qv = rng.rotation();
    for (double delta : {0.0, 1e-12, -1e-12, 1e-6}) {
      const Pose pb = makePose(fc - qv * v - delta * size * nA, qv);
      const auto g = intersect(a, pa, b, pb);
      expectSane(g, a, b);
      expectSymmetric(a, pa, b, pb);
      ++cases;
    }
    // Bisection on the centre distance along a random direction: the first touch.
    const Vec3 dir = rng.unitVector();
    const Quat qr = rng.rotation();
    const auto [lo, hi] = firstTouch(b, makePose(pa.position, qr), a, pa, pa.position, dir, 0.0,
                                     a.circumradius() + b.circumradius(), 60);
    for (double s : {lo, hi, 0.5 * (lo + hi)}) {
      const Pose pb = makePose(pa.position + s * dir, qr);
      const auto g = intersect(a, pa, b, pb);
      expectSane(g, a, b);
      expectSymmetric(a, pa, b, pb);
      ++cases;
    }
  }
  EXPECT_GE(cases, 5000);
}

TEST(Intersection, ManyFacedBodiesUseTheLargeWorkspace) {
  // Two 300-sided prisms (302 faces, more than the 128-polygon stack buffers) crossing at
  // right angles: a Steinmetz solid, V = 16/3 r^3 for two cylinders of radius r. The
  // polygonal prisms lie between the cylinders of radius r cos(pi/n) (inscribed) and r.
  const int n = 300;
  const double r = 1.0;
  const auto prism = ConvexPolyhedron::prism(n, r, 3.0);
  ASSERT_EQ(prism.faces().size(), 302u);
  const Pose pa = makePose(Vec3::Zero());
  const Pose pb = makePose(Vec3::Zero(), axisAngle(std::numbers::pi / 2, Vec3::UnitX()));
  const auto g = intersect(prism, pa, prism, pb);
  ASSERT_TRUE(g.overlapping);
  const double inner = 16.0 / 3.0 * std::pow(r * std::cos(std::numbers::pi / n), 3);
  EXPECT_GT(g.volume, inner);
  EXPECT_LT(g.volume, 16.0 / 3.0 * r * r * r);
  EXPECT_NEAR(g.centroid.norm(), 0.0, 1e-12);
  expectSymmetric(prism, pa, prism, pb);
}

TEST(Separation, NeverClaimsSeparatedWhenOverlapping) {
  Rng rng(77);
  std::vector<Grain> grains;
  for (int k = 0; k < 16; ++k) grains.push_back(randomGrain(rng));
  int overlapping = 0, disjoint = 0, proven = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const auto& a = grains[rng.next() % grains.size()].shape;
    const auto& b = grains[rng.next() % grains.size()].shape;
    const double rs = a.circumradius() + b.circumradius();
    const Pose pa = makePose(Vec3(0, 1e-5, 0), rng.rotation());
    const Pose pb =
        makePose(pa.position + rng.unitVector() * rng.uniform(0.3, 1.05) * rs, rng.rotation());
    SeparationCache cache;
    const bool sep = provablySeparated(a, pa, b, pb, cache);
    const auto g = intersect(a, pa, b, pb);
    if (g.overlapping) {
      ++overlapping;
      EXPECT_FALSE(sep) << "trial " << trial << " volume " << g.volume;
    } else {
      ++disjoint;
      proven += sep;
    }
    if (sep) {
      // Asking again (now with the stored axis) gives the same answer.
      EXPECT_TRUE(provablySeparated(a, pa, b, pb, cache));
    }
  }
  EXPECT_GT(overlapping, 2000);
  // Face normals and the centre line miss only edge-edge separations: most disjoint pairs
  // must be proven separated, or the test would pass with a function that always says no.
  EXPECT_GT(proven, 0.8 * disjoint);
}

TEST(Separation, CachedAxisSurvivesSmallMotion) {
  const auto cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  SeparationCache cache;
  const Pose pa = makePose(Vec3::Zero());
  // Separated along x, but bounding spheres overlap (distance 2.2 < 2 sqrt3).
  EXPECT_TRUE(provablySeparated(cube, pa, cube, makePose(Vec3(2.2, 0.5, 0)), cache));
  ASSERT_TRUE(cache.valid);
  const Vec3 axis = cache.axisWorld;
  EXPECT_TRUE(provablySeparated(cube, pa, cube, makePose(Vec3(2.15, 0.6, 0.1)), cache));
  EXPECT_EQ(cache.axisWorld, axis);
  // Overlapping: not separated, and the stale axis is dropped.
  EXPECT_FALSE(provablySeparated(cube, pa, cube, makePose(Vec3(1.9, 0.6, 0.1)), cache));
  EXPECT_FALSE(cache.valid);
}

// The gap provablySeparated() reports is what World's skip relies on: any rigid motion of
// the two bodies whose vertices move by less than it together (here a translation of B by
// up to 0.99 of it and a turn of A whose chord at its circumradius adds the rest) must leave
// them proved separated by the test with the same cache, and never overlapping.
TEST(Separation, MotionWithinTheReportedGapStaysSeparated) {
  Rng rng(91);
  std::vector<Grain> grains;
  for (int k = 0; k < 12; ++k) grains.push_back(randomGrain(rng));
  int proven = 0, positive = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    const auto& a = grains[rng.next() % grains.size()].shape;
    const auto& b = grains[rng.next() % grains.size()].shape;
    const double rs = a.circumradius() + b.circumradius();
    const Pose pa = makePose(Vec3(0, 1e-5, 0), rng.rotation());
    const Pose pb =
        makePose(pa.position + rng.unitVector() * rng.uniform(0.5, 1.2) * rs, rng.rotation());
    SeparationCache cache;
    if (!provablySeparated(a, pa, b, pb, cache)) continue;
    ++proven;
    ASSERT_GE(cache.gap, 0.0);
    if (cache.gap <= 0.0) continue;
    ++positive;
    const double share = rng.uniform(0.0, 0.99);
    const double rest = 0.99 - share;
    // The turn of A by angle phi moves a vertex at most 2 sin(phi/2) r <= rest * gap.
    const double phi = 2.0 * std::asin(std::min(1.0, rest * cache.gap / (2.0 * a.circumradius())));
    const Quat turn(Eigen::AngleAxisd(phi, rng.unitVector()));
    const Pose pa2 = makePose(pa.position, (turn * pa.rotation).normalized());
    const Pose pb2 = makePose(pb.position + rng.unitVector() * share * cache.gap, pb.rotation);
    SeparationCache again = cache;
    EXPECT_TRUE(provablySeparated(a, pa2, b, pb2, again)) << "trial " << trial;
    EXPECT_FALSE(intersect(a, pa2, b, pb2).overlapping) << "trial " << trial;
  }
  // The spheres prove only the far pairs; most of these come from an axis.
  EXPECT_GT(proven, 1500);
  EXPECT_GT(positive, proven * 9 / 10);
}

TEST(AxialSides, BuiltForManySidedPrismsOnly) {
  const double r = 70e-6;
  const auto wire = ConvexPolyhedron::prism(64, r, 0.5e-3);
  const AxialSides* ax = wire.axialSides();
  ASSERT_NE(ax, nullptr);
  ASSERT_EQ(ax->face.size(), 64u);
  EXPECT_EQ(ax->otherFaces.size(), 2u);  // the caps
  // The inradius of the regular 64-gon; 1e-15 relative: the offsets' round-off.
  EXPECT_NEAR(ax->minOffset, r * std::cos(std::numbers::pi / 64), 1e-15 * r);
  for (std::size_t k = 1; k < ax->face.size(); ++k)  // sorted by angle
    EXPECT_LT(std::atan2(ax->ny[k - 1], ax->nx[k - 1]), std::atan2(ax->ny[k], ax->nx[k]));
  // Every direction's bucket starts at a side within one side spacing of it: the side is
  // within half a spacing of the bucket's middle, and a bucket is narrower than the other
  // half (4/256 of pseudo-angle, under 0.04 rad, against a spacing of 0.098).
  std::vector<int> seen(AxialSides::kBuckets, 0);
  for (int k = 0; k < 100000; ++k) {
    const double phi = 2.0 * std::numbers::pi * (k + 0.5) / 100000;
    const int b = AxialSides::bucketOf(std::cos(phi), std::sin(phi));
    ASSERT_GE(b, 0);
    ASSERT_LT(b, AxialSides::kBuckets);
    seen[b] = 1;
    const int side = ax->bucketSide[b];
    EXPECT_GT(ax->nx[side] * std::cos(phi) + ax->ny[side] * std::sin(phi),
              std::cos(2.0 * std::numbers::pi / 64));
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), AxialSides::kBuckets);  // all reached
  EXPECT_EQ(ConvexPolyhedron::prism(15, r, 1e-4).axialSides(), nullptr);     // few sides
  EXPECT_EQ(ConvexPolyhedron::box(Vec3(1, 2, 3)).axialSides(), nullptr);
  Rng rng(4);
  EXPECT_EQ(randomGrain(rng).shape.axialSides(), nullptr);
  // A prism tilted off z has no face along z: no index.
  EXPECT_EQ(wire.transformed(makePose(Vec3::Zero(), axisAngle(0.1, Vec3::UnitX()))).axialSides(),
            nullptr);
}

// Every field of two intersections, bit for bit (a fast path against the general one).
static void expectSameBits(const ContactGeometry& g, const ContactGeometry& h) {
  ASSERT_EQ(g.overlapping, h.overlapping);
  ASSERT_EQ(g.volume, h.volume);
  ASSERT_EQ(g.centroid, h.centroid);
  ASSERT_EQ(g.normal, h.normal);
  ASSERT_EQ(g.area, h.area);
  ASSERT_EQ(g.surface, h.surface);
  ASSERT_EQ(g.depth, h.depth);
}

// The wire's screen visits only the sides facing the grain; the result must be the very
// bits of the screen over every face, for grains around the whole wire: apart, touching,
// shallow and deep, centred on sides and on edges, and for a wire moved and turned about
// its axis.
TEST(AxialSides, ScreenGivesTheBitsOfTheFullScreen) {
  const double rw = 70e-6;
  const auto wire = ConvexPolyhedron::prism(64, rw, 0.5e-3);
  auto plain = wire;
  plain.dropAxialSides();
  ASSERT_EQ(plain.axialSides(), nullptr);
  Rng rng(11);
  std::vector<Grain> grains;
  for (int i = 0; i < 16; ++i) grains.push_back(randomGrain(rng));
  int overlapping = 0, apart = 0;
  for (int it = 0; it < 20000; ++it) {
    const auto& grain = grains[it % grains.size()];
    const double rg = grain.shape.circumradius();
    // Angles: random, or exactly on a side's middle or a vertex (ties between sides).
    const int mode = it % 4;
    const double phi = mode == 0   ? 2.0 * std::numbers::pi * (it % 64) / 64.0
                       : mode == 1 ? 2.0 * std::numbers::pi * ((it % 64) + 0.5) / 64.0
                                   : rng.uniform(0.0, 2.0 * std::numbers::pi);
    const double rho = rng.uniform(rw - 1.2 * rg, rw + 1.6 * rg);
    const Vec3 c(rho * std::cos(phi), rho * std::sin(phi), rng.uniform(-0.4e-3, 0.4e-3));
    Pose pw = makePose(Vec3::Zero());
    if (it % 3 == 0)
      pw = makePose(Vec3(1e-5, -2e-5, 3e-4), axisAngle(rng.uniform(0.0, 6.3), Vec3::UnitZ()));
    const Pose pg = makePose(pw.toWorld(c), axisAngle(rng.uniform(0.0, 6.3), rng.unitVector()));
    const auto g = intersect(grain.shape, pg, wire, pw);
    const auto h = intersect(grain.shape, pg, plain, pw);
    expectSameBits(g, h);
    expectSameBits(intersect(wire, pw, grain.shape, pg), intersect(plain, pw, grain.shape, pg));
    (g.overlapping ? overlapping : apart)++;
  }
  // Both outcomes well represented (the radii drawn straddle the surface).
  EXPECT_GT(overlapping, 4000);
  EXPECT_GT(apart, 4000);
}

// The first cut of a vertex tip (one vertex of the clipped body inside the plane, none on
// it) is written straight from the vertex's loop turns; it must give the very bits of the
// general Sutherland-Hodgman pass. Grains against grains, an ingot element and the wire,
// pressed in along random directions by a little (mostly one vertex through one face) up
// to a lot (several vertices, several planes), in both argument orders.
TEST(VertexTip, FirstCutGivesTheBitsOfTheGeneralClip) {
  Rng rng(23);
  std::vector<Grain> grains;
  for (int i = 0; i < 24; ++i) grains.push_back(randomGrain(rng, rng.uniform(2e-6, 14e-6)));
  std::vector<ConvexPolyhedron> plainGrains;
  for (const auto& g : grains) {
    ASSERT_TRUE(g.shape.vertexTurnsValid());
    plainGrains.push_back(g.shape);
    plainGrains.back().dropVertexTurns();
  }
  const std::vector<Vec2> quad = {{0, 0}, {15e-6, 0}, {15.5e-6, 10e-6}, {-0.5e-6, 10e-6}};
  const auto brick = ConvexPolyhedron::extrudedPolygon(quad, -0.5e-3, 0.5e-3);
  const auto wire = ConvexPolyhedron::prism(64, 70e-6, 0.5e-3);
  int overlapping = 0, oneVertexIn = 0;
  for (int it = 0; it < 12000; ++it) {
    const int k = static_cast<int>(rng.next() % grains.size());
    const ConvexPolyhedron& grain = grains[k].shape;
    const ConvexPolyhedron& plain = plainGrains[k];
    // The other body: another grain (then the smaller of the two is clipped, which may be
    // either), the brick or the wire (the grain is clipped).
    const int kind = it % 3;
    const int k2 = static_cast<int>(rng.next() % grains.size());
    const ConvexPolyhedron& other = kind == 0 ? grains[k2].shape : (kind == 1 ? brick : wire);
    const ConvexPolyhedron& otherPlain = kind == 0 ? plainGrains[k2] : other;
    const Pose po = kind == 0 ? makePose(Vec3(1e-6, -2e-6, 3e-6), rng.rotation()) : Pose{};
    Vec3 target = po.position;
    Vec3 dir = rng.unitVector();
    if (kind == 1) {  // into the brick's inner face y = 0 from below
      target = Vec3(rng.uniform(0.0, 15e-6), 0.0, rng.uniform(-4e-4, 4e-4));
      dir = Vec3(rng.uniform(-0.3, 0.3), -1.0, rng.uniform(-0.3, 0.3)).normalized();
    } else if (kind == 2) {  // onto the wire from outside, radially
      const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
      dir = Vec3(std::cos(phi), std::sin(phi), 0.0);
      target = Vec3(0, 0, rng.uniform(-4e-4, 4e-4));
    }
    Pose pg = makePose(Vec3::Zero(), rng.rotation());
    // The first touch along dir by bisection, then pressed in by 1e-5 to 0.3 of the size.
    const double reach = grain.circumradius() + other.circumradius() + 1e-3 * (kind == 1);
    double lo = 0.0, hi = kind == 2 ? 70e-6 + grain.circumradius() : reach;
    if (kind == 1) {
      lo = -grain.circumradius();
      hi = grain.circumradius();
    }
    hi = firstTouch(grain, pg, other, po, target, dir, lo, hi, 60).hi;
    const double press = std::pow(10.0, rng.uniform(-5.0, std::log10(0.3))) * grains[k].dEq;
    pg.position = target + (hi - press) * dir;
    const auto g = intersect(grain, pg, other, po);
    expectSameBits(g, intersect(plain, pg, otherPlain, po));
    expectSameBits(intersect(other, po, grain, pg), intersect(otherPlain, po, plain, pg));
    if (!g.overlapping) continue;
    ++overlapping;
    // How many vertices of the clipped body (the smaller) lie inside the other.
    const bool grainClipped = kind != 0 || grain.circumradius() <= other.circumradius();
    const ConvexPolyhedron& clipped = grainClipped ? grain : other;
    const ConvexPolyhedron& host = grainClipped ? other : grain;
    const Pose& pc = grainClipped ? pg : po;
    const Pose& ph = grainClipped ? po : pg;
    int in = 0;
    for (const Vec3& v : clipped.vertices()) in += inside(host, ph, pc.toWorld(v)) ? 1 : 0;
    oneVertexIn += in == 1 ? 1 : 0;
  }
  // The presses straddle the tip case: many single-vertex tips, and many deeper overlaps
  // (seed 23: all 12 000 overlap, 6 872 with one vertex inside).
  EXPECT_GT(overlapping, 10000);
  EXPECT_GT(oneVertexIn, 3000);
  EXPECT_LT(oneVertexIn, overlapping - 2000);
}
