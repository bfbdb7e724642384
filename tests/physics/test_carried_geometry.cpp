// Carried contact geometry (WorldParams::geometryRefreshSteps, docs/MODEL.md 1): a collision
// of two grains at full stiffness with the overlap carried between exact evaluations against
// the same collision on the exact overlap at every step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "kerf/geom/grains.hpp"
#include "world_fixture.hpp"

using namespace kerf;

namespace {
constexpr double kUm = 1e-6;
constexpr double kL = 100 * kUm;

struct Collision {
  std::vector<Vec3> forces;    // on B, per step (zero while apart)
  int touchingSteps = 0;       // steps with the pair touching
  int carriedPastOverlap = 0;  // steps touching where the exact overlap is empty
  Vec3 velA, velB, omegaB;     // after the collision
  bool touchingAtEnd = true;
  dem::WorldStats stats;
};

// Two F400-sized SiC grains (6.5 um) in random orientations: B meets A obliquely at 5 m/s
// with a tangential 2 m/s and a spin, at the full-stiffness time step (C = 0.1, the
// full-stiffness presets' dt_safety).
Collision collide(int refresh, double tolerance, bool check, std::uint64_t seed) {
  geom::Rng rng(seed);
  const geom::Grain ga = geom::makeGrain(geom::ShapeClass::Normal, 6.5e-6, {}, rng);
  const geom::Grain gb = geom::makeGrain(geom::ShapeClass::Prolate, 6.5e-6, {}, rng);
  const Quat qa = rng.rotation(), qb = rng.rotation();
  const Vec3 dir = rng.unitVector();
  const Vec3 side = dir.unitOrthogonal();
  const Vec3 centre(0.0, 0.0, 0.5 * kL);
  const geom::TouchBracket t =
      geom::firstTouch(gb.shape, {centre, qb}, ga.shape, {centre, qa}, centre, dir, 0.0,
                       ga.shape.circumradius() + gb.shape.circumradius(), 60);
  const double m = dem::kMaterials[dem::kSiliconCarbide].density * gb.shape.volume();
  const double estar = dem::effectiveModulus(dem::kMaterials[dem::kSiliconCarbide],
                                             dem::kMaterials[dem::kSiliconCarbide]);
  const double dt = dem::contactTimeStep(dem::NormalLaw::NassauerKuna, 0.5 * m, estar,
                                         0.5 * gb.shape.equivalentDiameter(), 0.1);
  dem::WorldParams p = kerf::testing::params(kL, dt, 0.5, 0.3);
  p.geometryRefreshSteps = refresh;
  p.geometryTolerance = tolerance;
  p.geometryCheck = check;
  dem::World w(p);
  kerf::testing::addGrain(w, ga.shape, dem::kSiliconCarbide, centre, Vec3::Zero(), qa);
  kerf::testing::addGrain(w, gb.shape, dem::kSiliconCarbide, centre + (t.hi + 0.01 * kUm) * dir,
                          -5.0 * dir + 2.0 * side, qb, 2e5 * side.cross(dir));
  w.wire().free = false;
  w.prepare();
  Collision c;
  bool touched = false;
  for (int s = 0; s < 20000; ++s) {
    w.step();
    const bool touching = !w.grainTouching().empty() && w.grainTouching()[0] != 0;
    c.forces.push_back(touching ? w.grainResults()[0].force : Vec3::Zero());
    if (touching) {
      ++c.touchingSteps;
      const dem::GrainStore& g = w.grains();
      const geom::ContactGeometry e =
          geom::intersect(ga.shape, {g.pos[0], g.rot[0]}, gb.shape, {g.pos[1], g.rot[1]});
      if (!e.overlapping) ++c.carriedPastOverlap;
    }
    touched = touched || touching;
    if (touched && !touching && s % 64 == 0) break;  // well apart
  }
  c.touchingAtEnd = !w.grainTouching().empty() && w.grainTouching()[0] != 0;
  c.velA = w.grains().vel[0];
  c.velB = w.grains().vel[1];
  c.omegaB = w.grains().omega[1];
  c.stats = w.stats();
  return c;
}

}  // namespace

