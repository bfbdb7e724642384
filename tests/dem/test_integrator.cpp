// Rigid-body kernels of the velocity-Verlet step (src/kerf/dem/integrator.hpp): torque-free
// rotation by the Dullweber-Reich-Leimkuhler splitting, implicit Stokes kicks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "kerf/dem/integrator.hpp"

namespace {
using kerf::Quat;
using kerf::Vec3;
using namespace kerf::dem;

constexpr double kPi = std::numbers::pi;

struct FreeRun {
  double maxRelEnergyErr = 0.0;       // max over the run of |E - E0| / E0
  double maxRelEnergyErrFirst = 0.0;  // ... over the first fifth of the steps
  double maxRelEnergyErrLast = 0.0;   // ... over the last fifth
  double maxOmega = 0.0;              // max |omega| seen
  double rotations = 0.0;             // integral of |omega| dt / 2 pi
  double maxRelBodyLErr = 0.0;        // max | |L_body| - |L| | / |L|
  Quat q = Quat::Identity();
  Vec3 angMom = Vec3::Zero();
};

// Torque-free motion: the kicks are the identity, so one step is rotateFree(h).
FreeRun runFree(Quat q, Vec3 angMom, const Vec3& inertia, double h, long steps) {
  FreeRun r;
  const double e0 = rotationalEnergy(q, angMom, inertia);
  const double l0 = angMom.norm();
  for (long i = 0; i < steps; ++i) {
    const double w = omegaWorld(q, angMom, inertia).norm();
    r.maxOmega = std::max(r.maxOmega, w);
    r.rotations += w * h / (2.0 * kPi);
    rotateFree(q, angMom, inertia, h);
    const double err = std::abs(rotationalEnergy(q, angMom, inertia) - e0) / e0;
    r.maxRelEnergyErr = std::max(r.maxRelEnergyErr, err);
    if (i < steps / 5) r.maxRelEnergyErrFirst = std::max(r.maxRelEnergyErrFirst, err);
    if (i >= steps - steps / 5) r.maxRelEnergyErrLast = std::max(r.maxRelEnergyErrLast, err);
    const double lb = (q.conjugate() * angMom).norm();
    r.maxRelBodyLErr = std::max(r.maxRelBodyLErr, std::abs(lb - l0) / l0);
  }
  r.q = q;
  r.angMom = angMom;
  return r;
}

// Energy bound of a second-order symplectic splitting: the scheme exactly conserves a modified
// Hamiltonian H + h^2 H2 + O(h^4), H2 made of double Poisson brackets of the T_k = L_k^2/2I_k
// with BCH weights 1/12 and 1/24; each bracket is of size omega^2 E. So |E - E0| / E0 stays
// below ~(h omega_max)^2 / 12 for all time, with no secular drift. (A first-order scheme
// drifts by O(h omega) per rotation instead.)
double splittingEnergyBound(double h, double omegaMax) {
  return (h * omegaMax) * (h * omegaMax) / 12.0;
}

TEST(RotateFree, AsymmetricBodyConservesEnergyAndAngularMomentum) {
  const Vec3 inertia(1.0, 2.0, 3.0);
  const Vec3 l0(1.0, 0.5, 2.0);  // generic: precession mixes all three axes
  const Quat q0(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  const double h = 0.01;
  const FreeRun r = runFree(q0, q0 * l0, inertia, h, 40000);
  ASSERT_GE(r.rotations, 50.0);
  // Observed: 3.9e-7 = 0.0026 (h omega_max)^2, i.e. 30x inside the bound.
  EXPECT_LT(r.maxRelEnergyErr, splittingEnergyBound(h, r.maxOmega));
  EXPECT_GT(r.maxRelEnergyErr, 0.0);  // it is a discrete scheme, not a copy of the input
  // No secular drift: the oscillation reaches its full size within the first 1/5 of the run
  // (~15 rotations) and does not grow; the 10 % allows for the quasi-periodic sampling.
  EXPECT_LT(r.maxRelEnergyErrLast, 1.1 * r.maxRelEnergyErrFirst);
  // World L is an invariant of the flow and is kept exactly; |L_body| differs from it only
  // by round-off of the quaternion rotation (a few ulp, no accumulation since L_body is
  // recomputed from q and L each step).
  EXPECT_EQ(r.angMom, q0 * l0);
  EXPECT_LT(r.maxRelBodyLErr, 1e-14);
  EXPECT_NEAR(r.q.norm(), 1.0, 1e-15);  // renormalised every step
}

TEST(RotateFree, RealisticGrainOverFiftyRotations) {
  // An F800 SiC grain (volume-equivalent d = 6.5 um, rho = 3210 kg/m^3) shaped like a
  // 2 x 1.4 x 1 box, spinning at the slurry's shear rate v_w / (2h) = 5 m/s / (2 * 10 um).
  const double d = 6.5e-6;
  const double mass = 3210.0 * kPi * d * d * d / 6.0;
  const double a = std::cbrt(kPi * d * d * d / 6.0 / (2.0 * 1.4 * 1.0));  // box unit length
  const double bx = 2.0 * a, by = 1.4 * a, bz = 1.0 * a;
  const Vec3 inertia(mass * (by * by + bz * bz) / 12.0, mass * (bx * bx + bz * bz) / 12.0,
                     mass * (bx * bx + by * by) / 12.0);
  const double omega = 2.5e5;
  const Vec3 lBody = inertia.cwiseProduct(Vec3(0.3, 0.8, 0.5).normalized() * omega);
  const Quat q0(Eigen::AngleAxisd(1.1, Vec3(-1, 0.3, 2).normalized()));
  const double h = 2.5e-8;  // h omega = 6e-3: ~1000 steps per turn
  const FreeRun r = runFree(q0, q0 * lBody, inertia, h, 60000);
  ASSERT_GE(r.rotations, 50.0);
  // Observed 1.0e-6 = 0.024 (h omega_max)^2 (this inertia set has a larger H2 than 1,2,3);
  // the bound is the same scheme argument in SI units: it is scale-free in h omega, so the
  // tiny magnitudes of I (1e-24 kg m^2) and L must not matter.
  EXPECT_LT(r.maxRelEnergyErr, splittingEnergyBound(h, r.maxOmega));
  EXPECT_LT(r.maxRelEnergyErrLast, 1.1 * r.maxRelEnergyErrFirst);
  EXPECT_EQ(r.angMom, q0 * lBody);
  EXPECT_LT(r.maxRelBodyLErr, 1e-14);
}

TEST(RotateFree, RoundOffDoesNotDriftAtTheContactTimeStep) {
  // At the DEM contact step (~1e-10 s here) h omega = 2.5e-5, so the scheme error is at most
  // (h omega)^2/12 = 5e-11 (observed 1.2e-11); over 10^6 steps the round-off of the
  // renormalised quaternion adds a random walk of ~ sqrt(N) * 1e-16 = 1e-13. A systematic
  // round-off drift of even 1e-16 per step would show as 1e-10.
  const Vec3 inertia(2.1e-24, 3.4e-24, 4.4e-24);
  const Vec3 lBody = inertia.cwiseProduct(Vec3(0.6, 0.2, 0.77) * 2.5e5);
  const Quat q0(Eigen::AngleAxisd(0.3, Vec3(0, 1, 1).normalized()));
  const FreeRun r = runFree(q0, q0 * lBody, inertia, 1.0e-10, 1000000);
  EXPECT_LT(r.maxRelEnergyErr, 1e-10);
}

TEST(RotateFree, SecondOrderConvergence) {
  const Vec3 inertia(1.0, 2.0, 3.0);
  const Vec3 l0(1.0, 0.5, 2.0);
  const double tEnd = 200.0;
  const FreeRun coarse = runFree(Quat::Identity(), l0, inertia, 0.02, 10000);
  const FreeRun fine = runFree(Quat::Identity(), l0, inertia, 0.01, 20000);
  ASSERT_NEAR(0.01 * 20000, tEnd, 1e-9);
  // The energy error is h^2 (H2(x(t)) - H2(x0)) + O(h^4) on the same trajectory, so its
  // maximum over [0, T] scales as h^2: ratio 4 up to the O(h^2) relative correction and the
  // sampling of the maximum (observed 3.999).
  const double ratio = coarse.maxRelEnergyErr / fine.maxRelEnergyErr;
  EXPECT_NEAR(ratio, 4.0, 0.2);
  // And the orientation: the h and h/2 runs end within O((h omega)^2 omega t) of each
  // other, 6e-4 * 240 * K (observed 8.5e-4 rad); a first-order scheme would differ by
  // O(h omega * omega t) ~ 5 rad.
  const double angle = coarse.q.angularDistance(fine.q);
  EXPECT_LT(angle, 0.01);
}

TEST(RotateFree, TimeReversible) {
  // The symmetric composition is its own inverse under L -> -L: forward N steps, reverse
  // the angular momentum, forward N steps returns to the start up to round-off.
  const Vec3 inertia(1.0, 2.0, 3.0);
  Quat q(Eigen::AngleAxisd(0.4, Vec3(1, -1, 2).normalized()));
  const Quat q0 = q;
  Vec3 l = q * Vec3(0.7, -1.2, 0.9);
  for (int i = 0; i < 5000; ++i) rotateFree(q, l, inertia, 0.05);
  l = -l;
  for (int i = 0; i < 5000; ++i) rotateFree(q, l, inertia, 0.05);
  // 10^4 steps of ~1e-15 round-off each (observed 5e-12: the error of the reversal is
  // amplified by the Lyapunov growth of the free rigid body over t = 250).
  EXPECT_LT(q.angularDistance(q0), 1e-10);
}

// Euler's equations near the intermediate axis (Landau & Lifshitz, Mechanics, section 37):
// for I1 < I2 < I3 and L^2 > 2 E I2, L_2 = const * sn(tau, k), tau = t * rate with
// rate = sqrt((I3 - I2)(L^2 - 2 E I1) / (I1 I2 I3)),
// k^2 = (I2 - I1)(2 E I3 - L^2) / ((I3 - I2)(L^2 - 2 E I1)).
// sn changes sign every 2 K(k), so L_2 flips every 2 K(k) / rate.
TEST(RotateFree, IntermediateAxisFlips) {
  const Vec3 inertia(1.0, 2.0, 3.0);
  const Vec3 lBody0(0.05, 1.0, 0.1);  // close to the intermediate axis, L^2 > 2 E I2
  const double l2 = lBody0.squaredNorm();
  const double e2 = lBody0.dot(lBody0.cwiseQuotient(inertia));  // 2E
  ASSERT_GT(l2, e2 * inertia.y());
  const double rate = std::sqrt((inertia.z() - inertia.y()) * (l2 - e2 * inertia.x()) /
                                (inertia.x() * inertia.y() * inertia.z()));
  const double k2 = (inertia.y() - inertia.x()) * (e2 * inertia.z() - l2) /
                    ((inertia.z() - inertia.y()) * (l2 - e2 * inertia.x()));
  const double halfPeriod = 2.0 * std::comp_ellint_1(std::sqrt(k2)) / rate;

  Quat q = Quat::Identity();
  Vec3 l = lBody0;
  const double h = 0.005;
  std::vector<double> flips;  // times where L_body,y changes sign
  double prev = lBody0.y();
  double minY = 0.0, maxY = 0.0;
  for (int i = 1; i <= 80000; ++i) {
    rotateFree(q, l, inertia, h);
    const double y = (q.conjugate() * l).y();
    minY = std::min(minY, y);
    maxY = std::max(maxY, y);
    if ((y < 0.0) != (prev < 0.0)) {
      flips.push_back(h * (i - 1 + prev / (prev - y)));  // linear interpolation of the zero
    }
    prev = y;
  }
  ASSERT_GE(flips.size(), 8u);
  // The flips are real reversals, from almost +|L| to almost -|L| (the axis turns over):
  const double lNorm = std::sqrt(l2);
  EXPECT_GT(maxY, 0.99 * lNorm);
  EXPECT_LT(minY, -0.99 * lNorm);
  // Spacing: the mean over all flips against 2K/rate. The scheme's period error is
  // O((h omega)^2) <= 1e-5 relative (h omega ~ 3e-3); near the separatrix the period also
  // depends on E as ln(1/k'), and the energy error ~1e-7 shifts it by far less.
  // Observed 2.6e-7.
  const double measured = (flips.back() - flips.front()) / static_cast<double>(flips.size() - 1);
  EXPECT_NEAR(measured / halfPeriod, 1.0, 1e-5);
}

// Near the major or minor axis the motion is a stable precession. The two invariants bound
// how far L_body can wander: with a_k = 1/I_k and L^2 = sum L_k^2, 2E = sum a_k L_k^2,
// near axis 3: L_3^2 >= L^2 - (2E - a_3 L^2) / (a_2 - a_3);
// near axis 1: L_1^2 >= L^2 - (a_1 L^2 - 2E) / (a_1 - a_2).
TEST(RotateFree, MajorAndMinorAxesAreStable) {
  const Vec3 inertia(1.0, 2.0, 3.0);
  const Vec3 a = inertia.cwiseInverse();
  for (int axis : {0, 2}) {
    Vec3 lBody(0.03, 0.04, 0.02);
    lBody[axis] = 1.0;
    const double l2 = lBody.squaredNorm();
    const double e2 = lBody.dot(lBody.cwiseProduct(a));
    const double minSq = axis == 2 ? l2 - (e2 - a.z() * l2) / (a.y() - a.z())
                                   : l2 - (a.x() * l2 - e2) / (a.x() - a.y());
    ASSERT_GT(minSq, 0.99 * l2);
    Quat q = Quat::Identity();
    Vec3 l = lBody;
    double minObserved = l2;
    for (int i = 0; i < 40000; ++i) {
      rotateFree(q, l, inertia, 0.005);
      const double c = (q.conjugate() * l)[axis];
      ASSERT_GT(c, 0.0) << "axis " << axis << " flipped at step " << i;
      minObserved = std::min(minObserved, c * c);
    }
    // Within the analytic cone; 1e-6 relative slack for the energy error (~(h omega)^2).
    EXPECT_GE(minObserved, minSq * (1.0 - 1e-6)) << "axis " << axis;
    // ...and it does precess: the component comes near the bound (not frozen).
    EXPECT_LT(minObserved, l2 - 0.5 * (l2 - minSq)) << "axis " << axis;
  }
}

TEST(RotateFree, LockedAxesAreSkipped) {
  // Zero or infinite inertia about an axis: no spin about it, nothing becomes NaN.
  const double inf = std::numeric_limits<double>::infinity();
  for (const Vec3& inertia : {Vec3(0.0, 2.0, 3.0), Vec3(inf, 2.0, 3.0), Vec3(0.0, 0.0, 0.0)}) {
    Quat q = Quat::Identity();
    Vec3 l(0.0, 0.0, 1.5);
    for (int i = 0; i < 100; ++i) rotateFree(q, l, inertia, 0.01);
    EXPECT_TRUE(q.coeffs().allFinite());
    EXPECT_TRUE(omegaWorld(q, l, inertia).allFinite());
    EXPECT_TRUE(std::isfinite(rotationalEnergy(q, l, inertia)));
  }
  // Spin about z only with x locked: a pure z rotation by omega t = (1.5 / 3) * 1.
  Quat q = Quat::Identity();
  Vec3 l(0.0, 0.0, 1.5);
  for (int i = 0; i < 100; ++i) rotateFree(q, l, Vec3(0.0, 2.0, 3.0), 0.01);
  EXPECT_LT(q.angularDistance(Quat(Eigen::AngleAxisd(0.5, Vec3::UnitZ()))), 1e-13);
  // All locked: the orientation stays put and omega is zero.
  q = Quat::Identity();
  rotateFree(q, l, Vec3::Zero(), 1.0);
  EXPECT_EQ(q.coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(omegaWorld(q, l, Vec3::Zero()), Vec3::Zero());
}

TEST(RotateFree, SymmetricTopPrecessesAtTheAnalyticRate) {
  // I1 = I2 = I, I3: L_body precesses about e_3 at Omega = L_3 (1/I3 - 1/I) (body frame),
  // exactly for this scheme too except for the O(h^2) phase error. Rate check over ~5 turns.
  const Vec3 inertia(2.0, 2.0, 1.0);
  const Vec3 lBody0(0.6, 0.0, 1.0);
  const double omegaPrec = lBody0.z() * (1.0 / inertia.z() - 1.0 / inertia.x());
  Quat q = Quat::Identity();
  Vec3 l = lBody0;
  const double h = 0.001, tEnd = 60.0;
  for (int i = 0; i < static_cast<int>(tEnd / h + 0.5); ++i) rotateFree(q, l, inertia, h);
  const Vec3 lb = q.conjugate() * l;
  // In the body frame L_perp turns by -Omega t (dL_b/dt = L_b x omega_b).
  const double expected = -omegaPrec * tEnd;
  const double got = std::atan2(lb.y(), lb.x());
  const double diff = std::remainder(got - expected, 2.0 * kPi);
  // Phase error ~ (h omega)^2 omega t = 3.4e-7 * 35 = 1.2e-5 times a constant < 1
  // (observed 3.8e-7).
  EXPECT_NEAR(diff, 0.0, 1e-5);
  // L_3 is an invariant of the exact motion; the x and y sub-steps exchange it with L_perp,
  // so the scheme keeps it only to O((h omega)^2) ~ 1e-6 without drift (observed 3e-8).
  EXPECT_NEAR(lb.z(), lBody0.z(), 1e-6);
}

// ---------------------------------------------------------------- implicit Stokes kicks

// A fixed sequence (xorshift), not std::random: the same numbers on every platform.
struct Xorshift {
  std::uint64_t state = 0x243f6a8885a308d3ULL;
  double operator()(double lo, double hi) {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return lo + (hi - lo) * static_cast<double>(state >> 11) * 0x1.0p-53;
  }
};

TEST(DriftBodyQuad, GivesTheBitsOfFourSingleDrifts) {
  // The DEM step turns grains four at a time (World::kickAndDrift): each of the four must get
  // exactly the bits driftBody gives it alone, small turns (two lanes) and large (sin and
  // cos, the alternating pair), a locked axis among free bodies, and quads where one pair
  // takes the lanes and the other not.
  Xorshift uniform;
  for (int trial = 0; trial < 200; ++trial) {
    Quat q[4], q1[4];
    Vec3 l[4], l1[4], invI[4];
    const double h = uniform(0.5, 1.0);
    for (int b = 0; b < 4; ++b) {
      q[b] = Quat(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      q[b].normalize();
      invI[b] = Vec3(uniform(0.5, 2.0), uniform(0.5, 2.0), uniform(0.5, 2.0));
      const double scale = std::pow(10.0, uniform(-6.0, 0.0));  // 1e-6 rad to about 1 rad
      l[b] = Vec3(uniform(-1, 1) * scale, uniform(-1, 1) * scale, uniform(-1, 1) * scale);
    }
    if (trial % 5 == 2) invI[trial % 4].z() = 0.0;
    for (int b = 0; b < 4; ++b) {
      q1[b] = q[b];
      l1[b] = l[b];
      driftBody(q1[b], l1[b], invI[b], h);
    }
    Quat* const qs[4] = {&q[0], &q[1], &q[2], &q[3]};
    Vec3* const ls[4] = {&l[0], &l[1], &l[2], &l[3]};
    const Vec3* const is[4] = {&invI[0], &invI[1], &invI[2], &invI[3]};
    driftBodyQuad(qs, ls, is, h);
    for (int b = 0; b < 4; ++b) {
      for (int k = 0; k < 4; ++k) EXPECT_EQ(q[b].coeffs()[k], q1[b].coeffs()[k]);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(l[b][k], l1[b][k]);
    }
  }
}

TEST(KickLinearInPlace, GivesTheBitsOfKickLinear) {
  // The step kicks in place, component by component; kickLinear is the Eigen form.
  Xorshift uniform;
  auto vec = [&](double s) { return Vec3(uniform(-s, s), uniform(-s, s), uniform(-s, s)); };
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 v = vec(3.0), f = vec(10.0), uf = vec(2.0);
    const double invMass = trial % 11 == 5 ? 0.0 : uniform(0.01, 100.0);
    const double c = uniform(0.0, 50.0), h = uniform(1e-4, 0.5);
    const Vec3 ref = kickLinear(v, f, invMass, c, uf, h);
    Vec3 w = v;
    kickLinearInPlace(w, f, invMass, c, uf, h);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(w[k], ref[k]);
  }
}

TEST(KickAngularBody, GivesTheBitsOfTheEigenReference) {
  // kickAngularBody works on scalars, so that its rotation matrix stays in registers; it
  // must give exactly the bits of the same formula through Eigen's rotation matrix and
  // products (the form it replaced), for the new L, its body components and omega.
  Xorshift uniform;
  auto vec = [&](double s) { return Vec3(uniform(-s, s), uniform(-s, s), uniform(-s, s)); };
  for (int trial = 0; trial < 500; ++trial) {
    Quat q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    q.normalize();
    Vec3 invI(uniform(0.1, 10.0), uniform(0.1, 10.0), uniform(0.1, 10.0));
    if (trial % 9 == 4) invI.x() = 0.0;  // a locked axis
    const Vec3 l = vec(1.0), tau = vec(3.0), omegaF = vec(2.0);
    const double cr = uniform(0.0, 5.0), h = uniform(1e-3, 0.5);
    // The reference: Eigen's matrix and products.
    const kerf::Mat3 r = q.toRotationMatrix();
    const Vec3 rhs = r.transpose() * (l + h * (tau + cr * omegaF));
    const Vec3 lb(rhs.x() / (1.0 + h * cr * invI.x()), rhs.y() / (1.0 + h * cr * invI.y()),
                  rhs.z() / (1.0 + h * cr * invI.z()));
    const Vec3 lw = r * lb;
    const Vec3 omega = r * lb.cwiseProduct(invI);
    Vec3 omegaK, lwK, lbK;
    kickAngularBody(l, q, invI, tau, cr, omegaF, h, lwK, lbK, &omegaK);
    // In place, as the step calls it (the output is the input L).
    Vec3 inPlace = l, lbIn;
    kickAngularBody(inPlace, q, invI, tau, cr, omegaF, h, inPlace, lbIn);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(lbK[c], lb[c]);
      EXPECT_EQ(lwK[c], lw[c]);
      EXPECT_EQ(omegaK[c], omega[c]);
      EXPECT_EQ(inPlace[c], lw[c]);
      EXPECT_EQ(lbIn[c], lb[c]);
    }
  }
}

TEST(KickGrainPair, GivesTheBitsOfTwoSingleKicks) {
  // The step kicks two grains at once, one per lane of a register; each must get exactly
  // the bits of its own kickLinearInPlace and kickAngularBody, with and without omega, with
  // locked axes and massless (invMass = 0) grains, and with the angular momentum in place.
  Xorshift uniform;
  auto vec = [&](double s) { return Vec3(uniform(-s, s), uniform(-s, s), uniform(-s, s)); };
  struct Grain {
    Vec3 vel, force, fluidVel, angMom, invI, torque, fluidRot;
    Quat rot;
    double invMass, dragLin, dragRot;
  };
  auto draw = [&](int trial) {
    Grain g;
    g.vel = vec(3.0);
    g.force = vec(10.0);
    g.fluidVel = vec(2.0);
    g.angMom = vec(1.0);
    g.torque = vec(3.0);
    g.fluidRot = vec(2.0);
    g.rot = Quat(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    g.rot.normalize();
    g.invI = Vec3(uniform(0.1, 10.0), uniform(0.1, 10.0), uniform(0.1, 10.0));
    if (trial % 9 == 4) g.invI.y() = 0.0;  // a locked axis
    g.invMass = trial % 11 == 5 ? 0.0 : uniform(0.01, 100.0);
    g.dragLin = uniform(0.0, 50.0);
    g.dragRot = uniform(0.0, 5.0);
    return g;
  };
  for (int trial = 0; trial < 500; ++trial) {
    const double h = uniform(1e-4, 0.5);
    const bool withOmega = trial % 2 == 0;
    Grain g[2] = {draw(trial), draw(trial + 3)};
    // The references: one grain at a time.
    Grain ref[2] = {g[0], g[1]};
    Vec3 lRef[2], oRef[2];
    for (int b = 0; b < 2; ++b) {
      kickLinearInPlace(ref[b].vel, ref[b].force, ref[b].invMass, ref[b].dragLin, ref[b].fluidVel,
                        h);
      kickAngularBody(ref[b].angMom, ref[b].rot, ref[b].invI, ref[b].torque, ref[b].dragRot,
                      ref[b].fluidRot, h, ref[b].angMom, lRef[b], withOmega ? &oRef[b] : nullptr);
    }
    Vec3 l[2], o[2];
    KickRefs k[2];
    for (int b = 0; b < 2; ++b)
      k[b] = KickRefs{&g[b].vel,
                      &g[b].force,
                      g[b].invMass,
                      g[b].dragLin,
                      &g[b].fluidVel,
                      &g[b].angMom,
                      &g[b].rot,
                      &g[b].invI,
                      &g[b].torque,
                      g[b].dragRot,
                      &g[b].fluidRot,
                      &l[b],
                      withOmega ? &o[b] : nullptr};
    kickGrainPair(k[0], k[1], h);
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(g[b].vel[c], ref[b].vel[c]);
        EXPECT_EQ(g[b].angMom[c], ref[b].angMom[c]);
        EXPECT_EQ(l[b][c], lRef[b][c]);
        if (withOmega) {
          EXPECT_EQ(o[b][c], oRef[b][c]);
        }
      }
  }
}

TEST(OmegaPair, GivesTheBitsOfEigensRotation) {
  // After the drift the step turns two grains' body rates into the world frame at once, one
  // per lane; each must get exactly the bits of Eigen's q * (lBody .* invI), as must the
  // scalar form.
  Xorshift uniform;
  auto vec = [&](double s) { return Vec3(uniform(-s, s), uniform(-s, s), uniform(-s, s)); };
  auto quat = [&] {
    Quat q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    q.normalize();
    return q;
  };
  for (int trial = 0; trial < 1000; ++trial) {
    const Quat qa = quat(), qb = quat();
    const Vec3 la = vec(2.0), lb = vec(2.0);
    Vec3 ia(uniform(0.1, 10.0), uniform(0.1, 10.0), uniform(0.1, 10.0)), ib = ia.reverse();
    if (trial % 7 == 3) ia.z() = 0.0;  // a locked axis
    const Vec3 refA = qa * la.cwiseProduct(ia), refB = qb * lb.cwiseProduct(ib);
    Vec3 oa, ob;
    omegaFromBodyPair(qa, la, ia, qb, lb, ib, oa, ob);
    const Vec3 single = omegaFromBody(qa, la, ia);  // the step's grains left over from a quad
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(oa[c], refA[c]);
      EXPECT_EQ(ob[c], refB[c]);
      EXPECT_EQ(single[c], refA[c]);
    }
  }
}

TEST(KickLinear, ApproachesTerminalVelocityExponentially) {
  // m dv/dt = F + c (u_f - v): v(t) = v_inf + (v0 - v_inf) exp(-c t / m), v_inf = F/c + u_f.
  const double m = 4.6e-13;                   // an F800 grain [kg]
  const double c = 6.0 * kPi * 0.1 * 3.6e-6;  // 6 pi eta R, R = circumscribed radius
  const Vec3 force(1e-6, -2e-6, 0.5e-6);
  const Vec3 uf(0.0, 0.0, 2.5);
  const Vec3 vInf = force / c + uf;
  const Vec3 v0(0.3, 0.0, -1.0);
  const double tau = m / c;
  const double h = 1e-3 * tau;  // h << m/c
  Vec3 v = v0;
  double maxErr = 0.0;
  for (int i = 1; i <= 5000; ++i) {  // 5 relaxation times
    v = kickLinear(v, force, 1.0 / m, c, uf, h);
    const Vec3 exact = vInf + (v0 - vInf) * std::exp(-i * h / tau);
    maxErr = std::max(maxErr, (v - exact).norm());
  }
  // Backward Euler: (1 + x)^-n = exp(-n x) exp(n x^2 / 2 + ...), x = h/tau, so the error is
  // |v0 - v_inf| e^-s s x / 2 at s = t/tau, largest at s = 1: 0.184 x |v0 - v_inf|.
  const double bound = 0.184 * (h / tau) * (v0 - vInf).norm();
  EXPECT_LT(maxErr, 1.05 * bound);  // 5 % for the O(x^2) terms
  EXPECT_GT(maxErr, 0.9 * bound);   // and it is that first-order error, not something else
  // After many more relaxation times: the terminal velocity, to round-off.
  for (int i = 0; i < 100000; ++i) v = kickLinear(v, force, 1.0 / m, c, uf, h);
  EXPECT_LT((v - vInf).norm(), 1e-12 * vInf.norm());
}

TEST(KickLinear, StableAndMonotoneForAnyStep) {
  // h = 1000 m/c (debris grain with a drag time far below the contact step): no overshoot.
  const double m = 1.0, c = 1000.0, h = 1.0;
  const Vec3 force(3.0, 0.0, 0.0), uf(0.0, 1.0, 0.0);
  const Vec3 vInf = force / c + uf;
  Vec3 v(-5.0, 4.0, 2.0);
  double prevDist = (v - vInf).norm();
  for (int i = 0; i < 5; ++i) {
    const Vec3 next = kickLinear(v, force, 1.0 / m, c, uf, h);
    // v' - v_inf = (v - v_inf) / (1 + h c / m): same direction, shrunk by 1/1001
    EXPECT_LT((next - vInf - (v - vInf) / 1001.0).norm(), 1e-12 * (1.0 + prevDist));
    v = next;
    const double dist = (v - vInf).norm();
    EXPECT_LT(dist, prevDist);
    prevDist = dist;
  }
}

TEST(KickLinear, NoDragIsExactAndInfiniteMassIsFixed) {
  const Vec3 v(1.0, 2.0, 3.0), f(0.5, -1.0, 2.0);
  EXPECT_LT((kickLinear(v, f, 0.25, 0.0, Vec3(9, 9, 9), 0.1) - (v + 0.025 * f)).norm(), 1e-15);
  EXPECT_EQ(kickLinear(v, f, 0.0, 7.0, Vec3(9, 9, 9), 0.1), v);
}

TEST(KickAngular, SphericalBodySpinsDownExponentially) {
  // Equal moments I: dL/dt = -c_r omega = -(c_r / I) L, so |omega| decays as exp(-c_r t / I)
  // about a fixed axis, whatever the orientation.
  const double inertia = 2.0e-24;
  const double cr = 8.0 * kPi * 0.1 * std::pow(3.6e-6, 3);  // 8 pi eta R^3
  const double tau = inertia / cr;
  const double h = 1e-3 * tau;
  const Quat q(Eigen::AngleAxisd(0.9, Vec3(1, 1, 0).normalized()));
  const Vec3 omega0(1e5, -2e5, 3e4);
  Vec3 l = inertia * omega0;
  double maxRelErr = 0.0;
  for (int i = 1; i <= 3000; ++i) {
    l = kickAngular(l, q, Vec3::Constant(inertia), Vec3::Zero(), cr, Vec3::Zero(), h);
    const Vec3 exact = omega0 * std::exp(-i * h / tau);
    const Vec3 w = omegaWorld(q, l, Vec3::Constant(inertia));
    maxRelErr = std::max(maxRelErr, (w - exact).norm() / omega0.norm());
  }
  // Same backward-Euler error as the translational kick: 0.184 h / tau relative at t = tau.
  EXPECT_LT(maxRelErr, 1.05 * 0.184 * h / tau);
  EXPECT_GT(maxRelErr, 0.9 * 0.184 * h / tau);
}

TEST(KickAngular, TerminalSpinIsFluidRotationPlusTorqueOverDrag) {
  // Steady state of dL/dt = tau + c_r (Omega_f - omega): omega = Omega_f + tau / c_r, for an
  // asymmetric body at a general orientation (the implicit drag is per body axis).
  const Vec3 inertia(1.0, 2.5, 4.0);
  const Quat q(Eigen::AngleAxisd(2.0, Vec3(0.2, -1, 0.5).normalized()));
  const double cr = 3.0;
  const Vec3 torque(0.3, 0.6, -0.9), omegaF(0.0, 1.0, 2.0);
  Vec3 l = Vec3::Zero();
  for (int i = 0; i < 2000; ++i) l = kickAngular(l, q, inertia, torque, cr, omegaF, 0.05);
  // Slowest mode I_max / c_r = 1.33; 2000 * 0.05 = 75 such times -> converged to round-off.
  EXPECT_LT((omegaWorld(q, l, inertia) - (omegaF + torque / cr)).norm(), 1e-12);
  // Without drag it is a plain impulse: L + h tau.
  const Vec3 l0(1, 2, 3);
  EXPECT_LT((kickAngular(l0, q, inertia, torque, 0.0, omegaF, 0.1) - (l0 + 0.1 * torque)).norm(),
            1e-15);
}

TEST(Energies, Helpers) {
  EXPECT_DOUBLE_EQ(translationalEnergy(2.0, Vec3(1, 2, 3)), 14.0);
  // Rotating body: E = 1/2 sum I_k omega_k^2 in the body frame, independent of q.
  const Vec3 inertia(1.0, 2.0, 3.0), omegaBody(0.5, -1.0, 2.0);
  const Quat q(Eigen::AngleAxisd(1.3, Vec3(1, 0, 1).normalized()));
  const Vec3 l = q * inertia.cwiseProduct(omegaBody);
  EXPECT_NEAR(rotationalEnergy(q, l, inertia), 0.5 * (0.25 + 2.0 + 12.0), 1e-14);
  EXPECT_LT((omegaWorld(q, l, inertia) - q * omegaBody).norm(), 1e-14);
}

TEST(VerletStep, FullStepWithLargeDragStepSpinsUpToTheFluidRotation) {
  // The composition the World uses: kick(h/2) - rotateFree(h) - kick(h/2). A grain at rest
  // in a fluid rotating at Omega_f about its major principal axis spins up to Omega_f; with
  // h = 10 I_z / c_r (far beyond an explicit scheme's limit 2 I / c_r) it must neither
  // overshoot nor oscillate.
  const Vec3 inertia(1.0, 1.7, 2.3);
  const double cr = 0.23, h = 100.0;
  const Vec3 omegaF(0.0, 0.0, 0.8);
  Quat q = Quat::Identity();
  Vec3 l = Vec3::Zero();
  double prev = 0.0;
  for (int i = 0; i < 40; ++i) {
    l = kickAngular(l, q, inertia, Vec3::Zero(), cr, omegaF, 0.5 * h);
    rotateFree(q, l, inertia, h);
    l = kickAngular(l, q, inertia, Vec3::Zero(), cr, omegaF, 0.5 * h);
    const double w = omegaWorld(q, l, inertia).z();
    EXPECT_GE(w, prev);         // monotone spin-up
    EXPECT_LE(w, 0.8 + 1e-15);  // no overshoot
    prev = w;
  }
  // Each half kick shrinks the gap by 1/(1 + 5) -> 36^-40: converged to round-off.
  EXPECT_NEAR(omegaWorld(q, l, inertia).z(), 0.8, 1e-14);
  EXPECT_LT(omegaWorld(q, l, inertia).head<2>().norm(), 1e-14);
}

}  // namespace

