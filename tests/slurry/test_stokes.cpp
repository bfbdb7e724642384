// Stokes drag/torque coefficients and the Couette flow along the wire (MODEL.md 8).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kerf/slurry/stokes.hpp"

namespace {
using kerf::Vec2;
using kerf::Vec3;
using namespace kerf::slurry;
constexpr double kPi = std::numbers::pi;

TEST(Stokes, DragCoefficientGivesStokesSettlingVelocity) {
  // Independent check through Stokes' settling law: a sphere of density rho_p in a fluid of
  // density rho_f sinks at v = 2/9 (rho_p - rho_f) g R^2 / eta, where the drag c v balances
  // the buoyant weight 4/3 pi R^3 (rho_p - rho_f) g.
  const double eta = 0.1, R = 4e-6, drho = 3210.0 - 1100.0, g = 9.81;
  const double weight = 4.0 / 3.0 * kPi * R * R * R * drho * g;
  const double vSettle = 2.0 / 9.0 * drho * g * R * R / eta;
  EXPECT_NEAR(weight / dragCoefficient(eta, R), vSettle, 1e-14 * vSettle);  // round-off only
  EXPECT_NEAR(dragCoefficient(0.1, 5e-6), 9.42477796076938e-6, 1e-20);
}

TEST(Stokes, RotationalDragCoefficient) {
  // Torque on a sphere turning at omega in a fluid at rest: M = 8 pi eta R^3 omega
  // (Lamb, Hydrodynamics, art. 334). eta = 0.1, R = 5 um: 8 pi * 0.1 * 1.25e-16.
  EXPECT_NEAR(rotationalDragCoefficient(0.1, 5e-6), 3.141592653589793e-16, 1e-30);
  // Cubic in R: doubling R multiplies it by 8.
  EXPECT_NEAR(rotationalDragCoefficient(0.2, 6e-6) / rotationalDragCoefficient(0.2, 3e-6), 8.0,
              1e-14);
}

TEST(Couette, LinearProfileFromWireToIngot) {
  const double h = 12e-6, vw = 5.0;
  EXPECT_EQ(couetteVelocity(0.0, h, vw), Vec3(0, 0, 5.0));    // no slip at the wire
  EXPECT_NEAR(couetteVelocity(h, h, vw).norm(), 0.0, 1e-15);  // no slip at the ingot
  EXPECT_NEAR(couetteVelocity(0.25 * h, h, vw).z(), 3.75, 1e-14);
  EXPECT_NEAR(couetteVelocity(0.5 * h, h, vw).z(), 2.5, 1e-14);
  // Linear: equal steps in s give equal steps in u.
  const double u1 = couetteVelocity(0.1 * h, h, vw).z(), u2 = couetteVelocity(0.3 * h, h, vw).z(),
               u3 = couetteVelocity(0.5 * h, h, vw).z();
  EXPECT_NEAR(u2 - u1, u3 - u2, 1e-14);
  // Clamped: inside the wire it moves with the wire, beyond the ingot it is at rest.
  EXPECT_EQ(couetteVelocity(-3e-6, h, vw), Vec3(0, 0, 5.0));
  EXPECT_EQ(couetteVelocity(2.0 * h, h, vw), Vec3::Zero());
  // Only along z, and it follows the sign of the wire speed.
  EXPECT_NEAR(couetteVelocity(0.25 * h, h, -8.0).z(), -6.0, 1e-14);
  EXPECT_EQ(couetteVelocity(0.25 * h, h, vw).head<2>(), Vec2::Zero());
}

TEST(Couette, FluidRotationIsHalfTheFiniteDifferenceVorticity) {
  // Concentric gap: u(x, y) = couetteVelocity(|p| - r_w, h, v_w) z-hat. The rotation rate of
  // the fluid is curl(u)/2 with curl = (du_z/dy, -du_z/dx, 0), taken by central differences.
  const double rw = 70e-6, h = 15e-6;
  for (double vw : {5.0, -12.0}) {
    for (double angle = 0.1; angle < 2.0 * kPi; angle += 0.7) {
      const Vec2 er(std::cos(angle), std::sin(angle));
      const Vec2 p = (rw + 0.4 * h) * er;
      const auto uz = [&](const Vec2& q) { return couetteVelocity(q.norm() - rw, h, vw).z(); };
      const double d = 1e-3 * h;
      const double dudx = (uz(p + Vec2(d, 0)) - uz(p - Vec2(d, 0))) / (2 * d);
      const double dudy = (uz(p + Vec2(0, d)) - uz(p - Vec2(0, d))) / (2 * d);
      const Vec3 halfCurl(0.5 * dudy, -0.5 * dudx, 0.0);
      const Vec3 omega = fluidRotation(er, h, vw, false);
      // u_z is linear in r, and r(x, y) has curvature 1/r: central differences err by
      // O((d/r)^2) relative ~ 1e-10, plus cancellation eps * |u| / (d |du/dr|) ~ 1e-12.
      EXPECT_LT((omega - halfCurl).norm(), 1e-8 * halfCurl.norm()) << "angle " << angle;
      EXPECT_NEAR(omega.norm(), std::abs(vw) / (2 * h), 1e-9 * std::abs(vw) / h);
      // The literal shear-rate vector: same direction, magnitude gamma_dot = |v_w| / h.
      const Vec3 literal = fluidRotation(er, h, vw, true);
      EXPECT_LT((literal - 2.0 * omega).norm(), 1e-12 * literal.norm());
      EXPECT_NEAR(literal.norm(), std::abs(vw) / h, 1e-9 * std::abs(vw) / h);
    }
  }
  // Sign, by hand: wire moving +z, grain at +x: u_z falls with x, so omega_y = -1/2 du_z/dx
  // > 0 (the grain's wire side is dragged along +z faster than its ingot side).
  EXPECT_GT(fluidRotation(Vec2(1, 0), h, 5.0, false).y(), 0.0);
}

}  // namespace
