// Contact physics of the DEM world against numbers worked out by hand, for
// each normal law (MODEL.md 1): Nassauer & Kuna (the default) and volumetric.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <ostream>
#include <string>

#include "kerf/dem/contact_law.hpp"
#include "world_fixture.hpp"

namespace kerf::dem {
// gtest prints the parameter by this (found by argument-dependent lookup): the law's name.
void PrintTo(NormalLaw law, std::ostream* os) {
  *os << normalLawName(law);
}
}  // namespace kerf::dem

using namespace kerf;
using kerf::testing::addBrick;
using kerf::testing::addGrain;

namespace {
constexpr double kUm = 1e-6;
constexpr double kL = 200 * kUm;  // period along z, much longer than the grains

// A 10 um SiC cube falling face-first onto a Si brick whose top face is y = 0.
struct Drop {
  dem::World world;
  explicit Drop(dem::NormalLaw law, double e, double mu, double dt, const Vec3& v0,
                const Quat& rot = Quat::Identity(), const Vec3& omega = Vec3::Zero(),
                double height = 5.002 * kUm, dem::DampingModel damping = dem::DampingModel::Viscous,
                dem::TangentialModel tangential = dem::TangentialModel::Spring)
      : world(kerf::testing::params(kL, dt, e, mu, 0.5e-6, law, damping, tangential)) {
    addBrick(world, Vec3(-50 * kUm, -20 * kUm, -10 * kUm), Vec3(50 * kUm, 0.0, kL + 10 * kUm));
    addGrain(world, geom::ConvexPolyhedron::box(Vec3::Constant(5 * kUm)), dem::kSiliconCarbide,
             Vec3(0, height, 0.5 * kL), v0, rot, omega);
    world.wire().free = false;
    world.prepare();
  }
};

// The law's time step (MODEL.md 1) with C = 0.02 for the 10 um cube.
double cubeTimeStep(dem::NormalLaw law) {
  const double m = dem::kMaterials[dem::kSiliconCarbide].density * 1e-15;
  const double estar =
      dem::effectiveModulus(dem::kMaterials[dem::kSiliconCarbide], dem::kMaterials[dem::kSilicon]);
  const double lc = 0.5 * std::cbrt(6.0 / M_PI) * 10 * kUm;
  return dem::contactTimeStep(law, m, estar, lc, 0.02);
}

class ContactPhysics : public ::testing::TestWithParam<dem::NormalLaw> {};
}  // namespace

INSTANTIATE_TEST_SUITE_P(Laws, ContactPhysics,
                         ::testing::Values(dem::NormalLaw::NassauerKuna,
                                           dem::NormalLaw::Volumetric),
                         [](const auto& law) {
                           return std::string(dem::normalLawName(law.param));
                         });

TEST_P(ContactPhysics, NormalImpactRestitutionMatchesSetValue) {
  // Face-on-face, the overlap is a slab of constant area A, so both laws are linear
  // springs: volumetric F = E* A delta / L_c, Nassauer & Kuna F = k(x) E* sqrt(A) delta with
  // x = 2 + (perimeter / A) delta <= 2 + 1.1e-4 here (k constant to 4e-5). The dashpot of
  // MODEL.md 1 then gives exactly e, up to the pull it allows at the very end of the
  // contact and the time discretisation: "within a few per cent".
  for (double e : {0.3, 0.5, 0.8}) {
    Drop d(GetParam(), e, 0.0, cubeTimeStep(GetParam()), Vec3(0, -0.2, 0));
    const double vin = 0.2;
    bool touched = false;
    for (int s = 0; s < 400000; ++s) {
      d.world.step();
      touched = touched || d.world.stats().contacts > 0;
      if (touched && d.world.stats().contacts == 0) break;
    }
    ASSERT_TRUE(touched);
    const double vout = d.world.grains().vel[0].y();
    EXPECT_GT(vout, 0.0);
    EXPECT_NEAR(vout / vin, e, 0.04 * e) << "e = " << e;
  }
}

