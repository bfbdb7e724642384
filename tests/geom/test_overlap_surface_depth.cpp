// The whole surface S and the depth delta along the normal that intersect() reports for the
// Nassauer & Kuna normal law (MODEL.md 1): analytic overlaps, an independent route through
// ConvexPolyhedron::clipped, containment, and symmetry.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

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

// Sum of the face areas of a body (body frame): the slow reference for S.
double surfaceOf(const ConvexPolyhedron& body) {
  double s = 0.0;
  for (const auto& f : body.faces()) {
    Vec3 a = Vec3::Zero();
    for (std::size_t k = 0; k < f.loop.size(); ++k)
      a += body.vertices()[f.loop[k]].cross(body.vertices()[f.loop[(k + 1) % f.loop.size()]]);
    s += 0.5 * a.norm();
  }
  return s;
}

// intersect(b, a) runs the same arithmetic: the very same S and delta.
void expectSymmetricSurfaceDepth(const ConvexPolyhedron& a, const Pose& pa,
                                 const ConvexPolyhedron& b, const Pose& pb) {
  const auto g1 = intersect(a, pa, b, pb);
  const auto g2 = intersect(b, pb, a, pa);
  ASSERT_EQ(g1.overlapping, g2.overlapping);
  EXPECT_EQ(g1.surface, g2.surface);
  EXPECT_EQ(g1.depth, g2.depth);
}

}  // namespace

