#pragma once
// The contact law of MODEL.md 3 as pure kernels: a normal sub-model (normal_models.hpp:
// Nassauer & Kuna 2013 by default, or volumetric) gives the elastic force and its local
// stiffness k_eff; a dashpot from the restitution coefficient and an incremental
// tangential spring capped by Coulomb, both scaled by k_eff, are shared by every law.
#include <algorithm>
#include <cmath>

#include "kerf/dem/materials.hpp"
#include "kerf/dem/normal_models.hpp"
#include "kerf/geom/intersection.hpp"

namespace kerf::dem {

struct ContactForce {
  Vec3 onB = Vec3::Zero();  // force on body B (A receives -onB), at the contact point
  double normal = 0.0;      // total normal force along n (elastic + dashpot); may be slightly
                            // negative at the end of a contact (see below)
  double elastic = 0.0;     // elastic normal force of the law [N]
  double stiffness = 0.0;   // the law's k_eff = dF_n/d(delta) [N/m]
};

/// Ratio k_t / k_eff of the tangential spring (MODEL.md 3, choice).
inline constexpr double kTangentialStiffnessRatio = 0.8;

/// `relVel` = velocity of B minus velocity of A at the contact point; `spring` is the
/// pair's tangential displacement history (updated). `law`: the normal sub-model; `lc`:
/// the smaller volume-equivalent radius of the pair (used by Volumetric only); `meff`: the
/// reduced mass.
inline ContactForce contactForce(const geom::ContactGeometry& g, const Vec3& relVel,
                                 const PairProperties& pp, NormalLaw law, double lc, double meff,
                                 double dt, Vec3& spring) {
  ContactForce out;
  const Vec3& n = g.normal;
  const NormalResponse nr = normalResponse(law, g, pp.effectiveModulus, lc);
  out.elastic = nr.elastic;
  out.stiffness = nr.stiffness;
  const double vn = relVel.dot(n);  // > 0: separating
  // Dashpot -2 zeta sqrt(m_eff k_eff) v_n (MODEL.md 3) with the law's local k_eff. On a
  // Hertz-like overlap (k_eff ~ delta^1/2) it is Tsuji et al.'s (1992) dashpot: the
  // restitution does not depend on the impact speed but is below the e that zeta was
  // tuned for (0.466 for e = 0.5; tests/dem/test_normal_models.cpp).
  const double damping = -2.0 * pp.dampingRatio * std::sqrt(meff * out.stiffness) * vn;
  // Not clamped at zero: the linear spring-dashpot then gives exactly the restitution e
  // it was tuned for (face-on-face contacts are linear springs under both laws). The
  // small pull it allows while the bodies separate lasts only to the end of the overlap.
  out.normal = out.elastic + damping;

  // Tangential spring: rotate the history into the current tangent plane keeping its
  // length (the contact frame turns with the bodies), add the tangential slip, cap it.
  const double oldLen = spring.norm();
  spring -= n * n.dot(spring);
  const double projLen = spring.norm();
  if (projLen > 0.0) spring *= oldLen / projLen;
  const Vec3 vt = relVel - vn * n;
  spring += vt * dt;
  const double kt = kTangentialStiffnessRatio * out.stiffness;
  Vec3 ft = -kt * spring;
  const double ftMax = pp.friction * std::abs(out.normal);
  const double ftLen = ft.norm();
  if (ftLen > ftMax) {
    // Sliding: Coulomb limit; keep the spring consistent with the capped force.
    ft *= (ftLen > 0.0 ? ftMax / ftLen : 0.0);
    spring = kt > 0.0 ? Vec3(-ft / kt) : Vec3::Zero();
  }
  out.onB = out.normal * n + ft;
  return out;
}

}  // namespace kerf::dem