TEST_P(ContactPhysics, ElasticFrictionlessImpactConservesEnergy) {
  // e = 1, mu = 0: a tilted, spinning cube bounces off the brick. Velocity Verlet with
  // dt = 0.02 of the contact time scale keeps the energy to O(dt^2) ~ 1e-4 over a contact
  // for the volumetric law, which derives from a potential (dV = A_c . dx): measured < 1e-6.
  // Nassauer & Kuna's F(V, S, delta) does not once the contact turns with the bodies, so
  // this bounce gains 1.08e-3, the same at dt/2 and dt/4 (the law, not the integrator).
  // 2e-3 holds both.
  const Quat rot(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  Drop d(GetParam(), 1.0, 0.0, cubeTimeStep(GetParam()), Vec3(0.01, -0.2, 0.02), rot,
         Vec3(1e3, -2e3, 5e2), 7.6 * kUm);
  const double e0 = d.world.kineticEnergy();
  bool touched = false;
  for (int s = 0; s < 400000; ++s) {
    d.world.step();
    touched = touched || d.world.stats().contacts > 0;
    if (touched && d.world.stats().contacts == 0 && d.world.grains().vel[0].y() > 0) break;
  }
  ASSERT_TRUE(touched);
  const double e1 = d.world.kineticEnergy();
  EXPECT_NEAR(e1 / e0, 1.0, 2e-3);
}

TEST_P(ContactPhysics, SlidingGrainDeceleratesAtMuTimesLoadOverMass) {
  // The cube rests on the brick under a load W (external force), slides with v0 along x.
  // Coulomb friction: a = mu W / m while sliding (the normal force equals W once the
  // dashpot has damped the initial bounce).
  // W = 1 uN on a 3.2e-12 kg cube: mu W / m ~ 1e5 m/s^2, so v0 = 1 m/s lasts ~1e-5 s,
  // far longer than the measurement (~1e-6 s).
  const double mu = 0.3, W = 1e-6;
  Drop d(GetParam(), 0.5, mu, cubeTimeStep(GetParam()), Vec3(1.0, 0, 0));
  auto& g = d.world.grains();
  g.externalForce.assign(1, Vec3(0, -W, 0));
  // Start at the static overlap: the slab's linear spring k delta = W, k = E* A / L_c
  // (volumetric) or k(2) E* sqrt(A) (Nassauer & Kuna, x = 2 for so thin a slab).
  const double estar = d.world.params().pairs(dem::kSiliconCarbide, dem::kSilicon).effectiveModulus;
  const double k = GetParam() == dem::NormalLaw::Volumetric
                       ? estar * 1e-10 / g.lc[0]
                       : dem::nassauerKunaCoefficient(2.0) * estar * 1e-5;
  const double delta = W / k;
  g.pos[0].y() = 5 * kUm - delta;
  d.world.prepare();
  const double m = g.mass[0];
  // Let the contact settle for a while, then measure the slope of v_x(t).
  for (int s = 0; s < 3000; ++s) d.world.step();
  const double t0 = d.world.time(), v0 = g.vel[0].x();
  for (int s = 0; s < 20000; ++s) d.world.step();
  const double a = (g.vel[0].x() - v0) / (d.world.time() - t0);
  ASSERT_GT(g.vel[0].x(), 0.0) << "still sliding at the end of the measurement";
  // 2 %: the normal force oscillates slightly about W (damped, e = 0.5).
  EXPECT_NEAR(-a, mu * W / m, 0.02 * mu * W / m);
}

TEST_P(ContactPhysics, UndampedImpactRestitutesOneWhateverTheRestitution) {
  // contact.damping = "none" in the World: the face-on drop of
  // NormalImpactRestitutionMatchesSetValue at e = 0.3 bounces back at its impact speed.
  // 1e-3: the linear spring's Verlet energy error, O(dt^2) at C = 0.02, and the slab law's
  // k(x) drift (4e-5).
  Drop d(GetParam(), 0.3, 0.0, cubeTimeStep(GetParam()), Vec3(0, -0.2, 0), Quat::Identity(),
         Vec3::Zero(), 5.002 * kUm, dem::DampingModel::None);
  bool touched = false;
  for (int s = 0; s < 400000; ++s) {
    d.world.step();
    touched = touched || d.world.stats().contacts > 0;
    if (touched && d.world.stats().contacts == 0) break;
  }
  ASSERT_TRUE(touched);
  EXPECT_NEAR(d.world.grains().vel[0].y() / 0.2, 1.0, 1e-3);
}

TEST_P(ContactPhysics, FrictionlessGrainKeepsItsSlidingSpeed) {
  // contact.tangential = "none" in the World: the loaded sliding cube of
  // SlidingGrainDeceleratesAtMuTimesLoadOverMass (mu = 0.3 set, but no tangential force)
  // keeps its speed. 1e-9 relative: the face-on contact's normal is y up to the clipper's
  // round-off, so only that leaks into x.
  const double W = 1e-6;
  Drop d(GetParam(), 0.5, 0.3, cubeTimeStep(GetParam()), Vec3(1.0, 0, 0), Quat::Identity(),
         Vec3::Zero(), 5.0 * kUm, dem::DampingModel::Viscous, dem::TangentialModel::None);
  auto& g = d.world.grains();
  g.externalForce.assign(1, Vec3(0, -W, 0));
  d.world.prepare();
  for (int s = 0; s < 20000; ++s) d.world.step();
  EXPECT_GT(d.world.stats().contacts, 0u);  // still pressed on the brick
  EXPECT_NEAR(g.vel[0].x(), 1.0, 1e-9);
  for (const auto& ps : d.world.largePairs()) EXPECT_EQ(ps.spring, Vec3::Zero());
}

TEST_P(ContactPhysics, ContactAcrossPeriodicBoundaryEqualsContactInTheMiddle) {
  // Two overlapping cubes, once in the middle of the period and once straddling z = 0.
  auto forceFor = [](double zA, double zB) {
    dem::World w(kerf::testing::params(kL, 1e-10, 0.5, 0.3, 0.5e-6, GetParam()));
    const auto cube = geom::ConvexPolyhedron::box(Vec3::Constant(5 * kUm));
    addGrain(w, cube, dem::kSiliconCarbide, Vec3(0, 0, zA));
    addGrain(w, cube, dem::kSiliconCarbide, Vec3(0.3 * kUm, 0.2 * kUm, zB), Vec3::Zero(),
             Quat(Eigen::AngleAxisd(0.2, Vec3::UnitX())));
    w.wire().free = false;
    w.prepare();
    return std::pair{w.grains().force[0], w.grains().torque[0]};
  };
  const auto mid = forceFor(0.5 * kL, 0.5 * kL + 9.5 * kUm);
  const auto wrap = forceFor(kL - 4 * kUm, 5.5 * kUm);  // B is 9.5 um further along z, across z = L
  ASSERT_GT(mid.first.norm(), 0.0);
  // Same relative pose up to the round-off of shifting by L (1e-10 relative).
  EXPECT_LT((mid.first - wrap.first).norm(), 1e-8 * mid.first.norm());
  EXPECT_LT((mid.second - wrap.second).norm(), 1e-6 * mid.second.norm());
}

TEST_P(ContactPhysics, ActionEqualsReaction) {
  dem::World w(kerf::testing::params(kL, 1e-10, 0.5, 0.3, 0.5e-6, GetParam()));
  const auto cube = geom::ConvexPolyhedron::box(Vec3::Constant(5 * kUm));
  // A tilted cube touches another by a corner region; they approach slowly, so the
  // contact lasts through the steps checked.
  addGrain(w, cube, dem::kSiliconCarbide, Vec3(0, 0, 0.5 * kL), Vec3(0.01, 0, 0));
  addGrain(w, cube, dem::kSiliconCarbide, Vec3(11.0 * kUm, 0.5 * kUm, 0.5 * kL + 1 * kUm),
           Vec3(-0.01, 0.005, 0), Quat(Eigen::AngleAxisd(0.4, Vec3(0, 1, 1).normalized())),
           Vec3(1e3, 0, 0));
  w.wire().free = false;
  w.prepare();
  for (int s = 0; s < 5; ++s) w.step();
  const auto& g = w.grains();
  ASSERT_GT(g.force[0].norm(), 0.0);
  EXPECT_LT((g.force[0] + g.force[1]).norm(), 1e-12 * g.force[0].norm());
  // Total angular momentum about the origin: the torques balance the moment of the pair force.
  const Vec3 total =
      g.torque[0] + g.torque[1] + g.pos[0].cross(g.force[0]) + g.pos[1].cross(g.force[1]);
  EXPECT_LT(total.norm(), 1e-9 * g.force[0].norm() * 10 * kUm);
}

// The finite check (fused into the drift pass): a grain whose state turns non-finite
// ends the step with an error that names it, whichever entry it is and wherever it sits
// among the grains; a finite state passes. Parallel and serial teams alike (kParallelMin).
TEST(FiniteCheck, ANonFiniteGrainEndsTheStepNamingIt) {
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  for (const int n : {3, 600}) {
    for (int which = 0; which < 3; ++which) {
      dem::World w(kerf::testing::params(kL, 1e-10, 0.5, 0.3));
      for (int i = 0; i < n; ++i)
        addGrain(w, geom::ConvexPolyhedron::box(Vec3::Constant(2 * kUm)), dem::kSiliconCarbide,
                 Vec3(300 * kUm + 20 * kUm * (i % 30), 300 * kUm + 20 * kUm * (i / 30), 0.5 * kL));
      w.wire().free = false;
      w.prepare();
      w.step();  // finite: no error
      const std::size_t bad = n - 2;
      if (which == 0) w.grains().vel[bad].y() = nan;
      if (which == 1) w.grains().pos[bad].x() = inf;
      if (which == 2) w.grains().angMom[bad].z() = -inf;
      try {
        w.step();
        ADD_FAILURE() << "no error for n = " << n << ", entry " << which;
      } catch (const dem::SimulationError& e) {
        EXPECT_NE(std::string(e.what()).find("grain " + std::to_string(bad) + " has a non-finite"),
                  std::string::npos)
            << e.what();
      }
    }
  }
}
