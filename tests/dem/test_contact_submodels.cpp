// The damping and tangential sub-models of the contact law (MODEL.md 1, `contact.damping`,
// `contact.tangential`) on their own, and their name tables: the viscous dashpot restitutes
// the e it was tuned for on a linear spring, "none" gives the energy back; the tangential
// spring sticks, caps at Coulomb and turns with the contact frame, "none" is frictionless.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "common/impact.hpp"
#include "kerf/dem/contact_law.hpp"

using namespace kerf;
using namespace kerf::dem;

namespace {
// 1-D head-on impact on a linear spring k (the face-on-face contact of both normal laws) at
// speed v0, by velocity Verlet with the damping of `model` evaluated at the half-step
// velocity, as the DEM step does. Returns the rebound speed over v0.
double linearImpactRestitution(DampingModel model, double e) {
  const double m = 1e-12, k = 1e4, v0 = 0.1;
  const double zeta = dampingRatioFromRestitution(e);
  const double dt = std::numbers::pi * std::sqrt(m / k) / 20000.0;  // 20000 steps a contact
  auto accel = [&](double x, double v) {  // x: overlap, v = dx/dt (> 0 approaching)
    if (x <= 0.0) return 0.0;
    return -(k * x + dampingForce(model, zeta, m, k, -v)) / m;  // v_n = -v separating
  };
  return kerf::testing::impactRestitution(accel, v0, dt, 200000);
}
}  // namespace

TEST(DampingModels, ViscousIsMinusTwoZetaSqrtMkTimesTheNormalVelocity) {
  // The kernel's closed form (MODEL.md 1); approaching (v_n < 0) it pushes the bodies apart.
  const double zeta = 0.2, m = 2e-12, k = 3e5;
  EXPECT_DOUBLE_EQ(viscousDamping(zeta, m, k, -0.01), 2.0 * zeta * std::sqrt(m * k) * 0.01);
  EXPECT_LT(viscousDamping(zeta, m, k, 0.01), 0.0);  // separating: it pulls
  EXPECT_EQ(dampingForce(DampingModel::None, zeta, m, k, -0.01), 0.0);
  EXPECT_EQ(dampingForce(DampingModel::Viscous, zeta, m, k, -0.01),
            viscousDamping(zeta, m, k, -0.01));
}

TEST(DampingModels, ViscousRestitutesTheSetCoefficientOnALinearSpring) {
  // zeta(e) = -ln e / sqrt(pi^2 + ln^2 e) is the linear spring-dashpot's exact restitution
  // e (no clamp: the contact ends when the overlap does). 1e-3: the O(dt) error of the
  // half-step velocity in the dashpot at 20000 steps a contact (measured below 3e-4).
  for (double e : {0.3, 0.5, 0.8, 0.95})
    EXPECT_NEAR(linearImpactRestitution(DampingModel::Viscous, e), e, 1e-3) << "e = " << e;
}

TEST(DampingModels, NoneGivesTheEnergyBackWhateverTheRestitution) {
  // Elastic: velocity Verlet on a linear spring conserves the energy to O(dt^2) ~ 1e-8.
  for (double e : {0.3, 0.8})
    EXPECT_NEAR(linearImpactRestitution(DampingModel::None, e), 1.0, 1e-6) << "e = " << e;
}

TEST(TangentialModels, SpringSticksBelowTheCoulombLimit) {
  // Slow slip from no history: spring = vt dt, force -0.8 k_eff spring, below mu F_n.
  const Vec3 n = Vec3::UnitY(), vt(1e-4, 0.0, -2e-4);
  const double k = 1e5, mu = 0.3, fn = 1e-3, dt = 1e-9;
  Vec3 spring = Vec3::Zero();
  const Vec3 ft = springTangential(n, vt, k, mu, fn, dt, spring);
  EXPECT_EQ(spring, Vec3(vt * dt));
  EXPECT_EQ(ft, Vec3(-kTangentialStiffnessRatio * k * spring));
  EXPECT_LT(ft.norm(), mu * fn);
  // A second step adds the slip again: the history accumulates.
  const Vec3 ft2 = springTangential(n, vt, k, mu, fn, dt, spring);
  EXPECT_NEAR((ft2 - 2.0 * ft).norm(), 0.0, 1e-15 * ft2.norm());  // round-off only
}

