#pragma once
// Tangential sub-models of the contact law (MODEL.md 1, `contact.tangential`): each is a
// small pure kernel giving the tangential force on body B from the contact normal, the
// tangential slip velocity, the normal law's local stiffness k_eff, the friction
// coefficient and the normal force, with the pair's tangential history `spring` (updated).
// A new model: its kernel (in its own header, included here), a value of TangentialModel
// and one entry of kTangentialModels.
#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>

#include "kerf/dem/model_table.hpp"
#include "kerf/geom/vec.hpp"

namespace kerf::dem {

/// `contact.tangential` (names in kTangentialModels).
enum class TangentialModel {
  Spring,      // "spring" (default): incremental spring k_t = 0.8 k_eff, capped by Coulomb
  None,        // "none": frictionless, no tangential force and no history
  AxialSplit,  // "axial_split": the spring, capped along the wire axis and across it apart
};

/// Ratio k_t / k_eff of the tangential spring (MODEL.md 1, choice).
inline constexpr double kTangentialStiffnessRatio = 0.8;

/// The history of an incremental spring: rotated into the current tangent plane keeping
/// its length (the contact frame turns with the bodies), then the slip vt dt added.
inline void advanceSpring(const Vec3& n, const Vec3& vt, double dt, Vec3& spring) {
  const double oldLen = spring.norm();
  spring -= n * n.dot(spring);
  const double projLen = spring.norm();
  if (projLen > 0.0) spring *= oldLen / projLen;
  spring += vt * dt;
}

/// Incremental spring (MODEL.md 1): rotate the history into the current tangent plane
/// keeping its length (the contact frame turns with the bodies), add the slip vt dt, and cap
/// the force -k_t spring at Coulomb's mu |F_n|; when sliding the spring is set back to
/// what the capped force needs, so the history never stores more than the cap.
inline Vec3 springTangential(const Vec3& n, const Vec3& vt, double stiffness, double friction,
                             double normalForce, double dt, Vec3& spring) {
  advanceSpring(n, vt, dt, spring);
  const double kt = kTangentialStiffnessRatio * stiffness;
  Vec3 ft = -kt * spring;
  const double ftMax = friction * std::abs(normalForce);
  const double ftLen = ft.norm();
  if (ftLen > ftMax) {
    // Sliding: Coulomb limit; keep the spring consistent with the capped force.
    ft *= (ftLen > 0.0 ? ftMax / ftLen : 0.0);
    spring = kt > 0.0 ? Vec3(-ft / kt) : Vec3::Zero();
  }
  return ft;
}

/// A diagnostic (docs/MODEL.md §1), not a friction law: the spring as
/// above, but its force capped at mu |F_n| separately along the wire axis z (projected into
/// the tangent plane) and across it, so that sliding along the wire does not use up the
/// hold across it. It asks whether grains leave a narrowing gap because the axially sliding
/// wire leaves them no lateral friction. Where n lies along z the split has no axis and the
/// plain cap applies.
inline Vec3 axialSplitTangential(const Vec3& n, const Vec3& vt, double stiffness, double friction,
                                 double normalForce, double dt, Vec3& spring) {
  Vec3 axial = Vec3::UnitZ() - n * n.z();
  const double axialLen = axial.norm();
  if (!(axialLen > 1e-6))
    return springTangential(n, vt, stiffness, friction, normalForce, dt, spring);
  axial /= axialLen;
  const Vec3 across = n.cross(axial);
  advanceSpring(n, vt, dt, spring);
  const double kt = kTangentialStiffnessRatio * stiffness;
  const double ftMax = friction * std::abs(normalForce);
  double fa = -kt * spring.dot(axial), fc = -kt * spring.dot(across);
  const bool slipA = std::abs(fa) > ftMax, slipC = std::abs(fc) > ftMax;
  if (slipA) fa = std::copysign(ftMax, fa);
  if (slipC) fc = std::copysign(ftMax, fc);
  const Vec3 ft = fa * axial + fc * across;
  if (slipA || slipC) spring = kt > 0.0 ? Vec3(-ft / kt) : Vec3::Zero();
  return ft;
}

/// Frictionless: no tangential force; the history is cleared.
inline Vec3 noTangential(const Vec3&, const Vec3&, double, double, double, double, Vec3& spring) {
  spring.setZero();
  return Vec3::Zero();
}

/// One tangential model: its config name and its kernel.
struct TangentialEntry {
  std::string_view name;
  TangentialModel model;
  Vec3 (*force)(const Vec3& n, const Vec3& vt, double stiffness, double friction,
                double normalForce, double dt, Vec3& spring);
};

/// The tangential models, in TangentialModel order: `contact.tangential`'s allowed values.
inline constexpr std::array<TangentialEntry, 3> kTangentialModels{{
    {"spring", TangentialModel::Spring, &springTangential},
    {"none", TangentialModel::None, &noTangential},
    {"axial_split", TangentialModel::AxialSplit, &axialSplitTangential},
}};
static_assert(inEnumOrder(kTangentialModels));

inline TangentialModel parseTangentialModel(std::string_view name) {
  return parseModel(kTangentialModels, name, "contact tangential model");
}

inline std::string_view tangentialModelName(TangentialModel model) {
  return modelName(kTangentialModels, model);
}

/// The chosen model's tangential force on body B [N] (`spring` updated).
inline Vec3 tangentialForce(TangentialModel model, const Vec3& n, const Vec3& vt, double stiffness,
                            double friction, double normalForce, double dt, Vec3& spring) {
  return kTangentialModels[static_cast<std::size_t>(model)].force(n, vt, stiffness, friction,
                                                                  normalForce, dt, spring);
}

}  // namespace kerf::dem
