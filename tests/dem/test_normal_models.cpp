// The normal contact sub-models (MODEL.md 1) against closed forms: the Nassauer & Kuna
// (2013) kernel on analytic sphere caps and flat punches, its local stiffness, its
// round-off guards, the volumetric kernel, the law names and the time step.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <tuple>

#include "common/impact.hpp"
#include "kerf/dem/contact_law.hpp"

using namespace kerf;
using namespace kerf::dem;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kEstar = 150e9;  // a typical E* [Pa]

// Exact spherical cap of a sphere of radius R cut at depth delta: V, whole S (dome and
// flat disc), delta, and the loop area A_c (the disc).
struct Cap {
  double volume, surface, depth, area;
};
Cap sphereCap(double R, double delta) {
  const double a2 = 2.0 * R * delta - delta * delta;
  return {kPi * delta * delta * (3.0 * R - delta) / 3.0, 2.0 * kPi * R * delta + kPi * a2, delta,
          kPi * a2};
}
double hertz(double R, double delta) {
  return 4.0 / 3.0 * kEstar * std::sqrt(R) * std::pow(delta, 1.5);
}
}  // namespace

TEST(NassauerKuna, CoefficientAtTheSphereAndPunchShapeFactors) {
  // The model specification quotes k(4) = 0.7523 and k(2) = 1.1286 (4 digits; MODEL.md 1
  // gives 1.1284); the fit's own values are k(4) = 0.752253 = (4/3)/sqrt(pi) and
  // k(2) = 1.128379 = 2/sqrt(pi), both to 1e-6: the fit reproduces Hertz and the punch.
  // (1.1286 is 2e-4 off; the 4-digit quote only.)
  EXPECT_NEAR(nassauerKunaCoefficient(4.0), 0.7523, 1e-4);
  EXPECT_NEAR(nassauerKunaCoefficient(4.0) * std::sqrt(kPi), 4.0 / 3.0, 1e-6);
  EXPECT_NEAR(nassauerKunaCoefficient(2.0), 1.1286, 3e-4);
  EXPECT_NEAR(nassauerKunaCoefficient(2.0) * std::sqrt(kPi), 2.0, 1e-6);
}

TEST(NassauerKuna, SphereCapGivesHertz) {
  // The analytic cap: x = 3 (4R - delta) / (3R - delta) -> 4, F -> (4/3) E* sqrt(R)
  // delta^1.5, k_eff = 1.5 F / delta. At delta / R = 1e-6 the finite-depth terms are
  // ~1e-6 relative, the fit's own error 3e-7: 1e-5 leaves room for both.
  const double R = 5e-6;
  for (double rel : {1e-6, 1e-5}) {
    const double delta = rel * R;
    const Cap c = sphereCap(R, delta);
    EXPECT_NEAR(c.depth * c.surface / c.volume, 4.0, 4.0 * 10 * rel);
    const NormalResponse r = nassauerKunaNormal(c.volume, c.surface, c.depth, c.area, kEstar);
    EXPECT_NEAR(r.elastic, hertz(R, delta), 10 * rel * hertz(R, delta));
    EXPECT_NEAR(r.stiffness, 1.5 * r.elastic / delta, 10 * rel * r.stiffness);
    // ... and the Hertz stiffness 2 E* sqrt(R delta).
    EXPECT_NEAR(r.stiffness, 2.0 * kEstar * std::sqrt(R * delta), 10 * rel * r.stiffness);
  }
  // A deeper cap (delta = R/100) still within 0.5 %: x = 4.003, V = pi R delta^2 (1 - delta/3R).
  const Cap c = sphereCap(R, 0.01 * R);
  const NormalResponse r = nassauerKunaNormal(c.volume, c.surface, c.depth, c.area, kEstar);
  EXPECT_NEAR(r.elastic, hertz(R, 0.01 * R), 5e-3 * hertz(R, 0.01 * R));
}

TEST(NassauerKuna, FlatPunchGivesTwoEaDelta) {
  // Circular punch of radius a pressed delta: V = pi a^2 delta, S = 2 pi a^2 + 2 pi a delta,
  // x = 2 + 2 delta / a -> 2, F -> 2 E* a delta, k_eff = F / delta (linear spring). At
  // delta / a = 1e-7 the x - 2 term shifts F by 0.3 x 2e-7: 1e-6 covers it and the fit.
  const double a = 4e-6, delta = 1e-7 * a;
  const double V = kPi * a * a * delta, S = 2.0 * kPi * a * a + 2.0 * kPi * a * delta;
  EXPECT_NEAR(delta * S / V, 2.0, 1e-6);
  const NormalResponse r = nassauerKunaNormal(V, S, delta, kPi * a * a, kEstar);
  EXPECT_NEAR(r.elastic, 2.0 * kEstar * a * delta, 1e-6 * r.elastic);
  EXPECT_NEAR(r.stiffness, r.elastic / delta, 1e-6 * r.stiffness);
}

