#pragma once
// Rigid-body kernels for the velocity-Verlet step of the DEM (kick h/2, drift h, forces,
// kick h/2). The Stokes drag of the slurry (MODEL.md 4, paper eqs. 1-2) is folded into the
// kicks and treated implicitly, so that it is stable for any step: a 1 um debris grain has
// a drag time m/c far below the contact time step. The orientation drift is the symplectic,
// time-reversible splitting of Dullweber, Reich & Leimkuhler, J. Chem. Phys. 107 (1997) 5840,
// which keeps energy and angular momentum of torque-free asymmetric bodies (no secular drift).
//
// Conventions: q maps body to world (world = q * body); the body frame is the principal
// frame, so the inertia tensor is diag(inertiaBody). A component of inertiaBody that is zero,
// negative, infinite or NaN marks an axis the body cannot spin about ("locked"): it gets no
// angular velocity and is skipped in the drift (a point mass, or a body held fixed).
#include <cmath>

#include "kerf/geom/vec.hpp"

namespace kerf::dem {

/// Translational kick over h: m dv/dt = F + c (u_f - v), implicit (backward Euler) in the
/// drag term only: v' = (v + h/m (F + c u_f)) / (1 + h c / m). Exact for c = 0; tends to the
/// terminal velocity F/c + u_f without overshoot for any h. invMass = 0: v is returned.
Vec3 kickLinear(const Vec3& v, const Vec3& force, double invMass, double dragCoef,
                const Vec3& fluidVel, double h);

/// kickLinear in place, component by component, inline: the same operations (the same
/// bits), with no vector built in memory and read back whole by the caller (issue 11).
inline void kickLinearInPlace(Vec3& v, const Vec3& force, double invMass, double dragCoef,
                              const Vec3& fluidVel, double h) {
  const double hm = h * invMass;
  const double d = 1.0 + hm * dragCoef;
  const double v0 = (v.x() + hm * (force.x() + dragCoef * fluidVel.x())) / d;
  const double v1 = (v.y() + hm * (force.y() + dragCoef * fluidVel.y())) / d;
  const double v2 = (v.z() + hm * (force.z() + dragCoef * fluidVel.z())) / d;
  v.x() = v0;
  v.y() = v1;
  v.z() = v2;
}

/// Angular kick over h: dL/dt = tau + c_r (Omega_f - omega), omega = R I^-1 R^T L, implicit in
/// the drag term. In the principal body frame this is per component:
/// L_b' = (L_b + h (tau_b + c_r Omega_b)) / (1 + h c_r / I_k). Returns the new world L.
Vec3 kickAngular(const Vec3& angMomWorld, const Quat& q, const Vec3& inertiaBody,
                 const Vec3& torqueWorld, double rotDragCoef, const Vec3& fluidOmegaWorld,
                 double h);

/// Torque-free drift of the orientation over h: exact rotations about the body axes in the
/// order x(h/2), y(h/2), z(h), y(h/2), x(h/2) (Dullweber et al. 1997). q is renormalised.
/// angMomWorld is conserved exactly by the torque-free flow and is left untouched; the body
/// components follow from the new q.
void rotateFree(Quat& q, Vec3& angMomWorld, const Vec3& inertiaBody, double h);

/// omega = R I^-1 R^T L (locked axes give 0).
Vec3 omegaWorld(const Quat& q, const Vec3& angMomWorld, const Vec3& inertiaBody);

/// 1/2 L . omega = 1/2 sum_k L_b,k^2 / I_k (locked axes contribute 0).
double rotationalEnergy(const Quat& q, const Vec3& angMomWorld, const Vec3& inertiaBody);

/// The kernels the DEM step runs (issue 11: fewer rotations per grain). invI is
/// inverseInertia(inertiaBody) (the World caches it per grain).
///
/// kickAngularBody is kickAngular that also gives what the step needs next: the body
/// components of the new L and, where omegaWorld is given, omega = R (L_b / I) at q.
/// Rotations are linear, so the three world vectors are summed before one turn into the
/// body frame, and one rotation matrix R of q serves both turns and omega. It writes the new
/// world L to angMomOut (which may be angMomWorld itself: every input is read first) and its
/// body components to lBodyOut.
///
/// It is inline and works on scalars, and it stores its results one component at a time:
/// R is never stored, and no vector is assembled in memory from scalars and read back whole.
/// Built into a matrix, written one entry at a time and read back two at a time by the
/// products, every read of a column waited for the stores before it (a store-to-load
/// forwarding stall: half of the function's time in the paper's sawing scene, issue 11);
/// a returned Vec3 built from three scalars did the same to its caller. The operations and
/// their order are exactly those of Eigen's toRotationMatrix() and products (the bits are
/// the same: KickAngularBody.GivesTheBitsOfTheEigenReference): R^T a sums (R_0k a_0 +
/// R_1k a_1) + R_2k a_2 for each k, and R v sums (R_k0 v_0 + R_k1 v_1) + R_k2 v_2 for
/// k = 0, 1 and R_20 v_0 + (R_21 v_1 + R_22 v_2).
inline void kickAngularBody(const Vec3& angMomWorld, const Quat& q, const Vec3& invI,
                            const Vec3& torqueWorld, double rotDragCoef,
                            const Vec3& fluidOmegaWorld, double h, Vec3& angMomOut, Vec3& lBodyOut,
                            Vec3* omegaWorld = nullptr) {
  // R of q (Eigen's QuaternionBase::toRotationMatrix, entry by entry).
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double tx = 2.0 * x, ty = 2.0 * y, tz = 2.0 * z;
  const double twx = tx * w, twy = ty * w, twz = tz * w;
  const double txx = tx * x, txy = ty * x, txz = tz * x;
  const double tyy = ty * y, tyz = tz * y, tzz = tz * z;
  const double r00 = 1.0 - (tyy + tzz), r01 = txy - twz, r02 = txz + twy;
  const double r10 = txy + twz, r11 = 1.0 - (txx + tzz), r12 = tyz - twx;
  const double r20 = txz - twy, r21 = tyz + twx, r22 = 1.0 - (txx + tyy);
  // omega_b,k = L_b,k / I_k in the principal frame, so the implicit drag decouples per axis:
  // L_b' = R^T (L + h (tau + c_r Omega_f)) / (1 + h c_r / I_k).
  const double a0 = angMomWorld.x() + h * (torqueWorld.x() + rotDragCoef * fluidOmegaWorld.x());
  const double a1 = angMomWorld.y() + h * (torqueWorld.y() + rotDragCoef * fluidOmegaWorld.y());
  const double a2 = angMomWorld.z() + h * (torqueWorld.z() + rotDragCoef * fluidOmegaWorld.z());
  const double hc = h * rotDragCoef;
  const double i0 = invI.x(), i1 = invI.y(), i2 = invI.z();
  const double l0 = ((r00 * a0 + r10 * a1) + r20 * a2) / (1.0 + hc * i0);
  const double l1 = ((r01 * a0 + r11 * a1) + r21 * a2) / (1.0 + hc * i1);
  const double l2 = ((r02 * a0 + r12 * a1) + r22 * a2) / (1.0 + hc * i2);
  const double m0 = (r00 * l0 + r01 * l1) + r02 * l2;
  const double m1 = (r10 * l0 + r11 * l1) + r12 * l2;
  const double m2 = r20 * l0 + (r21 * l1 + r22 * l2);
  if (omegaWorld != nullptr) {
    const double v0 = l0 * i0, v1 = l1 * i1, v2 = l2 * i2;
    const double o0 = (r00 * v0 + r01 * v1) + r02 * v2;
    const double o1 = (r10 * v0 + r11 * v1) + r12 * v2;
    const double o2 = r20 * v0 + (r21 * v1 + r22 * v2);
    omegaWorld->x() = o0;
    omegaWorld->y() = o1;
    omegaWorld->z() = o2;
  }
  angMomOut.x() = m0;
  angMomOut.y() = m1;
  angMomOut.z() = m2;
  lBodyOut.x() = l0;
  lBodyOut.y() = l1;
  lBodyOut.z() = l2;
}

/// rotateFree on the body components: q and lBody are advanced together by the splitting
/// (the world L is fixed by the torque-free flow), so no turn of L into the body frame is
/// needed; afterwards omega = q (lBody / I) at the new orientation.
void driftBody(Quat& q, Vec3& lBody, const Vec3& invI, double h);
/// driftBody of four bodies in one call, bit for bit the same as four calls: two bodies share
/// the lanes of one register where all their sub-steps take the small-angle branch, else
/// their sub-steps alternate, and either way the dependency chains overlap in the processor.
void driftBodyQuad(Quat* const q[4], Vec3* const l[4], const Vec3* const invI[4], double h);

/// 1/2 m |v|^2.
double translationalEnergy(double mass, const Vec3& v);

/// 1 / I_k, or 0 for a locked axis (see the header comment).
inline double inverseInertia(double inertia) {
  return (inertia > 0.0 && std::isfinite(inertia)) ? 1.0 / inertia : 0.0;
}
inline Vec3 inverseInertia(const Vec3& inertiaBody) {
  return {inverseInertia(inertiaBody.x()), inverseInertia(inertiaBody.y()),
          inverseInertia(inertiaBody.z())};
}

}  // namespace kerf::dem