// Over a collision the carried overlap's forces stay within a few per cent of the exact
// kernel's, the pair is dropped when it separates (never carried past the overlap), and the
// rebound matches.
TEST(CarriedGeometry, CollisionAgainstTheExactKernel) {
  for (std::uint64_t seed : {3u, 11u, 29u}) {
    SCOPED_TRACE(seed);
    const Collision exact = collide(1, 0.05, false, seed);
    const Collision carried = collide(20, 0.05, true, seed);
    ASSERT_GT(exact.touchingSteps, 20);  // a resolved contact of tens of steps
    EXPECT_EQ(exact.stats.carriedContacts, 0u);
    EXPECT_GT(carried.stats.carriedContacts, 0u);
    EXPECT_GT(carried.stats.exactContacts, 0u);
    // Dropped: apart at the end, and no step reported a contact whose exact overlap is empty.
    EXPECT_FALSE(carried.touchingAtEnd);
    EXPECT_EQ(carried.carriedPastOverlap, 0);
    // The contact lasts as long within a step or two (the last steps of a contact have
    // overlaps of picometres).
    EXPECT_NEAR(carried.touchingSteps, exact.touchingSteps, 2);
    // Each carried contact against the exact overlap at the same state: at a tolerance of
    // 0.05 of the depth the second-order terms are (0.05)^2 times the overlap's curvature
    // factor (up to 10, tests/geom): 2.5 % of the volume, half of it in F ~ sqrt(V delta).
    const dem::ErrorHistogram& err = carried.stats.carriedForceError;
    EXPECT_EQ(err.total, carried.stats.carriedContacts);
    EXPECT_LE(err.largest, 0.025);
    EXPECT_LE(err.quantile(0.5), 5e-3);  // typical: a fifth of the bound on the largest
    // The rebound: the velocities after the collision within 0.2 % of the impact speed
    // (5.4 m/s): the median force error above, of either sign, over the contact.
    EXPECT_LE((carried.velB - exact.velB).norm(), 0.011);
    EXPECT_LE((carried.velA - exact.velA).norm(), 0.011);
    std::printf(
        "seed %llu: %d steps touching, %llu exact / %llu carried, force error median "
        "%.2e largest %.2e, rebound difference %.2e m/s\n",
        static_cast<unsigned long long>(seed), exact.touchingSteps,
        static_cast<unsigned long long>(carried.stats.exactContacts),
        static_cast<unsigned long long>(carried.stats.carriedContacts), err.quantile(0.5),
        err.largest, (carried.velB - exact.velB).norm());
  }
}

// The check evaluates the exact overlap beside the carried one and changes no result.
TEST(CarriedGeometry, TheForceCheckChangesNoBit) {
  const Collision checked = collide(20, 0.05, true, 3);
  const Collision plain = collide(20, 0.05, false, 3);
  ASSERT_EQ(checked.forces.size(), plain.forces.size());
  for (std::size_t s = 0; s < plain.forces.size(); ++s)
    ASSERT_EQ(checked.forces[s], plain.forces[s]) << "step " << s;
  EXPECT_EQ(checked.velB, plain.velB);
  EXPECT_EQ(plain.stats.carriedForceError.total, 0u);
}

// refresh = 1 is the exact kernel at every evaluation, whatever the tolerance.
TEST(CarriedGeometry, OneStepRefreshIsTheExactKernel) {
  const Collision a = collide(1, 0.05, false, 11);
  const Collision b = collide(1, 0.5, true, 11);
  ASSERT_EQ(a.forces.size(), b.forces.size());
  for (std::size_t s = 0; s < a.forces.size(); ++s) ASSERT_EQ(a.forces[s], b.forces[s]);
  EXPECT_EQ(b.stats.carriedContacts, 0u);
  EXPECT_EQ(b.stats.exactContacts, static_cast<std::uint64_t>(b.touchingSteps));
}
