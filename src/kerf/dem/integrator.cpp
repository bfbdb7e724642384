#include "kerf/dem/integrator.hpp"

namespace kerf::dem {

Vec3 kickLinear(const Vec3& v, const Vec3& force, double invMass, double dragCoef,
                const Vec3& fluidVel, double h) {
  // Backward Euler in the drag only: v' = v + h/m (F + c (u_f - v')), solved for v'.
  const double hm = h * invMass;
  return (v + hm * (force + dragCoef * fluidVel)) / (1.0 + hm * dragCoef);
}

AngularKick kickAngularBody(const Vec3& angMomWorld, const Quat& q, const Vec3& invI,
                            const Vec3& torqueWorld, double rotDragCoef,
                            const Vec3& fluidOmegaWorld, double h) {
  // omega_b,k = L_b,k / I_k in the principal frame, so the implicit drag decouples per axis:
  // L_b' = R^T (L + h (tau + c_r Omega_f)) / (1 + h c_r / I_k).
  AngularKick k;
  k.rotation = q.toRotationMatrix();
  const Vec3 rhs =
      k.rotation.transpose() * (angMomWorld + h * (torqueWorld + rotDragCoef * fluidOmegaWorld));
  k.lBody = Vec3(rhs.x() / (1.0 + h * rotDragCoef * invI.x()),
                 rhs.y() / (1.0 + h * rotDragCoef * invI.y()),
                 rhs.z() / (1.0 + h * rotDragCoef * invI.z()));
  k.angMomWorld = k.rotation * k.lBody;
  return k;
}

Vec3 kickAngular(const Vec3& angMomWorld, const Quat& q, const Vec3& inertiaBody,
                 const Vec3& torqueWorld, double rotDragCoef, const Vec3& fluidOmegaWorld,
                 double h) {
  return kickAngularBody(angMomWorld, q, inverseInertia(inertiaBody), torqueWorld, rotDragCoef,
                         fluidOmegaWorld, h)
      .angMomWorld;
}

namespace {
// Free rotation about body axis K alone (the flow of T_K = L_K^2 / 2 I_K), exact: the
// orientation turns by theta = dt L_K / I_K about e_K (q <- q * q_K(theta)) and L_body turns
// by -theta about e_K, so that L_world = R L_body stays fixed. K is a template argument, so
// the indices are constants and the product with the axis quaternion (ch, sh e_K) keeps only
// its non-zero terms.
template <int K>
inline void subStep(double& qw, double& qx, double& qy, double& qz, Vec3& lBody, const Vec3& invI,
                    double dt) {
  if (invI[K] == 0.0) return;  // locked axis: no spin about it
  const double theta = dt * lBody[K] * invI[K];
  // DEM steps turn grains by tiny angles: below 1e-3 rad the Taylor series to the terms
  // kept is exact to double precision (next terms ~ x^7/5040 < 1e-25 relative) and much
  // cheaper than sincos, which dominated the integration.
  const double x = 0.5 * theta;
  double ch, sh;
  if (std::abs(x) < 1e-3) {
    const double x2 = x * x;
    // The reciprocals are constants: multiplications, not five divisions per sub-step.
    constexpr double k6 = 1.0 / 6.0, k20 = 1.0 / 20.0, k12 = 1.0 / 12.0, k30 = 1.0 / 30.0;
    sh = x * (1.0 - x2 * k6 * (1.0 - x2 * k20));
    ch = 1.0 - x2 * 0.5 * (1.0 - x2 * k12 * (1.0 - x2 * k30));
  } else {
    ch = std::cos(x);
    sh = std::sin(x);
  }
  const double c = ch * ch - sh * sh;  // cos(theta)
  const double s = 2.0 * sh * ch;      // sin(theta)
  constexpr int I = (K + 1) % 3;
  constexpr int J = (K + 2) % 3;
  const double li = lBody[I];
  const double lj = lBody[J];
  lBody[I] = c * li + s * lj;
  lBody[J] = -s * li + c * lj;
  // (w, v) * (ch, sh e_K) = (w ch - v_K sh, w sh e_K + ch v + sh v x e_K).
  const double w = qw, vx = qx, vy = qy, vz = qz;
  if constexpr (K == 0) {
    qw = w * ch - vx * sh;
    qx = w * sh + vx * ch;
    qy = vy * ch + vz * sh;
    qz = vz * ch - vy * sh;
  } else if constexpr (K == 1) {
    qw = w * ch - vy * sh;
    qx = vx * ch - vz * sh;
    qy = w * sh + vy * ch;
    qz = vz * ch + vx * sh;
  } else {
    qw = w * ch - vz * sh;
    qx = vx * ch + vy * sh;
    qy = vy * ch - vx * sh;
    qz = w * sh + vz * ch;
  }
}
}  // namespace

void driftBody(Quat& q, Vec3& lBody, const Vec3& invI, double h) {
  double qw = q.w(), qx = q.x(), qy = q.y(), qz = q.z();
  // Symmetric (Strang) composition: second order and time-reversible.
  subStep<0>(qw, qx, qy, qz, lBody, invI, 0.5 * h);
  subStep<1>(qw, qx, qy, qz, lBody, invI, 0.5 * h);
  subStep<2>(qw, qx, qy, qz, lBody, invI, h);
  subStep<1>(qw, qx, qy, qz, lBody, invI, 0.5 * h);
  subStep<0>(qw, qx, qy, qz, lBody, invI, 0.5 * h);
  const double inv = 1.0 / std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
  q = Quat(qw * inv, qx * inv, qy * inv, qz * inv);
}

void rotateFree(Quat& q, Vec3& angMomWorld, const Vec3& inertiaBody, double h) {
  // angMomWorld is an invariant of the torque-free flow and is left untouched, which
  // conserves it exactly; lBody only carries the body components through the sub-steps.
  Vec3 lBody = q.conjugate() * angMomWorld;
  driftBody(q, lBody, inverseInertia(inertiaBody), h);
}

Vec3 omegaWorld(const Quat& q, const Vec3& angMomWorld, const Vec3& inertiaBody) {
  const Vec3 lBody = q.conjugate() * angMomWorld;
  return q * lBody.cwiseProduct(inverseInertia(inertiaBody));
}

double rotationalEnergy(const Quat& q, const Vec3& angMomWorld, const Vec3& inertiaBody) {
  const Vec3 lBody = q.conjugate() * angMomWorld;
  return 0.5 * lBody.dot(lBody.cwiseProduct(inverseInertia(inertiaBody)));
}

double translationalEnergy(double mass, const Vec3& v) {
  return 0.5 * mass * v.squaredNorm();
}

}  // namespace kerf::dem
