#include "kerf/dem/grain_store.hpp"

#include <stdexcept>
#include <string>
#include <type_traits>

namespace kerf::dem {
namespace {
// The entry a new grain starts with in an array its arguments do not set: at rest, no
// force, no slurry, no drag yet (the slurry module assigns it), the identity orientation.
template <class T>
T zeroEntry() {
  if constexpr (std::is_same_v<T, Vec3>)
    return Vec3::Zero();
  else if constexpr (std::is_same_v<T, Quat>)
    return Quat::Identity();
  else
    return T{0};
}

// Counts the list's entries at compile time (std::vector is constexpr in C++20), so the
// list and kGrainArrays (which the header checks against the members) cannot drift apart.
consteval std::size_t listedArrays() {
  GrainStore s;
  std::size_t n = 0;
  GrainStore::forEachArray(
      s, [&n](const char*, auto&, GrainArray) constexpr { ++n; });
  return n;
}
static_assert(listedArrays() == kGrainArrays,
              "GrainStore::forEachArray must list every member exactly once");
}  // namespace

void GrainStore::reserve(std::size_t n) {
  forEachArray(*this, [n](const char*, auto& v, GrainArray kind) {
    if (kind == GrainArray::State) v.reserve(n);
  });
}

void GrainStore::add(std::uint32_t grainId, std::uint32_t shapeIndex, std::uint8_t materialId,
                     std::uint8_t shapeClassId, double m, double circumRadius, double contactLength,
                     const Vec3& principalInertia, const Vec3& position, const Quat& orientation) {
  const std::size_t n = size();
  forEachArray(*this, [n](const char*, auto& v, GrainArray kind) {
    using T = typename std::remove_cvref_t<decltype(v)>::value_type;
    // An Applied array is in use when it already holds one entry per grain.
    if (kind == GrainArray::State || (n > 0 && v.size() == n)) v.push_back(zeroEntry<T>());
  });
  id.back() = grainId;
  shape.back() = shapeIndex;
  material.back() = materialId;
  shapeClass.back() = shapeClassId;
  mass.back() = m;
  invMass.back() = 1.0 / m;
  radius.back() = circumRadius;
  lc.back() = contactLength;
  inertia.back() = principalInertia;
  pos.back() = position;
  rot.back() = orientation;
}

std::vector<int> GrainStore::compact(std::span<const std::uint8_t> keep) {
  const std::size_t n = size();
  std::vector<int> map(n, -1);
  std::size_t w = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) map[i] = static_cast<int>(w++);
  forEachArray(*this, [&](const char*, auto& v, GrainArray) {
    if (v.empty()) return;  // an Applied array not in use
    std::size_t k = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (keep[i]) v[k++] = v[i];
    v.resize(k);
  });
  return map;
}

void GrainStore::checkArrays() const {
  const std::size_t n = size();
  forEachArray(*this, [n](const char* name, const auto& v, GrainArray kind) {
    if (v.size() == n || (kind == GrainArray::Applied && v.empty())) return;
    throw std::logic_error("GrainStore: array '" + std::string(name) + "' holds " +
                           std::to_string(v.size()) + " entries for " + std::to_string(n) +
                           " grains (one per grain expected" +
                           (kind == GrainArray::Applied ? ", or none)" : ")"));
  });
}

}  // namespace kerf::dem
