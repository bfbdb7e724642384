// The slurry as the step evaluates it (src/kerf/slurry/slurry_field.cpp): every grain gets
// MODEL.md 8's Couette flow, with the same arithmetic as sampleCouette (whose values
// test_gap_table.cpp checks against analytic gaps), and s measured from the wire's own
// centre while the gap table waits for the wire to move by rebuildDistance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "kerf/geom/random.hpp"
#include "kerf/slurry/slurry_field.hpp"

namespace {
using kerf::Quat;
using kerf::Vec2;
using kerf::Vec3;
using kerf::geom::Rng;
using kerf::slurry::sampleCouette;
using kerf::slurry::SlurryField;
using kerf::slurry::SlurryParams;

std::vector<Vec2> circle(double R0, int n) {
  std::vector<Vec2> p;
  for (int k = 0; k <= n; ++k) {
    const double a = 2.0 * std::numbers::pi * k / n;
    p.emplace_back(R0 * std::cos(a), R0 * std::sin(a));
  }
  return p;
}

}  // namespace

TEST(SlurryField, EveryGrainGetsTheCouetteFlowAboutTheWiresOwnCentre) {
  const double R0 = 90e-6, rw = 70e-6, vw = 5.0;
  SlurryParams params;
  params.wireRadius = rw;
  SlurryField field(params);
  field.setProfile(circle(R0, 200), Vec2::Zero());
  kerf::dem::GrainStore g;
  Rng rng(3);
  for (std::uint32_t i = 0; i < 64; ++i) {  // in the annulus, clear of both walls
    const double r = rng.uniform(rw + 1e-6, R0 - 1e-6), a = rng.uniform(0.0, 6.3);
    g.add(i, 0, 0, 0, 1e-12, 3e-6, 3e-6, Vec3::Ones(),
          Vec3(r * std::cos(a), r * std::sin(a), rng.uniform(0.0, 1e-3)), Quat::Identity());
  }
  kerf::dem::WireState wire;
  wire.velocity.z() = vw;

  // The wire at the table's centre: the step's values are sampleCouette's, bit for bit.
  field.prepareStep(wire);
  field.evaluateRange(g, wire, 0, g.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto s = sampleCouette(field.table(), g.pos[i], vw, params.literalShearTorque);
    EXPECT_EQ(g.fluidVel[i], s.velocity);
    EXPECT_EQ(g.fluidRot[i], s.rotation);
  }

  // Moved by half the rebuild distance: the table stays where it was built, the gap is
  // read from it, but s and the radial direction are the moved wire's.
  wire.position = Vec3(0.0, 0.5 * params.rebuildDistance, 0.0);
  field.prepareStep(wire);
  ASSERT_EQ(field.table().centre(), Vec2::Zero());
  field.evaluateRange(g, wire, 0, g.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Vec2 d = g.pos[i].head<2>() - wire.position.head<2>();
    const double h = field.table().gap(g.pos[i].head<2>());
    const double s = d.norm() - rw;
    // 1e-15 relative: a few roundings of the same formula, in another order.
    EXPECT_NEAR(g.fluidVel[i].z(), vw * (1.0 - s / h), 1e-15 * vw);
    const Vec2 eTheta = Vec2(-d.y(), d.x()) / d.norm();
    EXPECT_NEAR(g.fluidRot[i].x(), 0.5 * vw / h * eTheta.x(), 1e-15 * vw / h);
    EXPECT_NEAR(g.fluidRot[i].y(), 0.5 * vw / h * eTheta.y(), 1e-15 * vw / h);
    EXPECT_EQ(g.fluidRot[i].z(), 0.0);
  }
  // The shift is visible: up to 1e-7 m of s in a ~2e-5 m gap moves u by up to ~2.5e-2 m/s
  // (for grains ahead of or behind the wire), far above the tolerance above.
  double largest = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i)
    largest =
        std::max(largest, std::abs(sampleCouette(field.table(), g.pos[i], vw, false).velocity.z() -
                                   g.fluidVel[i].z()));
  EXPECT_GT(largest, 1e-3 * vw);
}

