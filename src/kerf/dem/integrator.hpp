#pragma once
// Rigid-body kernels for the velocity-Verlet step of the DEM (kick h/2, drift h, forces,
// kick h/2). The Stokes drag of the slurry (MODEL.md 8, paper eqs. 1-2) is folded into the
// kicks and treated implicitly, so that it is stable for any step: a 1 um debris grain has
// a drag time m/c far below the contact time step. The orientation drift is the symplectic,
// time-reversible splitting of Dullweber, Reich & Leimkuhler, J. Chem. Phys. 107 (1997) 5840,
// which keeps energy and angular momentum of torque-free asymmetric bodies (no secular drift).
//
// Conventions: q maps body to world (world = q * body); the body frame is the principal
// frame, so the inertia tensor is diag(inertiaBody). A component of inertiaBody that is zero,
// negative, infinite or NaN marks an axis the body cannot spin about ("locked"): it gets no
// angular velocity and is skipped in the drift (a point mass, or a body held fixed).
#include <cassert>
#include <cmath>

#include "kerf/geom/lanes.hpp"
#include "kerf/geom/vec.hpp"

namespace kerf::dem {

/// Translational kick over h: m dv/dt = F + c (u_f - v), implicit (backward Euler) in the
/// drag term only: v' = (v + h/m (F + c u_f)) / (1 + h c / m). Exact for c = 0; tends to the
/// terminal velocity F/c + u_f without overshoot for any h. invMass = 0: v is returned.
Vec3 kickLinear(const Vec3& v, const Vec3& force, double invMass, double dragCoef,
                const Vec3& fluidVel, double h);

/// The operations of kickLinearInPlace on one component, for T = double or two lanes (V2,
/// geom/lanes.hpp: IEEE arithmetic is lane by lane, so each lane gets the scalar's bits).
template <class T>
inline T kickLinearComponent(T v, T force, T hm, T dragCoef, T fluidVel, T d) {
  return (v + hm * (force + dragCoef * fluidVel)) / d;
}

/// kickLinear in place, component by component, inline: the same operations (the same
/// bits), with no vector built in memory and read back whole by the caller.
inline void kickLinearInPlace(Vec3& v, const Vec3& force, double invMass, double dragCoef,
                              const Vec3& fluidVel, double h) {
  const double hm = h * invMass;
  const double d = 1.0 + hm * dragCoef;
  const double v0 = kickLinearComponent(v.x(), force.x(), hm, dragCoef, fluidVel.x(), d);
  const double v1 = kickLinearComponent(v.y(), force.y(), hm, dragCoef, fluidVel.y(), d);
  const double v2 = kickLinearComponent(v.z(), force.z(), hm, dragCoef, fluidVel.z(), d);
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

// The kernels the DEM step runs (fewer rotations per grain). invI is
// inverseInertia(inertiaBody) (the World caches it per grain).

/// The arithmetic of kickAngularBody on named components, for T = double or two lanes (V2):
/// a[] = L + h (tau + c_r Omega_f) in, the world L (m), the body L (l) and omega (o, when
/// withOmega) out. One body per lane, each lane with the scalar's operations in their order.
template <class T, bool withOmega>
inline void kickAngularCore(T w, T x, T y, T z, T a0, T a1, T a2, T hc, T i0, T i1, T i2, T (&m)[3],
                            T (&l)[3], T (&o)[3]) {
  // R of q (Eigen's QuaternionBase::toRotationMatrix, entry by entry).
  const T tx = 2.0 * x, ty = 2.0 * y, tz = 2.0 * z;
  const T twx = tx * w, twy = ty * w, twz = tz * w;
  const T txx = tx * x, txy = ty * x, txz = tz * x;
  const T tyy = ty * y, tyz = tz * y, tzz = tz * z;
  const T r00 = 1.0 - (tyy + tzz), r01 = txy - twz, r02 = txz + twy;
  const T r10 = txy + twz, r11 = 1.0 - (txx + tzz), r12 = tyz - twx;
  const T r20 = txz - twy, r21 = tyz + twx, r22 = 1.0 - (txx + tyy);
  // omega_b,k = L_b,k / I_k in the principal frame, so the implicit drag decouples per axis:
  // L_b' = R^T (L + h (tau + c_r Omega_f)) / (1 + h c_r / I_k).
  l[0] = ((r00 * a0 + r10 * a1) + r20 * a2) / (1.0 + hc * i0);
  l[1] = ((r01 * a0 + r11 * a1) + r21 * a2) / (1.0 + hc * i1);
  l[2] = ((r02 * a0 + r12 * a1) + r22 * a2) / (1.0 + hc * i2);
  m[0] = (r00 * l[0] + r01 * l[1]) + r02 * l[2];
  m[1] = (r10 * l[0] + r11 * l[1]) + r12 * l[2];
  m[2] = r20 * l[0] + (r21 * l[1] + r22 * l[2]);
  if constexpr (withOmega) {
    const T v0 = l[0] * i0, v1 = l[1] * i1, v2 = l[2] * i2;
    o[0] = (r00 * v0 + r01 * v1) + r02 * v2;
    o[1] = (r10 * v0 + r11 * v1) + r12 * v2;
    o[2] = r20 * v0 + (r21 * v1 + r22 * v2);
  }
}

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
/// forwarding stall: half of the function's time in the paper's sawing scene);
/// a returned Vec3 built from three scalars did the same to its caller. The operations and
/// their order are exactly those of Eigen's toRotationMatrix() and products (the bits are
/// the same: KickAngularBody.GivesTheBitsOfTheEigenReference): R^T a sums (R_0k a_0 +
/// R_1k a_1) + R_2k a_2 for each k, and R v sums (R_k0 v_0 + R_k1 v_1) + R_k2 v_2 for
/// k = 0, 1 and R_20 v_0 + (R_21 v_1 + R_22 v_2).
inline void kickAngularBody(const Vec3& angMomWorld, const Quat& q, const Vec3& invI,
                            const Vec3& torqueWorld, double rotDragCoef,
                            const Vec3& fluidOmegaWorld, double h, Vec3& angMomOut, Vec3& lBodyOut,
                            Vec3* omegaWorld = nullptr) {
  const double a0 = angMomWorld.x() + h * (torqueWorld.x() + rotDragCoef * fluidOmegaWorld.x());
  const double a1 = angMomWorld.y() + h * (torqueWorld.y() + rotDragCoef * fluidOmegaWorld.y());
  const double a2 = angMomWorld.z() + h * (torqueWorld.z() + rotDragCoef * fluidOmegaWorld.z());
  const double hc = h * rotDragCoef;
  double m[3], l[3], o[3];
  if (omegaWorld != nullptr) {
    kickAngularCore<double, true>(q.w(), q.x(), q.y(), q.z(), a0, a1, a2, hc, invI.x(), invI.y(),
                                  invI.z(), m, l, o);
    omegaWorld->x() = o[0];
    omegaWorld->y() = o[1];
    omegaWorld->z() = o[2];
  } else {
    kickAngularCore<double, false>(q.w(), q.x(), q.y(), q.z(), a0, a1, a2, hc, invI.x(), invI.y(),
                                   invI.z(), m, l, o);
  }
  angMomOut.x() = m[0];
  angMomOut.y() = m[1];
  angMomOut.z() = m[2];
  lBodyOut.x() = l[0];
  lBodyOut.y() = l[1];
  lBodyOut.z() = l[2];
}

/// omega = q (lBody / I) as Eigen's Quaternion * Vector3 computes it (uv = 2 (q.vec x p),
/// p + w uv + q.vec x uv, with p = lBody .* invI), for T = double or two lanes (V2): the bits
/// of `q * lBody.cwiseProduct(invI)` (OmegaPair.GivesTheBitsOfEigensRotation).
template <class T>
inline void omegaFromBodyCore(T w, T x, T y, T z, T p0, T p1, T p2, T (&o)[3]) {
  T u0 = y * p2 - z * p1, u1 = z * p0 - x * p2, u2 = x * p1 - y * p0;
  u0 = u0 + u0;
  u1 = u1 + u1;
  u2 = u2 + u2;
  const T c0 = y * u2 - z * u1, c1 = z * u0 - x * u2, c2 = x * u1 - y * u0;
  o[0] = (p0 + w * u0) + c0;
  o[1] = (p1 + w * u1) + c1;
  o[2] = (p2 + w * u2) + c2;
}

/// What one half kick of a grain reads and writes (kickGrainPair).
struct KickRefs {
  Vec3* vel;
  const Vec3* force;  // the total force (contacts plus any external force)
  double invMass, dragLin;
  const Vec3* fluidVel;
  Vec3* angMom;
  const Quat* rot;
  const Vec3* invI;
  const Vec3* torque;
  double dragRot;
  const Vec3* fluidRot;
  Vec3* lBody;  // out: the body components of the new L
  Vec3* omega;  // out, or nullptr: omega at rot
};

/// kickLinearInPlace and kickAngularBody of two grains at once, one per lane: the bits of
/// the two single kicks (KickGrainPair.GivesTheBitsOfTwoSingleKicks). Each output is
/// written after every input of its grain is read, so angMom may be read and written in
/// place. Both grains or neither ask for omega.
inline void kickGrainPair(const KickRefs& a, const KickRefs& b, double h) {
  assert((a.omega == nullptr) == (b.omega == nullptr));
  {
    const V2 hm = h * lanes(a.invMass, b.invMass), c = lanes(a.dragLin, b.dragLin);
    const V2 d = 1.0 + hm * c;
    V2 v[3];
    for (int k = 0; k < 3; ++k)
      v[k] =
          kickLinearComponent(lanes((*a.vel)[k], (*b.vel)[k]), lanes((*a.force)[k], (*b.force)[k]),
                              hm, c, lanes((*a.fluidVel)[k], (*b.fluidVel)[k]), d);
    for (int k = 0; k < 3; ++k) {
      (*a.vel)[k] = v[k][0];
      (*b.vel)[k] = v[k][1];
    }
  }
  const V2 c = lanes(a.dragRot, b.dragRot);
  V2 am[3];
  for (int k = 0; k < 3; ++k)
    am[k] =
        lanes((*a.angMom)[k], (*b.angMom)[k]) +
        h * (lanes((*a.torque)[k], (*b.torque)[k]) + c * lanes((*a.fluidRot)[k], (*b.fluidRot)[k]));
  const V2 hc = h * c;
  V2 m[3], l[3], o[3];
  const Quat &qa = *a.rot, &qb = *b.rot;
  const V2 w = lanes(qa.w(), qb.w()), x = lanes(qa.x(), qb.x()), y = lanes(qa.y(), qb.y()),
           z = lanes(qa.z(), qb.z());
  const V2 i0 = lanes(a.invI->x(), b.invI->x()), i1 = lanes(a.invI->y(), b.invI->y()),
           i2 = lanes(a.invI->z(), b.invI->z());
  const bool withOmega = a.omega != nullptr && b.omega != nullptr;
  if (withOmega)
    kickAngularCore<V2, true>(w, x, y, z, am[0], am[1], am[2], hc, i0, i1, i2, m, l, o);
  else
    kickAngularCore<V2, false>(w, x, y, z, am[0], am[1], am[2], hc, i0, i1, i2, m, l, o);
  for (int k = 0; k < 3; ++k) {
    (*a.angMom)[k] = m[k][0];
    (*b.angMom)[k] = m[k][1];
    (*a.lBody)[k] = l[k][0];
    (*b.lBody)[k] = l[k][1];
    if (withOmega) {
      (*a.omega)[k] = o[k][0];
      (*b.omega)[k] = o[k][1];
    }
  }
}

/// rotateFree on the body components: q and lBody are advanced together by the splitting
/// (the world L is fixed by the torque-free flow), so no turn of L into the body frame is
/// needed; afterwards omega = q (lBody / I) at the new orientation.
void driftBody(Quat& q, Vec3& lBody, const Vec3& invI, double h);
/// driftBody of four bodies in one call, bit for bit the same as four calls: two bodies share
/// the lanes of one register where all their sub-steps take the small-angle branch, else
/// their sub-steps alternate, and either way the dependency chains overlap in the processor.
void driftBodyQuad(Quat* const q[4], Vec3* const l[4], const Vec3* const invI[4], double h);

/// The state of a grain that touches nothing, after tau of the long step (multi-rate
/// integration, docs/MODEL.md 9): only the Stokes drag in a flow held at its value at the
/// start (u_f, Omega_f) and a constant external force act. Translation is the exact solution
/// of m dv/dt = F + c (u_f - v): v = w + (v0 - w) e^(-gamma tau), w = u_f + F / c, gamma =
/// c / m. Rotation is the Strang splitting of the exact per-axis drag relaxation over tau/2,
/// L_b,k -> I_k Omega_b,k + (L_b,k - I_k Omega_b,k) e^(-c_r tau / (2 I_k)), the free drift of
/// driftBody over tau, and the drag's second half at the drifted orientation.
struct FlightStart {
  Vec3 pos, vel, angMom;  // at the start (angMom in the world frame)
  Quat rot;
  Vec3 invI;                      // inverseInertia of the body axes
  double invMass, drag, dragRot;  // 1/m, c, c_r
  Vec3 fluidVel, fluidRot;        // u_f and Omega_f at the start position (world)
  Vec3 force;                     // constant external force (no contact force: none touches)
};
struct FlightState {
  Vec3 pos, vel, angMom, omega;  // z of pos not wrapped
  Quat rot;
};
FlightState freeFlight(const FlightStart& s, double tau);
/// A bound on how far any point of the body, within `radius` of its centre, moves from its
/// start during freeFlight over any tau in [0, h]: the translation's path length (the
/// largest over tau of the exact solution's bound |w| tau + |v0 - w| (1 - e^(-gamma tau)) /
/// gamma) plus min(2 radius, radius theta), theta a bound on the summed angles of the drift's
/// sub-rotations. Infinite where the state is not finite.
double freeFlightBound(const FlightStart& s, double radius, double h);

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

/// omega of one grain after its drift (omegaFromBodyCore on doubles).
inline Vec3 omegaFromBody(const Quat& q, const Vec3& lBody, const Vec3& invI) {
  double o[3];
  omegaFromBodyCore<double>(q.w(), q.x(), q.y(), q.z(), lBody.x() * invI.x(), lBody.y() * invI.y(),
                            lBody.z() * invI.z(), o);
  return {o[0], o[1], o[2]};
}

/// omega of two grains after their drift, one per lane (omegaFromBodyCore).
inline void omegaFromBodyPair(const Quat& qa, const Vec3& lBodyA, const Vec3& invIA, const Quat& qb,
                              const Vec3& lBodyB, const Vec3& invIB, Vec3& omegaA, Vec3& omegaB) {
  V2 o[3];
  omegaFromBodyCore<V2>(lanes(qa.w(), qb.w()), lanes(qa.x(), qb.x()), lanes(qa.y(), qb.y()),
                        lanes(qa.z(), qb.z()),
                        lanes(lBodyA.x() * invIA.x(), lBodyB.x() * invIB.x()),
                        lanes(lBodyA.y() * invIA.y(), lBodyB.y() * invIB.y()),
                        lanes(lBodyA.z() * invIA.z(), lBodyB.z() * invIB.z()), o);
  for (int k = 0; k < 3; ++k) {
    omegaA[k] = o[k][0];
    omegaB[k] = o[k][1];
  }
}

}  // namespace kerf::dem