TEST(NassauerKuna, LocalStiffnessMatchesTheDerivativeForSelfSimilarOverlaps) {
  // A cone of half-angle alpha (tip first): V = pi t^2 delta^3 / 3, S = pi t^2 delta^2 +
  // pi t delta^2 / cos(alpha) (t = tan alpha), A_c = pi t^2 delta^2. x is constant, so
  // k_eff must equal the central difference of F(delta) to its truncation error (~h^2).
  const double t = std::tan(1.2), cs = std::cos(1.2);
  auto F = [&](double d) {
    const double V = kPi * t * t * d * d * d / 3.0;
    const double S = kPi * t * t * d * d + kPi * t * d * d / cs;
    return nassauerKunaNormal(V, S, d, kPi * t * t * d * d, kEstar);
  };
  const double d = 1e-7, h = 1e-4 * d;
  const double numeric = (F(d + h).elastic - F(d - h).elastic) / (2.0 * h);
  EXPECT_NEAR(F(d).stiffness, numeric, 1e-6 * numeric);
  // F ~ delta^2 for a cone: k_eff = 2 F / delta.
  EXPECT_NEAR(F(d).stiffness, 2.0 * F(d).elastic / d, 1e-12 * F(d).stiffness);
}

TEST(NassauerKuna, DegenerateInputsGiveFiniteForces) {
  // No overlap: nothing. V > 0 with a zero, negative, absurdly small or NaN depth or
  // surface (round-off of a sliver): a finite, positive force and stiffness, from the
  // convex bounds delta S >= 2V and S^3 >= 36 pi V^2.
  EXPECT_EQ(nassauerKunaNormal(0.0, 0.0, 0.0, 0.0, kEstar).elastic, 0.0);
  EXPECT_EQ(nassauerKunaNormal(0.0, 1e-12, 1e-6, 1e-12, kEstar).stiffness, 0.0);
  EXPECT_EQ(nassauerKunaNormal(-1e-20, 1e-12, 1e-6, 1e-12, kEstar).elastic, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(nassauerKunaNormal(nan, 1e-12, 1e-6, 1e-12, kEstar).elastic, 0.0);
  const double V = 1e-21;
  for (const auto& [S, d, A] :
       {std::tuple{0.0, 0.0, 0.0}, std::tuple{1e-12, 0.0, 1e-12}, std::tuple{0.0, 1e-7, 1e-12},
        std::tuple{nan, nan, 0.0}, std::tuple{1e-12, 1e-30, 1e-12}, std::tuple{1e-300, 0.0, nan},
        std::tuple{-1e-12, -1e-7, -1e-12}}) {
    const NormalResponse r = nassauerKunaNormal(V, S, d, A, kEstar);
    EXPECT_TRUE(std::isfinite(r.elastic) && std::isfinite(r.stiffness)) << S << " " << d;
    EXPECT_GT(r.elastic, 0.0);
    EXPECT_GT(r.stiffness, 0.0);
  }
  // V so small that V^2 underflows (< 1e-154 m^3, never a real overlap): no force, no NaN.
  const NormalResponse tiny = nassauerKunaNormal(1e-170, 0.0, 0.0, 0.0, kEstar);
  EXPECT_EQ(tiny.elastic, 0.0);
  EXPECT_EQ(tiny.stiffness, 0.0);
  // Valid inputs (x >= 2) are never touched by the guards: the punch is at the bound.
  const double a = 1e-6, delta = 1e-9;
  const NormalResponse punch =
      nassauerKunaNormal(kPi * a * a * delta, 2.0 * kPi * a * a, delta, kPi * a * a, kEstar);
  EXPECT_DOUBLE_EQ(punch.elastic,
                   nassauerKunaCoefficient(2.0) * kEstar * std::sqrt(kPi * a * a * delta * delta));
}

TEST(Volumetric, ForceAndStiffnessAreTheEarlierLaw) {
  const NormalResponse r = volumetricNormal(2e-18, 3e-12, kEstar, 4e-6);
  EXPECT_EQ(r.elastic, kEstar * 2e-18 / 4e-6);
  EXPECT_EQ(r.stiffness, kEstar * 3e-12 / 4e-6);
  geom::ContactGeometry g;
  g.volume = 2e-18;
  g.area = 3e-12;
  g.surface = 7e-12;
  g.depth = 1e-6;
  EXPECT_EQ(normalResponse(NormalLaw::Volumetric, g, kEstar, 4e-6).elastic, r.elastic);
  EXPECT_EQ(normalResponse(NormalLaw::NassauerKuna, g, kEstar, 4e-6).elastic,
            nassauerKunaNormal(2e-18, 7e-12, 1e-6, 3e-12, kEstar).elastic);
}

TEST(NormalLawNames, RoundTripAndRejectUnknown) {
  for (NormalLaw law : {NormalLaw::NassauerKuna, NormalLaw::Volumetric})
    EXPECT_EQ(parseNormalLaw(normalLawName(law)), law);
  EXPECT_EQ(normalLawName(NormalLaw::NassauerKuna), "nassauer_kuna");
  EXPECT_EQ(normalLawName(NormalLaw::Volumetric), "volumetric");
  EXPECT_THROW(parseNormalLaw("hertz"), std::invalid_argument);
  EXPECT_THROW(parseNormalLaw(""), std::invalid_argument);
  EXPECT_THROW(parseNormalLaw("Volumetric"), std::invalid_argument);
}

TEST(ContactTimeStep, VolumetricUnchangedBitForBit) {
  // The expression dt = C sqrt(m / (E* L_c)) of the earlier code, evaluated the same way.
  for (const auto& [m, e, lc, c] :
       {std::tuple{3.2e-12, 1.9e11, 6.2e-6, 0.1}, std::tuple{1e-15, 7.7e9, 3.3e-7, 0.02}}) {
    const double old = c * std::sqrt(m / (e * lc));
    EXPECT_EQ(contactTimeStep(NormalLaw::Volumetric, m, e, lc, c), old);
  }
}

TEST(ContactTimeStep, NassauerKunaUsesTheStiffnessAtOnePercentOverlap) {
  // Hertz sphere R = L_c pressed until V = pi R delta^2 is 1 % of (4/3) pi R^3: the law's
  // k_ref = 1.5 k(4) E* sqrt(pi R delta_ref) ~ 0.680 E* R.
  const double m = 3.2e-12, lc = 6.2e-6, c = 0.1;
  const double dRef = lc * std::sqrt(0.04 / 3.0);
  EXPECT_NEAR(kPi * lc * dRef * dRef, 0.01 * 4.0 / 3.0 * kPi * lc * lc * lc, 1e-12 * lc * lc * lc);
  const double kRef = referenceStiffness(NormalLaw::NassauerKuna, kEstar, lc);
  EXPECT_NEAR(kRef, 0.6796 * kEstar * lc, 1e-4 * kEstar * lc);
  const Cap cap = sphereCap(lc, dRef);
  const double kCap =
      nassauerKunaNormal(cap.volume, cap.surface, cap.depth, cap.area, kEstar).stiffness;
  // The reference cap is 11.5 % of R deep: its exact k_eff lies 3.7 % below the Hertz
  // (small-depth) value the time step uses, so 5 %.
  EXPECT_NEAR(kRef, kCap, 0.05 * kCap);
  EXPECT_DOUBLE_EQ(contactTimeStep(NormalLaw::NassauerKuna, m, kEstar, lc, c),
                   c * std::sqrt(m / kRef));
  // Softer reference than E* L_c: the step is longer by 1/sqrt(0.68) = 1.21.
  EXPECT_NEAR(contactTimeStep(NormalLaw::NassauerKuna, m, kEstar, lc, c) /
                  contactTimeStep(NormalLaw::Volumetric, m, kEstar, lc, c),
              1.0 / std::sqrt(0.6796), 1e-3);
}

TEST(ContactForceComposition, DashpotAndTangentialSpringUseTheLawsStiffness) {
  // The shared parts of contactForce are scaled by whichever law's k_eff: the dashpot
  // -2 zeta sqrt(m k_eff) v_n and the tangential spring 0.8 k_eff.
  geom::ContactGeometry g;
  g.overlapping = true;
  g.volume = 1e-19;
  g.area = 2e-12;
  g.surface = 4.5e-12;
  g.depth = 1e-7;
  g.normal = Vec3::UnitY();
  PairProperties pp{kEstar, 0.3, 0.2};
  const double lc = 5e-6, meff = 1e-12, dt = 1e-10;
  for (NormalLaw law : {NormalLaw::NassauerKuna, NormalLaw::Volumetric}) {
    const NormalResponse nr = normalResponse(law, g, kEstar, lc);
    Vec3 spring = Vec3::Zero();
    const Vec3 vRel(1e-4, -0.01, 0.0);  // approaching, slow slip in x: stays stuck
    const ContactForce f = contactForce(g, vRel, pp, ContactModel{law}, lc, meff, dt, spring);
    EXPECT_EQ(f.elastic, nr.elastic);
    EXPECT_EQ(f.stiffness, nr.stiffness);
    EXPECT_NEAR(f.normal, nr.elastic + 2.0 * 0.2 * std::sqrt(meff * nr.stiffness) * 0.01,
                1e-12 * f.normal);
    EXPECT_NEAR(f.onB.x(), -kTangentialStiffnessRatio * nr.stiffness * 1e-4 * dt,
                1e-12 * std::abs(f.onB.x()));
  }
}

namespace {
// Head-on impact of a sphere (radius R, SiC density) on a fixed half-space at speed v0, by
// velocity Verlet through contactForce with the analytic cap as the overlap (viaLaw), or
// through the closed-form Hertz spring (4/3) E* sqrt(R) delta^1.5 with the same dashpot
// -2 zeta sqrt(m k) v_n, k = 2 E* sqrt(R delta) (the independent reference). Returns the
// rebound speed over v0.
double sphereImpactRestitution(double e, double v0, bool viaLaw) {
  const double R = 5e-6, m = 3210.0 * 4.0 / 3.0 * kPi * R * R * R;
  const PairProperties pp{kEstar, 0.0, dampingRatioFromRestitution(e)};
  // Hertz contact time 2.87 (m^2 / (R E*^2 v0))^(1/5); 4000 steps over it.
  const double dt = 2.87 * std::pow(m * m / (R * kEstar * kEstar * v0), 0.2) / 4000.0;
  auto accel = [&](double d, double v) {  // d: indentation, v = d(delta)/dt
    if (d <= 0.0) return 0.0;
    if (!viaLaw) {
      const double k = 2.0 * kEstar * std::sqrt(R * d);
      return -(hertz(R, d) + 2.0 * pp.dampingRatio * std::sqrt(m * k) * v) / m;
    }
    const Cap c = sphereCap(R, d);
    geom::ContactGeometry g;
    g.overlapping = true;
    g.volume = c.volume;
    g.surface = c.surface;
    g.depth = c.depth;
    g.area = c.area;
    g.normal = Vec3::UnitZ();  // from the sphere (A) into the half-space (B)
    Vec3 spring = Vec3::Zero();
    const ContactForce f = contactForce(g, Vec3(0, 0, -v), pp, ContactModel{}, R, m, dt, spring);
    return -f.normal / m;
  };
  return kerf::testing::impactRestitution(accel, v0, dt, 100000);
}
}  // namespace

TEST(NassauerKuna, HertzianImpactRestitutionIsSpeedIndependentButNotE) {
  // MODEL.md 1's zeta(e) is the linear spring's. With the law's k_eff ~ delta^(1/2) on a
  // sphere, the dashpot -2 zeta sqrt(m k_eff) v_n is Tsuji et al.'s (1992) Hertzian form:
  // its restitution does not depend on the impact speed, but it is not e (lower here, the
  // pull near the end of the contact is not clamped). Face-on-face contacts are linear and
  // give e itself (ContactPhysics.NormalImpactRestitutionMatchesSetValue). Measured, and the
  // independent Hertz reference agrees: e = 0.3, 0.5, 0.8 -> 0.262, 0.466, 0.783.
  const double expected[] = {0.262, 0.466, 0.783};
  int i = 0;
  for (double e : {0.3, 0.5, 0.8}) {
    const double slow = sphereImpactRestitution(e, 0.05, true);
    const double fast = sphereImpactRestitution(e, 1.0, true);
    const double ref = sphereImpactRestitution(e, 0.2, false);
    // Speed: max delta / R grows from 1e-4 to 1e-3, where the cap deviates from Hertz by
    // ~delta / 6R: 1e-3.
    EXPECT_NEAR(slow, fast, 1e-3) << "e = " << e;
    // The law on the cap is Hertz to ~1e-4 at these depths; 2e-3 also covers the
    // O(dt^2) integration error, which differs little between the two.
    EXPECT_NEAR(fast, ref, 2e-3) << "e = " << e;
    EXPECT_NEAR(fast, expected[i++], 2e-3) << "e = " << e;
  }
  // No damping: the elastic law on the cap gives back the energy (1-D, conservative).
  EXPECT_NEAR(sphereImpactRestitution(1.0, 0.2, true), 1.0, 1e-4);
}
