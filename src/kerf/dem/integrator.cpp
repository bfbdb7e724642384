#include "kerf/dem/integrator.hpp"

#include <algorithm>
#include <limits>

namespace kerf::dem {

Vec3 kickLinear(const Vec3& v, const Vec3& force, double invMass, double dragCoef,
                const Vec3& fluidVel, double h) {
  // Backward Euler in the drag only: v' = v + h/m (F + c (u_f - v')), solved for v'.
  const double hm = h * invMass;
  return (v + hm * (force + dragCoef * fluidVel)) / (1.0 + hm * dragCoef);
}

Vec3 kickAngular(const Vec3& angMomWorld, const Quat& q, const Vec3& inertiaBody,
                 const Vec3& torqueWorld, double rotDragCoef, const Vec3& fluidOmegaWorld,
                 double h) {
  Vec3 out, lBody;
  kickAngularBody(angMomWorld, q, inverseInertia(inertiaBody), torqueWorld, rotDragCoef,
                  fluidOmegaWorld, h, out, lBody);
  return out;
}

namespace {
// The orientation as four scalars, so that the sub-steps keep it in registers.
struct QuatParts {
  double w, x, y, z;
};

// cos and sin of the half-angle x below |x| < 1e-3 rad: the Taylor series to the terms kept
// is exact to double precision there (next terms ~ x^7/5040 < 1e-25 relative) and much
// cheaper than sincos, which dominated the integration. T is double or two lanes (V2,
// below): the same operations in the same order for both.
template <class T>
inline void smallHalfAngle(T x, T& ch, T& sh) {
  const T x2 = x * x;
  // The reciprocals are constants: multiplications, not five divisions per sub-step.
  constexpr double k6 = 1.0 / 6.0, k20 = 1.0 / 20.0, k12 = 1.0 / 12.0, k30 = 1.0 / 30.0;
  sh = x * (1.0 - x2 * k6 * (1.0 - x2 * k20));
  ch = 1.0 - x2 * 0.5 * (1.0 - x2 * k12 * (1.0 - x2 * k30));
}

// The turn by theta about body axis K, given cos and sin of theta/2: L_body's other two
// components turn by -theta and q <- q * (ch, sh e_K). K is a template argument, so the
// indices are constants and the product with the axis quaternion keeps only its non-zero
// terms. Q is QuatParts or QuatLanes, T their component type.
template <int K, class T, class Q>
inline void turn(Q& q, T& li, T& lj, T ch, T sh) {
  const T c = ch * ch - sh * sh;  // cos(theta)
  const T s = 2.0 * sh * ch;      // sin(theta)
  const T a = li, b = lj;
  li = c * a + s * b;
  lj = -s * a + c * b;
  // (w, v) * (ch, sh e_K) = (w ch - v_K sh, w sh e_K + ch v + sh v x e_K).
  const T w = q.w, vx = q.x, vy = q.y, vz = q.z;
  if constexpr (K == 0) {
    q = {w * ch - vx * sh, w * sh + vx * ch, vy * ch + vz * sh, vz * ch - vy * sh};
  } else if constexpr (K == 1) {
    q = {w * ch - vy * sh, vx * ch - vz * sh, w * sh + vy * ch, vz * ch + vx * sh};
  } else {
    q = {w * ch - vz * sh, vx * ch + vy * sh, vy * ch - vx * sh, w * sh + vz * ch};
  }
}

// Free rotation about body axis K alone (the flow of T_K = L_K^2 / 2 I_K), exact: the
// orientation turns by theta = dt L_K / I_K about e_K (q <- q * q_K(theta)) and L_body turns
// by -theta about e_K, so that L_world = R L_body stays fixed.
template <int K>
inline void subStep(QuatParts& q, Vec3& lBody, const Vec3& invI, double dt) {
  if (invI[K] == 0.0) return;  // locked axis: no spin about it
  const double theta = dt * lBody[K] * invI[K];
  // DEM steps turn grains by tiny angles (smallHalfAngle).
  const double x = 0.5 * theta;
  double ch, sh;
  if (std::abs(x) < 1e-3) {
    smallHalfAngle(x, ch, sh);
  } else {
    ch = std::cos(x);
    sh = std::sin(x);
  }
  turn<K>(q, lBody[(K + 1) % 3], lBody[(K + 2) % 3], ch, sh);
}

inline QuatParts partsOf(const Quat& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}

inline Quat normalised(const QuatParts& p) {
  const double inv = 1.0 / std::sqrt(p.w * p.w + p.x * p.x + p.y * p.y + p.z * p.z);
  return {p.w * inv, p.x * inv, p.y * inv, p.z * inv};
}
}  // namespace

namespace {
// The splitting for N bodies at once: each sub-step is taken for every body before the next
// one. A sub-step is a chain of some 15 dependent operations, and the next sub-step waits for
// it, so one body alone leaves the floating-point units idle most of the time; with two, the
// processor runs one chain while the other waits. Each body sees the same operations in the
// same order whatever N (the same bits).
template <int N>
void driftBodies(Quat* const q[N], Vec3* const l[N], const Vec3* const invI[N], double h) {
  QuatParts p[N];
  for (int b = 0; b < N; ++b) p[b] = partsOf(*q[b]);
  // Symmetric (Strang) composition: second order and time-reversible.
  for (int b = 0; b < N; ++b) subStep<0>(p[b], *l[b], *invI[b], 0.5 * h);
  for (int b = 0; b < N; ++b) subStep<1>(p[b], *l[b], *invI[b], 0.5 * h);
  for (int b = 0; b < N; ++b) subStep<2>(p[b], *l[b], *invI[b], h);
  for (int b = 0; b < N; ++b) subStep<1>(p[b], *l[b], *invI[b], 0.5 * h);
  for (int b = 0; b < N; ++b) subStep<0>(p[b], *l[b], *invI[b], 0.5 * h);
  for (int b = 0; b < N; ++b) *q[b] = normalised(p[b]);
}
}  // namespace

namespace {
// The exact relaxation of the body components of L under the drag c_r (Omega_b - omega) over
// t, each axis on its own (the gyroscopic coupling is the drift's): a locked axis (invI 0)
// has omega 0, so its component grows by c_r Omega_b t.
Vec3 relaxBody(const Vec3& lBody, const Vec3& omegaBody, const Vec3& invI, double dragRot,
               double t) {
  Vec3 out;
  for (int k = 0; k < 3; ++k) {
    if (invI[k] == 0.0) {
      out[k] = lBody[k] + dragRot * omegaBody[k] * t;
    } else {
      const double target = omegaBody[k] / invI[k];
      out[k] = lBody[k] + (target - lBody[k]) * -std::expm1(-dragRot * t * invI[k]);
    }
  }
  return out;
}
}  // namespace

FlightState freeFlight(const FlightStart& s, double tau) {
  FlightState out;
  const double gamma = s.drag * s.invMass;
  const Vec3 accel = s.force * s.invMass;
  if (s.invMass == 0.0) {  // a body held fixed keeps its velocity (as kickLinear)
    out.vel = s.vel;
    out.pos = s.pos + tau * s.vel;
  } else if (gamma > 0.0) {
    const Vec3 w = s.fluidVel + accel / gamma;       // the terminal velocity
    const double decay = -std::expm1(-gamma * tau);  // 1 - e^(-gamma tau), exact for small
    out.vel = w + (s.vel - w) * (1.0 - decay);
    out.pos = s.pos + tau * w + (s.vel - w) * (decay / gamma);
  } else {
    out.vel = s.vel + tau * accel;
    out.pos = s.pos + tau * s.vel + (0.5 * tau * tau) * accel;
  }
  const double half = 0.5 * tau;
  out.rot = s.rot;
  Vec3 lBody = relaxBody(s.rot.conjugate() * s.angMom, s.rot.conjugate() * s.fluidRot, s.invI,
                         s.dragRot, half);
  driftBody(out.rot, lBody, s.invI, tau);
  lBody = relaxBody(lBody, out.rot.conjugate() * s.fluidRot, s.invI, s.dragRot, half);
  out.angMom = out.rot * lBody;
  out.omega = out.rot * lBody.cwiseProduct(s.invI);
  return out;
}

double freeFlightBound(const FlightStart& s, double radius, double h) {
  const double gamma = s.drag * s.invMass;
  const Vec3 accel = s.force * s.invMass;
  double path = 0.0;
  if (s.invMass == 0.0) {
    path = h * s.vel.norm();
  } else if (gamma > 0.0) {
    const Vec3 w = s.fluidVel + accel / gamma;
    path = h * w.norm() + (s.vel - w).norm() * (-std::expm1(-gamma * h) / gamma);
  } else {
    path = h * s.vel.norm() + 0.5 * h * h * accel.norm();
  }
  // Rotation: the drag halves keep each unlocked body component of L between its start and
  // I_k Omega_b,k, so |L_b| stays below sqrt(|L|^2 + sum_k (|Omega| I_k)^2) (the drift's
  // sub-rotations keep |L_b|); each of the five sub-rotations turns by at most its share of h
  // times |L_b| / I_k, so theta <= h |L_b| sum_k 1/I_k. A locked axis (whose L may grow)
  // takes the chord bound 2 radius.
  double turn = 2.0 * radius;
  const Vec3& iI = s.invI;
  if (iI.x() > 0.0 && iI.y() > 0.0 && iI.z() > 0.0) {
    const double om = s.fluidRot.norm();
    const double l2 =
        s.angMom.squaredNorm() +
        om * om * (1.0 / (iI.x() * iI.x()) + 1.0 / (iI.y() * iI.y()) + 1.0 / (iI.z() * iI.z()));
    turn = std::min(turn, radius * h * std::sqrt(l2) * (iI.x() + iI.y() + iI.z()));
  }
  const double bound = path + turn;
  return std::isfinite(bound) ? bound : std::numeric_limits<double>::infinity();
}

void driftBody(Quat& q, Vec3& lBody, const Vec3& invI, double h) {
  Quat* const qs[1] = {&q};
  Vec3* const ls[1] = {&lBody};
  const Vec3* const is[1] = {&invI};
  driftBodies<1>(qs, ls, is, h);
}

namespace {
// Two bodies in the two lanes of one SSE2 register (GCC's vector extension): every lane
// sees the scalar sub-step's operations in the same order, and IEEE arithmetic is lane by
// lane, so each body gets the bits driftBody gives it. Only the Taylor branch is written
// for lanes (the sub-steps take it whenever smallTurns holds); NaNs, locked axes and large
// turns take the scalar code.
// (V2 is kerf::V2, geom/lanes.hpp.)

struct QuatLanes {
  V2 w, x, y, z;
};

template <int K>
inline void subStepLanes(QuatLanes& q, V2* l, const V2* invI, double dt) {
  const V2 theta = (dt * l[K]) * invI[K];
  const V2 x = 0.5 * theta;
  V2 ch, sh;
  smallHalfAngle(x, ch, sh);
  turn<K>(q, l[(K + 1) % 3], l[(K + 2) % 3], ch, sh);
}

// Whether every sub-step of this body's drift over h takes subStep's Taylor branch
// (|theta/2| < 1e-3) with no locked axis. A sub-step spans at most h, and |L_b,K| stays
// below |L_b|_2 <= |L_b|_1 (the sub-steps turn L_b, keeping its norm up to round-off), so
// |theta/2| <= h/2 |L_b|_1 max_k 1/I_k; the 1 % margin covers the round-off of this bound
// and of the norm. A NaN in L fails the test (invI is finite by construction: inverseInertia
// gives 0 for a non-finite moment, a locked axis).
inline bool smallTurns(const Vec3& l, const Vec3& invI, double h) {
  const double lo = std::min(invI.x(), std::min(invI.y(), invI.z()));
  const double hi = std::max(invI.x(), std::max(invI.y(), invI.z()));
  const double bound = 0.5 * h * (std::abs(l.x()) + std::abs(l.y()) + std::abs(l.z())) * hi;
  return lo > 0.0 && bound < 0.99e-3;
}

// The splitting for M pairs of bodies, pair m in lanes (2m, 2m+1); the M chains overlap.
template <int M>
void driftLanes(Quat* const* q, Vec3* const* l, const Vec3* const* invI, double h) {
  QuatLanes p[M];
  V2 lb[M][3], ii[M][3];
  for (int m = 0; m < M; ++m) {
    const Quat& a = *q[2 * m];
    const Quat& b = *q[2 * m + 1];
    p[m] = {V2{a.w(), b.w()}, V2{a.x(), b.x()}, V2{a.y(), b.y()}, V2{a.z(), b.z()}};
    for (int k = 0; k < 3; ++k) {
      lb[m][k] = V2{(*l[2 * m])[k], (*l[2 * m + 1])[k]};
      ii[m][k] = V2{(*invI[2 * m])[k], (*invI[2 * m + 1])[k]};
    }
  }
  for (int m = 0; m < M; ++m) subStepLanes<0>(p[m], lb[m], ii[m], 0.5 * h);
  for (int m = 0; m < M; ++m) subStepLanes<1>(p[m], lb[m], ii[m], 0.5 * h);
  for (int m = 0; m < M; ++m) subStepLanes<2>(p[m], lb[m], ii[m], h);
  for (int m = 0; m < M; ++m) subStepLanes<1>(p[m], lb[m], ii[m], 0.5 * h);
  for (int m = 0; m < M; ++m) subStepLanes<0>(p[m], lb[m], ii[m], 0.5 * h);
  for (int m = 0; m < M; ++m)
    for (int j = 0; j < 2; ++j) {
      for (int k = 0; k < 3; ++k) (*l[2 * m + j])[k] = lb[m][k][j];
      *q[2 * m + j] = normalised({p[m].w[j], p[m].x[j], p[m].y[j], p[m].z[j]});
    }
}
}  // namespace

void driftBodyQuad(Quat* const q[4], Vec3* const l[4], const Vec3* const invI[4], double h) {
  bool lanes[2];
  for (int m = 0; m < 2; ++m)
    lanes[m] =
        smallTurns(*l[2 * m], *invI[2 * m], h) && smallTurns(*l[2 * m + 1], *invI[2 * m + 1], h);
  if (lanes[0] && lanes[1]) {
    driftLanes<2>(q, l, invI, h);
    return;
  }
  for (int m = 0; m < 2; ++m) {
    if (lanes[m])
      driftLanes<1>(q + 2 * m, l + 2 * m, invI + 2 * m, h);
    else
      driftBodies<2>(q + 2 * m, l + 2 * m, invI + 2 * m, h);
  }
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
