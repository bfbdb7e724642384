// carryFrom() / carryTo(): a touching pair's overlap carried from the relative motion
// against the exact kernel, for random grain pairs pressed into contact.
#include <gtest/gtest.h>

#include <cmath>

#include "kerf/geom/grains.hpp"
#include "kerf/geom/intersection.hpp"

using namespace kerf;
using namespace kerf::geom;

namespace {

struct PressedPair {
  Grain a, b;
  Pose poseA, poseB;
  ContactGeometry g;
};

// Two F400-sized grains in random orientations, B brought along a random line to its first
// touch of A and pressed in by `press` times its circumradius.
PressedPair pressedPair(Rng& rng, double press) {
  PressedPair p;
  p.a = makeGrain(static_cast<ShapeClass>(rng.next() % 3), 6.5e-6, ShapeParams{}, rng);
  p.b = makeGrain(static_cast<ShapeClass>(rng.next() % 3), 6.5e-6, ShapeParams{}, rng);
  p.poseA.rotation = rng.rotation();
  p.poseB.rotation = rng.rotation();
  const Vec3 dir = rng.unitVector();
  const double reach = p.a.shape.circumradius() + p.b.shape.circumradius();
  const TouchBracket t =
      firstTouch(p.b.shape, p.poseB, p.a.shape, p.poseA, Vec3::Zero(), dir, 0.0, reach, 50);
  p.poseB.position = (t.lo - press * p.b.shape.circumradius()) * dir;
  p.g = intersect(p.a.shape, p.poseA, p.b.shape, p.poseB);
  return p;
}

}  // namespace

// The exact kernel's volume changes by -A_c n . u under a small translation u of B (the area
// vector is the volume's derivative), and the carried volume follows it to second order: its
// error falls by 16 for a step 4 times smaller (8 allows for the cubic terms of a polyhedral
// overlap at these steps); and where the overlap is self-similar (a vertex or an edge into a
// face) it is exact up to round-off.
TEST(CarriedOverlap, VolumeFollowsTheAreaVectorToSecondOrder) {
  Rng rng(41);
  int pairs = 0;
  for (int trial = 0; trial < 40 && pairs < 20; ++trial) {
    const PressedPair p = pressedPair(rng, 0.01);
    if (!(p.g.overlapping && p.g.area > 0.0)) continue;
    ++pairs;
    const CarriedOverlap c = carryFrom(p.g, p.poseA, p.poseB);
    const Vec3 dir = rng.unitVector();
    const Vec3 areaVector = p.g.area * p.g.normal;
    auto exactAt = [&](double h) {
      Pose b = p.poseB;
      b.position += h * dir;
      return intersect(p.a.shape, p.poseA, p.b.shape, b);
    };
    auto carriedAt = [&](double h) {
      Pose b = p.poseB;
      b.position += h * dir;
      ContactGeometry g;
      EXPECT_TRUE(carryTo(c, p.poseA, b, 0.05, g));
      return g;
    };
    // The derivative by central differences at a step of 1e-3 of the depth: the error of
    // the difference is second order, ~1e-6 of the derivative.
    const double h0 = 1e-3 * p.g.depth;
    const double dV = (exactAt(h0).volume - exactAt(-h0).volume) / (2.0 * h0);
    EXPECT_NEAR(dV, -areaVector.dot(dir), 1e-4 * p.g.area) << "pair " << pairs;
    // Steps within the tolerance (0.05 of the depth).
    const double h1 = 0.04 * p.g.depth, h2 = 0.25 * h1;
    const double e1 = std::abs(carriedAt(h1).volume - exactAt(h1).volume);
    const double e2 = std::abs(carriedAt(h2).volume - exactAt(h2).volume);
    // Round-off of the exact volume sums: 1e-12 of the volume.
    const double roundOff = 1e-12 * p.g.volume;
    EXPECT_TRUE(e2 <= roundOff || e2 * 8.0 <= e1)
        << "pair " << pairs << ": errors " << e1 << " at h, " << e2 << " at h/4 (V " << p.g.volume
        << ")";
    // Second order: below (h/delta)^2 times V, with room 10 for the overlap's curvature.
    EXPECT_LE(e1, 10.0 * 0.04 * 0.04 * p.g.volume) << "pair " << pairs;
    // Depth: the approach along the normal, one for one; the exact normal turns with a
    // tangential step, so the extent along it differs at first order too: within half the step.
    EXPECT_NEAR(carriedAt(h1).depth, exactAt(h1).depth, 0.5 * h1) << "pair " << pairs;
  }
  EXPECT_EQ(pairs, 20);
}

// A translation beyond the tolerance, or a tilt of the bodies against each other that moves
// the overlap's rim as far, is refused: the exact kernel must run.
TEST(CarriedOverlap, MotionBeyondTheToleranceIsRefused) {
  Rng rng(7);
  PressedPair p = pressedPair(rng, 0.01);
  for (int t = 0; t < 20 && !(p.g.overlapping && p.g.area > 0.0); ++t) p = pressedPair(rng, 0.01);
  ASSERT_TRUE(p.g.overlapping);
  const CarriedOverlap c = carryFrom(p.g, p.poseA, p.poseB);
  const double tol = 0.05;
  ContactGeometry g;
  const Vec3 side = p.g.normal.unitOrthogonal();
  for (const Vec3& d : {Vec3(p.g.normal), Vec3(-p.g.normal), side}) {
    Pose b = p.poseB;
    b.position += 0.9 * tol * p.g.depth * d;
    EXPECT_TRUE(carryTo(c, p.poseA, b, tol, g));
    b.position = p.poseB.position + 1.1 * tol * p.g.depth * d;
    EXPECT_FALSE(carryTo(c, p.poseA, b, tol, g));
  }
  // Both bodies turned together about the centroid: nothing moved relative to the other, so
  // the overlap is the same one, turned.
  const Quat turn(Eigen::AngleAxisd(0.3, side));
  Pose a = p.poseA, b = p.poseB;
  a.rotation = turn * a.rotation;
  b.rotation = turn * b.rotation;
  a.position = p.g.centroid + turn * (a.position - p.g.centroid);
  b.position = p.g.centroid + turn * (b.position - p.g.centroid);
  ASSERT_TRUE(carryTo(c, a, b, tol, g));
  // Round-off of the turned positions against the micrometre scale: 1e-9 of the depth.
  EXPECT_NEAR(g.volume, p.g.volume, 1e-9 * p.g.volume);
  EXPECT_NEAR(g.depth, p.g.depth, 1e-9 * p.g.depth);
  EXPECT_NEAR((g.normal - turn * p.g.normal).norm(), 0.0, 1e-9);
  // B alone tilted about the centroid by an angle whose rim motion sqrt(A_c) theta is twice
  // the tolerated displacement: refused, though the centroid did not move.
  const double theta = 2.0 * tol * p.g.depth / std::sqrt(p.g.area);
  const Quat tilt(Eigen::AngleAxisd(theta, side));
  b = p.poseB;
  b.rotation = tilt * b.rotation;
  b.position = p.g.centroid + tilt * (b.position - p.g.centroid);
  EXPECT_FALSE(carryTo(c, p.poseA, b, tol, g));
}
