#pragma once
// Normal contact sub-models (MODEL.md 1), in the style of LAMMPS GRANULAR's sub-models:
// each is a small pure kernel of the overlap geometry returning the elastic normal force
// and its local stiffness k_eff = dF_n/d(delta), plus the stiffness its time step is based
// on; contactForce (contact_law.hpp) composes the chosen one with the damping
// (damping_models.hpp) and tangential (tangential_models.hpp) sub-models, which use k_eff.
// A new law: its kernels (in their own header, included here), a value of NormalLaw and
// one entry of kNormalModels.
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string_view>

#include "kerf/dem/model_table.hpp"
#include "kerf/geom/intersection.hpp"

namespace kerf::dem {

/// The normal law: `contact.law` in the configuration (names in kNormalModels).
enum class NormalLaw {
  NassauerKuna,  // "nassauer_kuna" (default): Nassauer & Kuna, Granular Matter 15 (2013)
  Volumetric,    // "volumetric": F_n = E* V / L_c, the earlier choice, kept for comparison
};

/// What a normal sub-model returns.
struct NormalResponse {
  double elastic = 0.0;    // elastic normal force F_n [N], >= 0
  double stiffness = 0.0;  // local stiffness k_eff = dF_n/d(delta) [N/m], >= 0
};

/// k(x) = 0.6118229 + 1.900093 exp(-0.651237 x) (Nassauer & Kuna 2013, MODEL.md 1). The
/// fit makes k(4) sqrt(pi) = 4/3 (Hertz) and k(2) sqrt(pi) = 2 (flat punch) to 1e-6.
inline double nassauerKunaCoefficient(double x) {
  return 0.6118229 + 1.900093 * std::exp(-0.651237 * x);
}

/// Nassauer & Kuna (2013), MODEL.md 1: F_n = k(x) E* sqrt(V delta), x = delta S / V, from the
/// overlap volume V, its whole surface S, its depth delta along the normal and the area A_c
/// of the intersection loop.
/// k_eff: dV/d(delta) = A_c and x held locally constant (exact for self-similar overlaps:
/// sphere, punch, cone) give dF/d(delta) = k(x) E* (A_c delta + V) / (2 sqrt(V delta)):
/// 1.5 F/delta for Hertz, F/delta for the punch.
inline NormalResponse nassauerKunaNormal(double volume, double surface, double depth, double area,
                                         double effectiveModulus) {
  NormalResponse r;
  if (!(volume > 0.0)) return r;  // no overlap (also NaN): no force
  // Round-off guards. For any convex body V <= delta * (largest cross-section) <= delta S/2
  // (a cross-section is no larger than the projection, which is half the surface at most),
  // so x >= 2, and S^3 >= 36 pi V^2 (isoperimetric). Both are true lower bounds: they only
  // act when S or delta came out (near) zero or NaN for a V > 0, and keep F and k_eff
  // finite; valid input passes through untouched (two compares, no cbrt).
  const double s3Min = 36.0 * std::numbers::pi * volume * volume;
  double s = surface;
  if (!(s > 0.0 && s * s * s >= s3Min)) s = std::cbrt(s3Min);
  double d = depth;
  if (!(d * s >= 2.0 * volume)) d = 2.0 * volume / s;
  const double root = std::sqrt(volume * d);
  if (!(root > 0.0 && root < std::numeric_limits<double>::infinity())) return r;  // V^2 underflow
  const double x = d * s / volume;
  const double k = nassauerKunaCoefficient(x) * effectiveModulus;
  r.elastic = k * root;
  r.stiffness = k * ((area > 0.0 ? area : 0.0) * d + volume) / (2.0 * root);
  return r;
}

/// Volumetric (MODEL.md 1, the earlier choice): F_n = E* V / L_c; k_eff = E* A_c / L_c since
/// dV = A_c d(delta).
inline NormalResponse volumetricNormal(double volume, double area, double effectiveModulus,
                                       double lc) {
  return {effectiveModulus * volume / lc, effectiveModulus * area / lc};
}

/// The stiffness the time step is based on: dt = C sqrt(m / k_ref) (MODEL.md 1).
/// Nassauer & Kuna: its stiffness grows with the overlap, so it is taken at a reference
/// overlap, the deepest one the run should see: a Hertz sphere of radius R = L_c on a
/// plane, pressed until V = pi R delta^2 is 1 % of the grain's volume (4/3) pi R^3 (the
/// overlap guard's level, MODEL.md 1), i.e. delta_ref = R sqrt(0.04/3). There x = 4 and
/// k_eff = 1.5 F/delta = 1.5 k(4) E* sqrt(pi R delta_ref) ~ 0.680 E* R, so dt is ~1.21x
/// the volumetric one for the same C.
inline double nassauerKunaReferenceStiffness(double effectiveModulus, double lc) {
  const double deltaRef = lc * std::sqrt(0.04 / 3.0);
  return 1.5 * nassauerKunaCoefficient(4.0) * effectiveModulus *
         std::sqrt(std::numbers::pi * lc * deltaRef);
}

/// Volumetric: k_ref = E* L_c, the classic dt = C sqrt(m / (E* L_c)).
inline double volumetricReferenceStiffness(double effectiveModulus, double lc) {
  return effectiveModulus * lc;
}

/// One normal law: its config name and kernels on an overlap from geom::intersect()
/// (E* already scaled; lc the pair's smaller volume-equivalent radius).
struct NormalModel {
  std::string_view name;
  NormalLaw model;
  NormalResponse (*response)(const geom::ContactGeometry& g, double effectiveModulus, double lc);
  double (*referenceStiffness)(double effectiveModulus, double lc);
};

/// The normal laws, in NormalLaw order: `contact.law`'s allowed values.
inline constexpr std::array<NormalModel, 2> kNormalModels{{
    {"nassauer_kuna", NormalLaw::NassauerKuna,
     [](const geom::ContactGeometry& g, double e, double) {
       return nassauerKunaNormal(g.volume, g.surface, g.depth, g.area, e);
     },
     &nassauerKunaReferenceStiffness},
    {"volumetric", NormalLaw::Volumetric,
     [](const geom::ContactGeometry& g, double e, double lc) {
       return volumetricNormal(g.volume, g.area, e, lc);
     },
     &volumetricReferenceStiffness},
}};
static_assert(inEnumOrder(kNormalModels));

/// "nassauer_kuna" or "volumetric"; anything else throws std::invalid_argument.
inline NormalLaw parseNormalLaw(std::string_view name) {
  return parseModel(kNormalModels, name, "contact law");
}

inline std::string_view normalLawName(NormalLaw law) {
  return modelName(kNormalModels, law);
}

/// The chosen sub-model on an overlap from geom::intersect().
inline NormalResponse normalResponse(NormalLaw law, const geom::ContactGeometry& g,
                                     double effectiveModulus, double lc) {
  return kNormalModels[static_cast<std::size_t>(law)].response(g, effectiveModulus, lc);
}

/// The stiffness the time step is based on (see nassauerKunaReferenceStiffness).
inline double referenceStiffness(NormalLaw law, double effectiveModulus, double lc) {
  return kNormalModels[static_cast<std::size_t>(law)].referenceStiffness(effectiveModulus, lc);
}

/// Critical time step of a contact: dt = C sqrt(m / k_ref) (MODEL.md 1, see
/// referenceStiffness). For Volumetric the very expression C sqrt(m / (E* L_c)).
inline double contactTimeStep(NormalLaw law, double mass, double effectiveModulus, double lc,
                              double safety) {
  return safety * std::sqrt(mass / referenceStiffness(law, effectiveModulus, lc));
}

}  // namespace kerf::dem
