#pragma once
// Damping sub-models of the contact law (MODEL.md 1, `contact.damping`): each is a small
// pure kernel giving the normal damping force from the pair's damping ratio, reduced mass,
// the normal law's local stiffness k_eff and the normal relative velocity. contactForce
// (contact_law.hpp) adds it to the elastic normal force. A new model: its kernel (in its own
// header, included here), a value of DampingModel and one entry of kDampingModels.
#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>

#include "kerf/dem/model_table.hpp"

namespace kerf::dem {

/// `contact.damping` (names in kDampingModels).
enum class DampingModel {
  Viscous,  // "viscous" (default): the dashpot tuned to contact.restitution
  None,     // "none": no damping, elastic contacts (restitution 1 whatever contact.restitution)
};

/// Viscous dashpot -2 zeta sqrt(m_eff k_eff) v_n (MODEL.md 1), `vn` > 0 separating. zeta is
/// the linear spring-dashpot's for the restitution e (dampingRatioFromRestitution), so a
/// linear contact (face on face, under either normal law) restitutes exactly e. On a
/// Hertz-like overlap (k_eff ~ delta^1/2) it is Tsuji et al.'s (1992) dashpot: the
/// restitution does not depend on the impact speed but is below e (0.466 for e = 0.5;
/// tests/dem/test_normal_models.cpp).
inline double viscousDamping(double dampingRatio, double meff, double stiffness, double vn) {
  return -2.0 * dampingRatio * std::sqrt(meff * stiffness) * vn;
}

/// No damping: the contact gives back all the energy the normal law stored.
inline double noDamping(double, double, double, double) {
  return 0.0;
}

/// One damping model: its config name and its kernel.
struct DampingEntry {
  std::string_view name;
  DampingModel model;
  double (*force)(double dampingRatio, double meff, double stiffness, double vn);
};

/// The damping models, in DampingModel order: `contact.damping`'s allowed values.
inline constexpr std::array<DampingEntry, 2> kDampingModels{{
    {"viscous", DampingModel::Viscous, &viscousDamping},
    {"none", DampingModel::None, &noDamping},
}};
static_assert(inEnumOrder(kDampingModels));

inline DampingModel parseDampingModel(std::string_view name) {
  return parseModel(kDampingModels, name, "contact damping model");
}

inline std::string_view dampingModelName(DampingModel model) {
  return modelName(kDampingModels, model);
}

/// The chosen model's normal damping force [N] (positive pushes the bodies apart).
inline double dampingForce(DampingModel model, double dampingRatio, double meff, double stiffness,
                           double vn) {
  return kDampingModels[static_cast<std::size_t>(model)].force(dampingRatio, meff, stiffness, vn);
}

}  // namespace kerf::dem