TEST(OverlapSurfaceDepth, CubeCornerIntoBox) {
  // A unit-half-size cube with its body diagonal along -n pokes its corner a depth delta
  // into a big box: the overlap is the trirectangular corner tetrahedron with legs
  // l = sqrt3 delta: three right triangles l^2/2 and the equilateral cap (sqrt3/2) l^2,
  // V = l^3/6, depth delta, A_c = the cap. Checked in random world poses.
  const auto cube = ConvexPolyhedron::box(Vec3::Constant(1.0));
  const auto big = ConvexPolyhedron::box(Vec3::Constant(50.0));
  Rng rng(41);
  for (int trial = 0; trial < 20; ++trial) {
    const double delta = rng.uniform(0.01, 0.5);
    const Quat world = trial == 0 ? Quat::Identity() : rng.rotation();
    const Vec3 shift(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    // Box top face at y = 0 (before the world pose); the cube's corner at y = -delta.
    const Pose pBig = makePose(shift + world * Vec3(0, -50.0, 0), world);
    const Quat qc = world * Quat::FromTwoVectors(Vec3(-1, -1, -1).normalized(), -Vec3::UnitY());
    const Pose pCube = makePose(shift + world * Vec3(0, std::sqrt(3.0) - delta, 0), qc);
    const auto g = intersect(cube, pCube, big, pBig);
    ASSERT_TRUE(g.overlapping);
    const double l = std::sqrt(3.0) * delta;
    const double cap = 0.5 * std::sqrt(3.0) * l * l;
    // Coordinates ~50 against an overlap of ~0.01-0.5: round-off ~1e-16 * 50 / 0.01.
    EXPECT_NEAR(g.volume, l * l * l / 6.0, 1e-10);
    EXPECT_NEAR(g.area, cap, 1e-10);
    EXPECT_NEAR(g.surface, 1.5 * l * l + cap, 1e-10);
    EXPECT_NEAR(g.depth, delta, 1e-10);
    EXPECT_NEAR((g.normal - world * Vec3(0, -1, 0)).norm(), 0.0, 1e-9);
    expectSymmetricSurfaceDepth(cube, pCube, big, pBig);
  }
}

TEST(OverlapSurfaceDepth, BoxOnBoxFaceContact) {
  // A = [-1,1]^3; B overlaps A's +x face by delta. The overlap is a box delta x wy x wz,
  // S = 2 (delta wy + delta wz + wy wz), depth delta along x. Second case: B's -y face lies
  // in A's -y plane (coplanar faces): the shared face is one face of the overlap, once.
  const auto a = ConvexPolyhedron::box(Vec3::Constant(1.0));
  Rng rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    const double delta = rng.uniform(0.01, 0.9);
    const Quat q = trial == 0 ? Quat::Identity() : rng.rotation();
    const Vec3 t(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
    const Pose pa = makePose(t, q);
    for (int coplanar = 0; coplanar < 2; ++coplanar) {
      // y in [-0.3, 0.7] or [-1, 0.7]; z in [-0.5, 0.7]; x in [1 - delta, 1 - delta + 4].
      const double yLo = coplanar ? -1.0 : -0.3;
      const Vec3 hb(2.0, 0.5 * (0.7 - yLo), 0.6);
      const Vec3 cb(1.0 - delta + 2.0, 0.5 * (0.7 + yLo), 0.1);
      const auto b = ConvexPolyhedron::box(hb);
      const Pose pb = makePose(t + q * cb, q);
      const auto g = intersect(a, pa, b, pb);
      ASSERT_TRUE(g.overlapping);
      const double wy = 0.7 - yLo, wz = 1.2;
      // Exact up to round-off of coordinates ~4 (1e-16 * 4^2 per face).
      EXPECT_NEAR(g.volume, delta * wy * wz, 1e-12);
      EXPECT_NEAR(g.surface, 2.0 * (delta * wy + delta * wz + wy * wz), 1e-12);
      // The depth is the overlap box's extent along the reported normal. With the shared
      // face counted for neither body (intersect()'s area-vector rule) the normal tilts
      // towards B's unbalanced +y face, so only the first case has n = x and delta.
      const Vec3 nA = (q.conjugate() * g.normal).cwiseAbs();
      EXPECT_NEAR(g.depth, nA.dot(Vec3(delta, wy, wz)), 1e-12);
      if (!coplanar) {
        EXPECT_NEAR(g.depth, delta, 1e-12);
        EXPECT_NEAR((g.normal - q * Vec3::UnitX()).norm(), 0.0, 1e-12);
      }
      expectSymmetricSurfaceDepth(a, pa, b, pb);
    }
  }
  // Equal cubes offset along x: four shared side faces, S = 2 + 4 (1 - dx), depth 1 - dx.
  const auto c = ConvexPolyhedron::box(Vec3::Constant(0.5));
  for (double dx : {0.01, 0.3, 0.9}) {
    const auto g = intersect(c, makePose(Vec3::Zero()), c, makePose(Vec3(dx, 0, 0)));
    ASSERT_TRUE(g.overlapping);
    EXPECT_NEAR(g.surface, 2.0 + 4.0 * (1.0 - dx), 1e-12);
    EXPECT_NEAR(g.depth, 1.0 - dx, 1e-12);
  }
}

TEST(OverlapSurfaceDepth, CylinderLikePrismPunch) {
  // A 48-sided prism (circumradius r, axis along the normal) pressed face-first delta into a
  // big box: the overlap is a slab of the polygon, V = A delta, S = 2 A + P delta, depth
  // delta, A_c = A (A, P: the polygon's area and perimeter).
  const int n = 48;
  const double r = 3e-6, h = 5e-6;
  const auto prism = ConvexPolyhedron::prism(n, r, h);
  const auto big = ConvexPolyhedron::box(Vec3::Constant(100e-6));
  const double A = 0.5 * n * r * r * std::sin(2.0 * std::numbers::pi / n);
  const double P = 2.0 * n * r * std::sin(std::numbers::pi / n);
  Rng rng(43);
  for (int trial = 0; trial < 20; ++trial) {
    const double delta = rng.uniform(1e-3, 0.5) * r;
    const Quat world = trial == 0 ? Quat::Identity() : rng.rotation();
    const Quat spin(Eigen::AngleAxisd(rng.uniform(0, 6.3), Vec3::UnitZ()));
    // Box top face at z = 0; the prism's bottom face at z = -delta.
    const Pose pBig = makePose(world * Vec3(0, 0, -100e-6), world);
    const Pose pPrism = makePose(world * Vec3(0, 0, h - delta), world * spin);
    const auto g = intersect(prism, pPrism, big, pBig);
    ASSERT_TRUE(g.overlapping);
    // Relative 1e-9: coordinates 1e-4 against overlaps down to 3e-9 (round-off 1e-16 * 3e4).
    EXPECT_NEAR(g.volume, A * delta, 1e-9 * A * delta);
    EXPECT_NEAR(g.area, A, 1e-9 * A);
    EXPECT_NEAR(g.surface, 2.0 * A + P * delta, 1e-9 * A);
    EXPECT_NEAR(g.depth, delta, 1e-9 * r);
    expectSymmetricSurfaceDepth(prism, pPrism, big, pBig);
  }
}

TEST(OverlapSurfaceDepth, RandomGrainIntoHalfSpaceMatchesClipped) {
  // Independent route: the grain placed in the world and cut by the plane with
  // ConvexPolyhedron::clipped. S = the clipped body's surface, delta = its extent along
  // the contact normal (which here is the plane's -n).
  Rng rng(44);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const auto cls = static_cast<ShapeClass>(rng.next() % 3);
    const Grain gr = makeGrain(cls, 6.5e-6, ShapeParams{}, rng);
    const double r = gr.shape.circumradius();
    const double L = 100.0 * r;
    const auto slab = ConvexPolyhedron::box(Vec3::Constant(L));
    const Quat q = rng.rotation();
    const Vec3 n = q * Vec3::UnitX();
    const Pose grainPose =
        makePose(Vec3(rng.uniform(-r, r), rng.uniform(-r, r), 0.0), rng.rotation());
    const double o = n.dot(grainPose.position) + rng.uniform(-0.9, 0.5) * r;
    const Pose slabPose = makePose((o - L) * n, q);  // slab face +x on the plane n.x = o
    const auto ref = gr.shape.transformed(grainPose).clipped({n, o});
    const auto g = intersect(gr.shape, grainPose, slab, slabPose);
    if (ref.empty() || ref.volume() < 1e-6 * gr.shape.volume()) continue;
    ASSERT_TRUE(g.overlapping);
    // 1e-9 relative: both exact, clipped() merges vertices within 1e-9 of the size.
    EXPECT_NEAR(g.surface, surfaceOf(ref), 1e-9 * r * r);
    EXPECT_NEAR(g.depth, ref.extent(g.normal), 1e-9 * r);
    EXPECT_NEAR(g.depth, ref.extent(n), 1e-9 * r);
    expectSymmetricSurfaceDepth(gr.shape, grainPose, slab, slabPose);
    ++checked;
  }
  EXPECT_GT(checked, 40);
}