TEST(TangentialModels, SpringIsCappedAtCoulombAndKeepsAHistoryThatMatchesTheCap) {
  const Vec3 n = Vec3::UnitZ(), vt(0.5, -0.2, 0.0);  // fast slip: sliding at once
  const double k = 1e5, mu = 0.3, dt = 1e-7;
  for (double fn : {1e-3, -2e-4}) {  // the cap takes |F_n|: also a pull at the contact's end
    Vec3 spring = Vec3::Zero();
    const Vec3 ft = springTangential(n, vt, k, mu, fn, dt, spring);
    // 1e-15: rounding of the rescaling ftMax / |ft| only.
    EXPECT_NEAR(ft.norm(), mu * std::abs(fn), 1e-15 * mu * std::abs(fn)) << fn;
    EXPECT_NEAR(ft.normalized().dot(-vt.normalized()), 1.0, 1e-15) << fn;  // opposes the slip
    EXPECT_NEAR((spring + ft / (kTangentialStiffnessRatio * k)).norm(), 0.0, 1e-15 * spring.norm())
        << fn;
  }
  // No friction: no force and no history.
  Vec3 spring(1e-9, 0.0, 0.0);
  EXPECT_EQ(springTangential(n, vt, k, 0.0, 1e-3, dt, spring).norm(), 0.0);
  EXPECT_EQ(spring.norm(), 0.0);
}

TEST(TangentialModels, SpringTurnsWithTheContactFrameKeepingItsLength) {
  // History along x in the plane of n = y; the normal turns by 0.3 rad about z. The history
  // is projected into the new tangent plane and rescaled to its old length: it becomes the
  // in-plane direction (cos, sin, 0). No slip, no cap.
  const double th = 0.3, s = 2e-9, k = 1e5;
  const Vec3 n(-std::sin(th), std::cos(th), 0.0);
  Vec3 spring(s, 0.0, 0.0);
  const Vec3 ft = springTangential(n, Vec3::Zero(), k, 1.0, 1.0, 1e-9, spring);
  // 1e-15 relative: the projection and rescaling of a 3-vector round to a few ulp.
  EXPECT_NEAR(spring.norm(), s, 1e-15 * s);
  EXPECT_NEAR(spring.dot(n), 0.0, 1e-15 * s);
  EXPECT_NEAR((spring - s * Vec3(std::cos(th), std::sin(th), 0.0)).norm(), 0.0, 1e-15 * s);
  EXPECT_EQ(ft, Vec3(-kTangentialStiffnessRatio * k * spring));
}

TEST(TangentialModels, AxialSplitHoldsAcrossTheWireWhileSlidingAlongIt) {
  // Normal +x; the wire slides along z (1 m/s for 1 us: a 1 um slip, far past the cap) while
  // a small spring across it (y, 1 nm) stays below the cap. The spring model spends the
  // cap on the resultant, so the y force is what is left of mu F_n in that direction
  // (nearly nothing); the split caps z alone and keeps the whole elastic y force.
  const Vec3 n = Vec3::UnitX();
  const double k = 1e5, mu = 0.3, fn = 1e-3, dt = 1e-6, kt = kTangentialStiffnessRatio * k;
  const Vec3 vt(0.0, 0.0, 1.0);
  Vec3 plain(0.0, 1e-9, 0.0), split = plain;
  const Vec3 fPlain = springTangential(n, vt, k, mu, fn, dt, plain);
  const Vec3 fSplit = axialSplitTangential(n, vt, k, mu, fn, dt, split);
  // Plain: |f| = mu F_n along the spring (1e-9 y + 1e-6 z): y share 1e-3 of it.
  EXPECT_NEAR(fPlain.norm(), mu * fn, 1e-15);
  EXPECT_LT(std::abs(fPlain.y()), 1e-3 * mu * fn * 1.01);
  // Split: z at the cap, y the elastic -k_t 1 nm (8e-5 N, below the 3e-4 N cap); round-off.
  EXPECT_NEAR(fSplit.z(), -mu * fn, 1e-18);
  EXPECT_NEAR(fSplit.y(), -kt * 1e-9, 1e-18);
  EXPECT_EQ(fSplit.x(), 0.0);
  // The history matches the capped force, as for the spring.
  EXPECT_NEAR((split + fSplit / kt).norm(), 0.0, 1e-21);
  // A normal along z has no axis to split by: the plain spring's answer.
  Vec3 a(1e-9, 0.0, 0.0), b = a;
  EXPECT_EQ(axialSplitTangential(Vec3::UnitZ(), Vec3(0.5, 0.1, 0.0), k, mu, fn, dt, a),
            springTangential(Vec3::UnitZ(), Vec3(0.5, 0.1, 0.0), k, mu, fn, dt, b));
}

