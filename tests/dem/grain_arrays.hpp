#pragma once
// Test helpers over GrainStore's list of arrays: fill every array with values that differ
// per array and per grain, and read every array back as bytes, by name.
#include <cstring>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "kerf/dem/grain_store.hpp"

namespace kerf::testing {

/// Every array (Applied ones too) gets n entries; entry i of the k-th array in the list
/// holds values made of k and i, so no two arrays or grains hold the same bytes.
inline void fillDistinct(dem::GrainStore& g, std::size_t n) {
  int k = 0;
  dem::GrainStore::forEachArray(g, [&](const char*, auto& v, dem::GrainArray) {
    using T = typename std::remove_cvref_t<decltype(v)>::value_type;
    ++k;
    v.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = 100.0 * k + static_cast<double>(i) + 1.0;
      if constexpr (std::is_same_v<T, Vec3>)
        v[i] = Vec3(x, x + 0.25, x + 0.5);
      else if constexpr (std::is_same_v<T, Quat>)
        v[i] = Quat(x, x + 0.25, x + 0.5, x + 0.75);
      else
        v[i] = static_cast<T>(x);
    }
  });
}

/// The bytes of entry i of every array, by name (all entries when i is npos).
inline std::map<std::string, std::string> arrayBytes(const dem::GrainStore& g,
                                                     std::size_t i = std::string::npos) {
  std::map<std::string, std::string> out;
  dem::GrainStore::forEachArray(g, [&](const char* name, const auto& v, dem::GrainArray) {
    using T = typename std::remove_cvref_t<decltype(v)>::value_type;
    const char* p = reinterpret_cast<const char*>(v.data());
    if (i == std::string::npos)
      out[name] = std::string(p, v.size() * sizeof(T));
    else
      out[name] = i < v.size() ? std::string(p + i * sizeof(T), sizeof(T)) : std::string();
  });
  return out;
}

}  // namespace kerf::testing
