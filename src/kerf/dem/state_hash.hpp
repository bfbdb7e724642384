#pragma once
// A hash of the bytes of a state, for checking that two runs gave the same bits without
// writing the state out: `kerf bench`'s state_hash and the golden determinism test. Equal
// bits give equal hashes on any thread count; it is not a checksum against tampering.
#include <cstdint>
#include <span>

#include "kerf/dem/grain_store.hpp"

namespace kerf::dem {

/// FNV-1a over raw bytes: FNV's 64-bit prime, with the offset basis kerf has used since the
/// golden test was written (1469598103934665603, one digit short of FNV's published
/// 14695981039346656037; kept so that every hash recorded so far stays comparable).
struct StateHash {
  std::uint64_t h = 1469598103934665603ULL;
  template <class T>
  void add(std::span<const T> v) {
    const auto* p = reinterpret_cast<const unsigned char*>(v.data());
    for (std::size_t i = 0; i < v.size_bytes(); ++i) h = (h ^ p[i]) * 1099511628211ULL;
  }
};

/// The grains' positions, orientations, angular momenta and velocities, in that order.
inline std::uint64_t grainStateHash(const GrainStore& g) {
  StateHash s;
  s.add(std::span<const Vec3>(g.pos));
  s.add(std::span<const Quat>(g.rot));
  s.add(std::span<const Vec3>(g.angMom));
  s.add(std::span<const Vec3>(g.vel));
  return s.h;
}

}  // namespace kerf::dem