TEST(TangentialModels, NoneIsFrictionlessAndClearsTheHistory) {
  Vec3 spring(1e-9, 2e-9, 0.0);
  const Vec3 ft = tangentialForce(TangentialModel::None, Vec3::UnitZ(), Vec3(0.5, 0.1, 0.0), 1e5,
                                  0.3, 1e-3, 1e-7, spring);
  EXPECT_EQ(ft, Vec3::Zero());
  EXPECT_EQ(spring, Vec3::Zero());
}

TEST(ContactModelComposition, ElasticFrictionlessContactIsTheNormalLawAlone) {
  geom::ContactGeometry g;
  g.overlapping = true;
  g.volume = 1e-19;
  g.area = 2e-12;
  g.surface = 4.5e-12;
  g.depth = 1e-7;
  g.normal = Vec3(0.0, 0.6, 0.8);
  const PairProperties pp{150e9, 0.3, 0.2};
  for (NormalLaw law : {NormalLaw::NassauerKuna, NormalLaw::Volumetric}) {
    const NormalResponse nr = normalResponse(law, g, pp.effectiveModulus, 5e-6);
    Vec3 spring(1e-9, 0.0, 0.0);
    const ContactForce f = contactForce(
        g, Vec3(0.3, -0.2, 0.05), pp, ContactModel{law, DampingModel::None, TangentialModel::None},
        5e-6, 1e-12, 1e-10, spring);
    EXPECT_EQ(f.normal, nr.elastic);
    EXPECT_EQ(f.onB, Vec3(nr.elastic * g.normal));
    EXPECT_EQ(spring, Vec3::Zero());
    // The defaults are the viscous dashpot and the spring: the same law, more force.
    Vec3 spring2 = Vec3::Zero();
    const ContactForce d =
        contactForce(g, Vec3(0.3, -0.2, 0.05), pp, ContactModel{law}, 5e-6, 1e-12, 1e-10, spring2);
    EXPECT_GT(d.normal, f.normal);                         // approaching: the dashpot adds
    EXPECT_GT((d.onB - d.normal * g.normal).norm(), 0.0);  // and friction acts
  }
}

TEST(ContactModelNames, EveryTableRoundTripsAndUnknownNamesListTheAllowedOnes) {
  for (const auto& m : kNormalModels) EXPECT_EQ(parseNormalLaw(m.name), m.model);
  for (const auto& m : kDampingModels) {
    EXPECT_EQ(parseDampingModel(m.name), m.model);
    EXPECT_EQ(dampingModelName(m.model), m.name);
  }
  for (const auto& m : kTangentialModels) {
    EXPECT_EQ(parseTangentialModel(m.name), m.model);
    EXPECT_EQ(tangentialModelName(m.model), m.name);
  }
  EXPECT_EQ(modelNames(kDampingModels), (std::vector<std::string>{"viscous", "none"}));
  EXPECT_EQ(modelNames(kTangentialModels),
            (std::vector<std::string>{"spring", "none", "axial_split"}));
  EXPECT_EQ(modelNames(kNormalModels), (std::vector<std::string>{"nassauer_kuna", "volumetric"}));
  try {
    parseDampingModel("hertzian");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "unknown contact damping model \"hertzian\" (expected \"viscous\" or \"none\")");
  }
  EXPECT_THROW(parseTangentialModel("mindlin"), std::invalid_argument);
  EXPECT_THROW(dampingModelName(static_cast<DampingModel>(7)), std::invalid_argument);
}
