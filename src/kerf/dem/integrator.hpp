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
/// inverseInertia(inertiaBody), computed once per grain and kick.
///
/// kickAngularBody is kickAngular that also returns what the step needs next: the body
/// components of the new L and the rotation matrix of q. Rotations are linear, so the three
/// world vectors are summed before one turn into the body frame, and the matrix (built once)
/// serves both turns and omega.
struct AngularKick {
  Vec3 angMomWorld;  // the new L, world frame
  Vec3 lBody;        // the new L, body frame (R^T angMomWorld)
  Mat3 rotation;     // R of q
};
AngularKick kickAngularBody(const Vec3& angMomWorld, const Quat& q, const Vec3& invI,
                            const Vec3& torqueWorld, double rotDragCoef,
                            const Vec3& fluidOmegaWorld, double h);

/// rotateFree on the body components: q and lBody are advanced together by the splitting
/// (the world L is fixed by the torque-free flow), so no turn of L into the body frame is
/// needed; afterwards omega = q (lBody / I) at the new orientation.
void driftBody(Quat& q, Vec3& lBody, const Vec3& invI, double h);
/// driftBody of two bodies in one call, bit for bit the same as two calls: their sub-steps
/// alternate so that the two dependency chains overlap in the processor.
void driftBodyPair(Quat& qa, Vec3& la, const Vec3& invIa, Quat& qb, Vec3& lb, const Vec3& invIb,
                   double h);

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
