#pragma once
// The contact law of MODEL.md 1 as pure kernels, composed of three sub-models chosen by
// config: the normal law (`contact.law`, normal_models.hpp: Nassauer & Kuna 2013 by
// default, or volumetric) gives the elastic force and its local stiffness k_eff; the
// damping (`contact.damping`, damping_models.hpp: the viscous dashpot from the restitution
// coefficient, or none) and the tangential model (`contact.tangential`,
// tangential_models.hpp: the incremental spring capped by Coulomb, or none) work on that
// k_eff, whichever law gave it.
#include "kerf/dem/damping_models.hpp"
#include "kerf/dem/materials.hpp"
#include "kerf/dem/normal_models.hpp"
#include "kerf/dem/tangential_models.hpp"
#include "kerf/geom/intersection.hpp"

namespace kerf::dem {

/// The three sub-models of a contact (defaults: the paper's law with kerf's dashpot and
/// spring).
struct ContactModel {
  NormalLaw normal = NormalLaw::NassauerKuna;
  DampingModel damping = DampingModel::Viscous;
  TangentialModel tangential = TangentialModel::Spring;
};

struct ContactForce {
  Vec3 onB = Vec3::Zero();  // force on body B (A receives -onB), at the contact point
  double normal = 0.0;      // total normal force along n (elastic + damping); may be slightly
                            // negative at the end of a contact (see below)
  double elastic = 0.0;     // elastic normal force of the law [N]
  double stiffness = 0.0;   // the law's k_eff = dF_n/d(delta) [N/m]
};

/// `relVel` = velocity of B minus velocity of A at the contact point; `spring` is the
/// pair's tangential displacement history (updated). `model`: the sub-models; `lc`: the
/// smaller volume-equivalent radius of the pair (used by Volumetric only); `meff`: the
/// reduced mass.
inline ContactForce contactForce(const geom::ContactGeometry& g, const Vec3& relVel,
                                 const PairProperties& pp, const ContactModel& model, double lc,
                                 double meff, double dt, Vec3& spring) {
  ContactForce out;
  const Vec3& n = g.normal;
  const NormalResponse nr = normalResponse(model.normal, g, pp.effectiveModulus, lc);
  out.elastic = nr.elastic;
  out.stiffness = nr.stiffness;
  const double vn = relVel.dot(n);  // > 0: separating
  // Not clamped at zero: the linear spring-dashpot then gives exactly the restitution e
  // it was tuned for (face-on-face contacts are linear springs under both laws). The
  // small pull it allows while the bodies separate lasts only to the end of the overlap.
  out.normal = out.elastic + dampingForce(model.damping, pp.dampingRatio, meff, out.stiffness, vn);
  const Vec3 vt = relVel - vn * n;
  const Vec3 ft =
      tangentialForce(model.tangential, n, vt, out.stiffness, pp.friction, out.normal, dt, spring);
  out.onB = out.normal * n + ft;
  return out;
}

}  // namespace kerf::dem