TEST(OverlapSurfaceDepth, ContainmentGivesTheInnerBody) {
  // K wholly inside P: the overlap is K, so S = K's surface and delta = K's extent along
  // the normal reported (the centre-to-centre fallback).
  const auto big = ConvexPolyhedron::box(Vec3(2, 2, 2));
  Rng rng(45);
  for (int trial = 0; trial < 20; ++trial) {
    const Grain small = makeGrain(static_cast<ShapeClass>(rng.next() % 3), 1.0, ShapeParams{}, rng);
    const Pose ps =
        makePose(Vec3(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0), rng.rotation());
    const Pose pbig = makePose(Vec3::Zero(), trial % 2 ? rng.rotation() : Quat::Identity());
    for (int order = 0; order < 2; ++order) {
      const auto g =
          order ? intersect(small.shape, ps, big, pbig) : intersect(big, pbig, small.shape, ps);
      ASSERT_TRUE(g.overlapping);
      EXPECT_NEAR(g.surface, surfaceOf(small.shape), 1e-12 * surfaceOf(small.shape));
      EXPECT_NEAR(g.depth, small.shape.extent(ps.rotation.conjugate() * g.normal), 1e-12);
    }
    expectSymmetricSurfaceDepth(small.shape, ps, big, pbig);
  }
}

TEST(OverlapSurfaceDepth, SymmetricAndSaneOverRandomPairs) {
  // Random grain pairs: S and delta the same bits in either argument order, finite, and
  // bounded by the geometry: delta S >= 2 V for any convex overlap (a cross-section is no
  // larger than half the surface), S^3 >= 36 pi V^2 (isoperimetric), S no more than the
  // two surfaces together, delta no more than the smaller body's diameter.
  Rng rng(46);
  int overlaps = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Grain a = makeGrain(static_cast<ShapeClass>(rng.next() % 3), rng.uniform(2e-6, 14e-6),
                              ShapeParams{}, rng);
    const Grain b = makeGrain(static_cast<ShapeClass>(rng.next() % 3), rng.uniform(2e-6, 14e-6),
                              ShapeParams{}, rng);
    const double rs = a.shape.circumradius() + b.shape.circumradius();
    const Pose pa = makePose(Vec3(rng.uniform(-1e-5, 1e-5), 0, 0), rng.rotation());
    const Pose pb =
        makePose(pa.position + rng.unitVector() * rng.uniform(0.2, 1.0) * rs, rng.rotation());
    const auto g = intersect(a.shape, pa, b.shape, pb);
    expectSymmetricSurfaceDepth(a.shape, pa, b.shape, pb);
    if (!g.overlapping) continue;
    ++overlaps;
    ASSERT_TRUE(std::isfinite(g.surface) && std::isfinite(g.depth));
    // Round-off allowance 1e-9 relative on each bound.
    EXPECT_GE(g.depth * g.surface, 2.0 * g.volume * (1.0 - 1e-9));
    EXPECT_GE(std::pow(g.surface, 3), 36.0 * std::numbers::pi * g.volume * g.volume * (1.0 - 1e-9));
    EXPECT_LE(g.surface, (surfaceOf(a.shape) + surfaceOf(b.shape)) * (1.0 + 1e-9));
    EXPECT_LE(g.depth,
              2.0 * std::min(a.shape.circumradius(), b.shape.circumradius()) * (1.0 + 1e-9));
  }
  EXPECT_GT(overlaps, 300);
}
