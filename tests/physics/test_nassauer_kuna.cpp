// The Nassauer & Kuna normal law (MODEL.md 1) end to end, through geom::intersect() and
// the law's kernel: a finely faceted polyhedral sphere pressed into a big brick approaches
// Hertz as its facets shrink; a many-sided prism pressed flat approaches the punch 2 E* a delta.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "kerf/dem/contact_law.hpp"
#include "kerf/geom/convex_polyhedron.hpp"
#include "kerf/geom/intersection.hpp"
#include "kerf/geom/random.hpp"

using namespace kerf;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kEstar = 150e9;  // [Pa]; the relative errors do not depend on it

Pose makePose(const Vec3& p, const Quat& q = Quat::Identity()) {
  Pose pose;
  pose.position = p;
  pose.rotation = q;
  return pose;
}

// The faceted sphere of radius R (centre at the origin, pole at -z): tangent planes at the
// points of a hexagonal grid of spacing `spacing` (arc length) laid round the pole. Only the
// part within polar angle thetaMax is faceted, closed by the plane z = -R cos(thetaMax):
// ConvexPolyhedron is built by successive clips (cubic in the plane count), so a whole
// sphere this fine would take minutes, and a contact that stays inside thetaMax cannot
// see the rest. A face sits at the pole: the lowest point is exactly -R.
geom::ConvexPolyhedron facetedSphereCap(double R, double spacing, double thetaMax) {
  std::vector<geom::Plane> planes;
  planes.push_back({Vec3::UnitZ(), -R * std::cos(thetaMax)});
  const double rhoMax = R * thetaMax;
  const int n = static_cast<int>(std::ceil(rhoMax / spacing)) + 1;
  for (int i = -2 * n; i <= 2 * n; ++i)
    for (int j = -2 * n; j <= 2 * n; ++j) {
      // Hexagonal lattice; (u, v) mapped to the sphere by the azimuthal equidistant map.
      const double u = spacing * (i + 0.5 * j), v = spacing * (0.5 * std::sqrt(3.0) * j);
      const double rho = std::hypot(u, v);
      if (rho > rhoMax) continue;
      const double theta = rho / R, phi = std::atan2(v, u);
      const Vec3 nrm(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                     -std::cos(theta));
      planes.push_back({nrm, R});
    }
  auto body = geom::ConvexPolyhedron::fromHalfSpaces(planes, 4.0 * R);
  return body ? *body : geom::ConvexPolyhedron{};
}

double hertz(double R, double delta) {
  return 4.0 / 3.0 * kEstar * std::sqrt(R) * std::pow(delta, 1.5);
}

// The law's response of `body` (at `pose`, its lowest point delta below the brick's top face
// z = 0) against a brick 20x its size, in a random world frame.
dem::NormalResponse pressIntoBrick(const geom::ConvexPolyhedron& body, const Pose& pose,
                                   double size, const Quat& world, geom::ContactGeometry* out) {
  const auto brick = geom::ConvexPolyhedron::box(Vec3::Constant(20.0 * size));
  const Pose pBrick = makePose(world * Vec3(0, 0, -20.0 * size), world);
  const Pose pBody = makePose(world * pose.position, world * pose.rotation);
  const geom::ContactGeometry g = geom::intersect(body, pBody, brick, pBrick);
  if (out) *out = g;
  EXPECT_TRUE(g.overlapping);
  EXPECT_NEAR((g.normal - world * Vec3(0, 0, -1)).norm(), 0.0, 1e-6);
  return dem::normalResponse(dem::NormalLaw::NassauerKuna, g, kEstar, size);
}
}  // namespace

TEST(NassauerKunaContact, FacetedSphereApproachesHertz) {
  // R = 5 um pressed delta = R/100: contact radius a = sqrt(2 R delta) = 0.14 R. Three
  // refinements, spacing a/2, a/4, a/8 (38, 152, 596 faces). The facets lie outside the
  // sphere by up to their sagitta ~ s^2 / 8R, which deepens the effective indentation:
  // the error falls ~4x or more per halving. Measured: +4.8 %, +1.0 %, +0.12 %; x = 3.875,
  // 3.977, 3.994; k_eff delta / F = 1.466, 1.492, 1.496.
  const double R = 5e-6, delta = 0.01 * R;
  const double a = std::sqrt(2.0 * R * delta);
  geom::Rng rng(7);
  double lastErr = 1e9;
  for (int level : {2, 4, 8}) {
    const auto cap = facetedSphereCap(R, a / level, 1.6 * a / R);
    ASSERT_FALSE(cap.empty());
    // Sphere centre at z = R - delta: the pole face at z = -delta.
    const Pose pose = makePose(Vec3(0, 0, R - delta));
    geom::ContactGeometry g;
    const auto r = pressIntoBrick(cap, pose, R, rng.rotation(), &g);
    const double err = r.elastic / hertz(R, delta) - 1.0;
    // The overlap is a faceted cap: depth delta (the pole face is the lowest), x near 4
    // (0.15: the coarsest level's 3 %).
    EXPECT_NEAR(g.depth, delta, 1e-9 * R) << "level " << level;
    EXPECT_NEAR(g.depth * g.surface / g.volume, 4.0, 0.15) << "level " << level;
    EXPECT_LT(std::abs(err), 0.6 * std::abs(lastErr)) << "level " << level << " err " << err;
    // k_eff: 1.5 F / delta for Hertz; the faceted overlap is nearly self-similar (5 %:
    // the coarsest level's 2.3 %).
    EXPECT_NEAR(r.stiffness, 1.5 * r.elastic / delta, 0.05 * r.stiffness) << "level " << level;
    lastErr = err;
    RecordProperty("err_level_" + std::to_string(level), std::to_string(err));
  }
  // The finest: within 1 % (measured 0.12 %).
  EXPECT_LT(std::abs(lastErr), 0.01);
}

TEST(NassauerKunaContact, FlatPrismPunchGivesTwoEaDelta) {
  // A 64-sided prism of circumradius a, axis along the normal, pressed face-first delta =
  // a / 1000: F = 2 E* a delta within 0.5 %. Known offsets: the polygon's area is 0.16 %
  // below pi a^2 (F ~ sqrt(A): -0.08 %), x = 2 + 2 delta / a shifts k by -0.06 %.
  const double a = 3e-6, h = 4e-6, delta = 1e-3 * a;
  const auto prism = geom::ConvexPolyhedron::prism(64, a, h);
  geom::Rng rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    const Pose pose = makePose(Vec3(0, 0, h - delta),
                               Quat(Eigen::AngleAxisd(rng.uniform(0, 6.3), Vec3::UnitZ())));
    geom::ContactGeometry g;
    const auto r = pressIntoBrick(prism, pose, h, rng.rotation(), &g);
    EXPECT_NEAR(g.depth * g.surface / g.volume, 2.0, 3e-3);
    EXPECT_NEAR(r.elastic, 2.0 * kEstar * a * delta, 5e-3 * r.elastic);
    // A linear spring: k_eff = F / delta (to the 1e-3 change of x with delta).
    EXPECT_NEAR(r.stiffness, r.elastic / delta, 1e-3 * r.stiffness);
  }
}