namespace {
// A grain's start of a long step: 1e-13 kg, drag time 85 ns, in a flow of 2 m/s along z
// turning at 1e5 rad/s about x.
FlightStart flightOf(const Vec3& inertia) {
  FlightStart s;
  s.pos = Vec3(1e-6, 2e-6, 3e-6);
  s.vel = Vec3(0.3, -0.2, 1.1);
  s.rot = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  s.invI = inverseInertia(inertia);
  s.angMom = s.rot * inertia.cwiseProduct(Vec3(3e5, -2e5, 1e5));
  s.invMass = 1e13;
  s.drag = 1.18e-6;
  s.dragRot = 1e-20;
  s.fluidVel = Vec3(0.0, 0.0, 2.0);
  s.fluidRot = Vec3(1e5, 0.0, 0.0);
  s.force = Vec3(0.0, -1e-8, 0.0);
  return s;
}
}  // namespace

// Translation: the exact solution of m dv/dt = F + c (u_f - v), v = w + (v0 - w) e^(-g t)
// with w = u_f + F / c, and its integral. Rotation of a body with equal moments: L relaxes
// to I Omega_f as I Omega_f + (L0 - I Omega_f) e^(-c_r t / I) in the world frame (no
// gyroscopic term), which the splitting's two drag halves give exactly.
TEST(FreeFlight, IsTheExactSolutionOfLinearDragInAHeldFlow) {
  const Vec3 inertia = Vec3::Constant(2e-24);
  const FlightStart s = flightOf(inertia);
  for (double tau : {1e-9, 3e-8, 4e-7}) {
    SCOPED_TRACE(tau);
    const FlightState f = freeFlight(s, tau);
    const double g = s.drag * s.invMass, d = -std::expm1(-g * tau);
    const Vec3 w = s.fluidVel + s.force * s.invMass / g;
    const Vec3 v = w + (s.vel - w) * (1.0 - d);
    const Vec3 x = s.pos + tau * w + (s.vel - w) * (d / g);
    // Round-off of a few operations on each component (1e-15 relative is ~5 ulp).
    EXPECT_LT((f.vel - v).norm(), 1e-14 * v.norm());
    EXPECT_LT((f.pos - x).norm(), 1e-14 * x.norm());
    const Vec3 target = inertia.x() * s.fluidRot;
    const Vec3 l = target + (s.angMom - target) * std::exp(-s.dragRot * tau * s.invI.x());
    EXPECT_LT((f.angMom - l).norm(), 1e-12 * l.norm());
    EXPECT_NEAR(f.rot.norm(), 1.0, 1e-15);
  }
}

// freeFlightBound holds every vertex's displacement at every time of the flight, for an
// asymmetric body spinning fast (sub-rotations well beyond the small-angle branch).
TEST(FreeFlight, ItsBoundHoldsEveryVertexAtEveryTime) {
  const Vec3 inertia(1e-24, 2e-24, 3.5e-24);
  const FlightStart s = flightOf(inertia);
  const double radius = 3e-6, h = 2e-7;
  const double bound = freeFlightBound(s, radius, h);
  const Vec3 corners[4] = {
      {radius, 0, 0}, {0, radius, 0}, {0, 0, radius}, Vec3(1, -1, 1) * (radius / std::sqrt(3.0))};
  double worst = 0.0;
  for (int k = 1; k <= 200; ++k) {
    const FlightState f = freeFlight(s, h * k / 200.0);
    for (const Vec3& c : corners)
      worst = std::max(worst, (f.pos + f.rot * c - (s.pos + s.rot * c)).norm());
  }
  EXPECT_GT(worst, 0.0);
  EXPECT_LE(worst, bound);
  // It is not a vacuous bound either: the translation alone is most of it here.
  EXPECT_LT(bound, 2.0 * radius + h * 10.0);
}
