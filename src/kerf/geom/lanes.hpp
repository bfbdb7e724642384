#pragma once
// Two doubles in one SSE2 register (GCC's vector extension; the baseline x86-64 target), and
// the few operations that kerf's two-at-a-time kernels share (integrator, intersection,
// slurry). IEEE arithmetic is lane by lane, so each lane gets the bits of the same scalar
// code; the helpers below have a double overload with the scalar semantics they copy, so a
// kernel written once as a template gives both forms.
#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace kerf {

using V2 = double __attribute__((vector_size(16)));
using M2 = long __attribute__((vector_size(16)));  // lane masks: what V2 comparisons give

inline V2 lanes(double a, double b) {
  return V2{a, b};
}
inline V2 splat(double x) {
  return V2{x, x};
}
inline V2 load2(const double* p) {
  V2 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store2(double* p, V2 v) {
  std::memcpy(p, &v, sizeof v);
}

/// c ? a : b, lane by lane.
inline double select(bool c, double a, double b) {
  return c ? a : b;
}
inline V2 select(M2 c, V2 a, V2 b) {
  return c ? a : b;
}
/// |x| (the sign bit cleared, as std::abs).
inline double absLanes(double x) {
  return std::abs(x);
}
inline V2 absLanes(V2 x) {
  M2 m;
  std::memcpy(&m, &x, sizeof m);
  m &= M2{0x7fffffffffffffffL, 0x7fffffffffffffffL};
  std::memcpy(&x, &m, sizeof m);
  return x;
}
/// std::copysign(magnitude, sign).
inline double copySign(double mag, double sign) {
  return std::copysign(mag, sign);
}
inline V2 copySign(V2 mag, V2 sign) {
  M2 a, b;
  std::memcpy(&a, &mag, sizeof a);
  std::memcpy(&b, &sign, sizeof b);
  const M2 s = M2{static_cast<long>(0x8000000000000000UL), static_cast<long>(0x8000000000000000UL)};
  a = (a & ~s) | (b & s);
  std::memcpy(&mag, &a, sizeof a);
  return mag;
}
/// The square root, correctly rounded (std::sqrt; sqrtpd in two lanes).
inline double sqrtLanes(double x) {
  return std::sqrt(x);
}
inline V2 sqrtLanes(V2 x) {
  return _mm_sqrt_pd(x);
}
/// std::min(a, b) and std::max(a, b): (b < a) ? b : a and (a < b) ? b : a.
inline double minLanes(double a, double b) {
  return std::min(a, b);
}
inline V2 minLanes(V2 a, V2 b) {
  return select(b < a, b, a);
}
inline double maxLanes(double a, double b) {
  return std::max(a, b);
}
inline V2 maxLanes(V2 a, V2 b) {
  return select(a < b, b, a);
}
/// std::clamp(v, lo, hi): (v < lo) ? lo : (hi < v) ? hi : v.
inline double clampLanes(double v, double lo, double hi) {
  return std::clamp(v, lo, hi);
}
inline V2 clampLanes(V2 v, V2 lo, V2 hi) {
  return select(v < lo, lo, select(hi < v, hi, v));
}

}  // namespace kerf
