#pragma once
// Slurry forces on a grain (MODEL.md 8, paper eqs. 1-2): Stokes drag and torque of the
// sphere circumscribing the grain, in a laminar Couette flow along the wire.
#include <algorithm>

#include "kerf/geom/lanes.hpp"
#include "kerf/geom/vec.hpp"

namespace kerf::slurry {

/// c in F = c (u_f - v): 6 pi eta R (paper eq. 1). R: circumscribed-sphere radius [m].
double dragCoefficient(double eta, double R);

/// c_r in M = c_r (Omega_f - omega): 8 pi eta R^3 (paper eq. 2).
double rotationalDragCoefficient(double eta, double R);

/// Couette flow parallel to the wire: u_f = v_w (1 - s/h) z-hat, s the distance from the
/// wire surface along the radial ray, h the local gap along that ray; s is clamped to
/// [0, h] (grains overlapping the wire move with it, those beyond the ingot surface see
/// still fluid). Precondition: h > 0 (GapTable::gap has a positive floor).
/// Inline with fluidRotation: both run for every grain at every step (the slurry's
/// evaluation), and out of line each returned its vector through memory. The axial speed
/// is couetteSpeed, for T = double or two lanes (V2): one formula for the scalar and the
/// two-grain evaluation, so both give the same bits.
template <class T>
inline T couetteSpeed(T s, T h, double wireSpeed) {
  const T sc = clampLanes(s, T{}, h);
  return wireSpeed * (1.0 - sc / h);
}
inline Vec3 couetteVelocity(double s, double h, double wireSpeed) {
  return {0.0, 0.0, couetteSpeed(s, h, wireSpeed)};
}

/// The rate |Omega_f| of fluidRotation, for T = double or V2.
template <class T>
inline T shearRotationRate(T h, double wireSpeed, bool literal) {
  return (literal ? 1.0 : 0.5) * wireSpeed / h;
}

/// Rotation rate of the Couette flow at a point on the ray with unit direction radialUnit
/// (from the wire centre, in the x-y plane). u = f(r) z-hat with f' = -v_w / h has
/// curl u = f'(r) e_r x z-hat = (v_w / h) e_theta, e_theta = z-hat x e_r; the fluid turns at
/// half the vorticity, Omega_f = (v_w / 2h) e_theta (MODEL.md 8 choice). literal = true gives
/// the paper's shear-rate vector instead: the same direction with |gamma_dot| = |v_w| / h.
inline Vec3 fluidRotation(const Vec2& radialUnit, double h, double wireSpeed, bool literal) {
  // Half the vorticity (v_w / h) e_theta, or the full shear rate for the literal paper form.
  const double rate = shearRotationRate(h, wireSpeed, literal);
  return {-rate * radialUnit.y(), rate * radialUnit.x(), 0.0};
}

}  // namespace kerf::slurry