// The two-grain evaluation (couetteAtPair, GapTable::gapPair) against two single ones, bit
// for bit: points all round the wire, inside it, on its axis, beyond the ingot, at the
// table's centre (the polar angle's atan2 fallback) and with no ingot at all.
TEST(SlurryField, TwoGrainsAtATimeGiveTheBitsOfOneAtATime) {
  const double R0 = 90e-6, rw = 70e-6;
  kerf::slurry::GapTable table;
  table.build(Vec2(0.0, 1e-6), rw, circle(R0, 150));
  kerf::slurry::GapTable empty;
  empty.build(Vec2::Zero(), rw, {});
  Rng rng(9);
  auto point = [&](int kind) {
    const double a = rng.uniform(-3.2, 3.2);
    const double r = kind == 0 ? rng.uniform(0.0, 1.2 * R0) : 0.0;
    return kind == 2 ? Vec2(0.0, 1e-6) : Vec2(r * std::cos(a), r * std::sin(a));
  };
  for (int k = 0; k < 20000; ++k) {
    const auto& t = k % 7 == 6 ? empty : table;
    // Mostly general points; some on the wire's axis (r = 0) or the table's centre.
    const Vec2 p0 = point(k % 11 == 3 ? 1 : (k % 13 == 5 ? 2 : 0));
    const Vec2 p1 = point(k % 17 == 4 ? 1 : (k % 19 == 7 ? 2 : 0));
    const Vec2 centre = k % 3 == 0 ? Vec2(0.0, 1e-6) : Vec2(0.0, 1.05e-6);
    const double vw = k % 2 == 0 ? 5.0 : -3.0;
    const bool literal = k % 5 == 0;
    double h0 = 0.0, h1 = 0.0;
    t.gapPair(p0, p1, h0, h1);
    ASSERT_EQ(h0, t.gap(p0));
    ASSERT_EQ(h1, t.gap(p1));
    Vec3 v0, w0, v1, w1;
    kerf::slurry::couetteAtPair(t, centre, rw, p0, p1, vw, literal, v0, w0, v1, w1);
    const auto s0 = kerf::slurry::couetteAt(t, centre, rw, p0, vw, literal);
    const auto s1 = kerf::slurry::couetteAt(t, centre, rw, p1, vw, literal);
    ASSERT_EQ(v0, s0.velocity);
    ASSERT_EQ(w0, s0.rotation);
    ASSERT_EQ(v1, s1.velocity);
    ASSERT_EQ(w1, s1.rotation);
  }
}

// couetteAt is the formula of MODEL.md 8 in Eigen's own terms (the form the step used
// before it was written once for one or two lanes): the same bits.
TEST(SlurryField, CouetteAtGivesTheBitsOfTheEigenFormula) {
  const double R0 = 90e-6, rw = 70e-6;
  kerf::slurry::GapTable table;
  table.build(Vec2::Zero(), rw, circle(R0, 150));
  Rng rng(10);
  for (int k = 0; k < 20000; ++k) {
    const double a = rng.uniform(-3.2, 3.2), r = rng.uniform(0.0, 1.2 * R0);
    const Vec2 p(r * std::cos(a), r * std::sin(a));
    const Vec2 centre(1e-7 * rng.uniform(-1.0, 1.0), 1e-7 * rng.uniform(-1.0, 1.0));
    const bool literal = k % 2 == 0;
    const Vec2 d = p - centre;
    const double dn = d.norm();
    const double h = table.gap(p);
    const Vec3 vel = kerf::slurry::couetteVelocity(dn - rw, h, 5.0);
    const Vec2 radial = dn > 0.0 ? Vec2(d / dn) : Vec2(1.0, 0.0);
    const Vec3 rot = kerf::slurry::fluidRotation(radial, h, 5.0, literal);
    const auto s = kerf::slurry::couetteAt(table, centre, rw, p, 5.0, literal);
    ASSERT_EQ(s.velocity, vel);
    ASSERT_EQ(s.rotation, rot);
  }
}
