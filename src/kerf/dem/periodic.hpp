#pragma once
// Periodic boundary along the wire axis z (MODEL.md 4): the domain is [0, L) in z.
#include <cmath>

namespace kerf::dem {

/// z mapped into [0, L). Round-off can make z - L floor(z/L) equal L for z just below 0
/// (e.g. -1e-20 + L == L); that case is mapped to 0 so the half-open range holds.
inline double wrapPeriodic(double z, double L) {
  if (z >= 0.0 && z < L) return z;  // the common case; the formula below gives z itself
  double r = z - L * std::floor(z / L);
  if (r >= L) r -= L;
  if (r < 0.0) r = 0.0;  // only reachable by round-off
  return r;
}

/// dz mapped into [-L/2, L/2): the separation to the nearest periodic image.
inline double minimumImage(double dz, double L) {
  double r = dz - L * std::floor(dz / L + 0.5);
  // floor(dz/L + 0.5) can be off by one in the last ulp near +-L/2; fold back.
  if (r >= 0.5 * L) r -= L;
  if (r < -0.5 * L) r += L;
  return r;
}

}  // namespace kerf::dem
