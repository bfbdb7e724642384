#pragma once
// The polygon clipping inside intersect() (intersection.cpp, MODEL.md 1): fixed-capacity
// buffers, and one Sutherland-Hodgman pass of a polytope's face polygons against a plane
// that also builds the cap (the part of the plane inside the polytope). Internal to geom:
// included by intersection.cpp only, kept apart so each file stays readable.
#include <array>
#include <cmath>
#include <cstdint>

#include "kerf/geom/convex_polyhedron.hpp"

namespace kerf::geom::clipping {

// Distances to a plane within this fraction of the size are "on the plane": far above
// round-off after many clips (~1e-15), far below any real penetration that matters.
constexpr double kOnPlaneRel = 1e-12;

enum : std::uint8_t { kFromK = 0, kFromP = 1, kShared = 2 };

template <int MaxPolys, int MaxPts>
struct ClipBuffers {
  static constexpr int kMaxPolys = MaxPolys;
  static constexpr int kMaxPts = MaxPts;
  static constexpr int kMaxCut = MaxPts / 4;
  std::array<Vec3, MaxPts> pts[2];
  std::array<double, MaxPts> dist;
  std::array<int, MaxPolys> start[2];
  std::array<int, MaxPolys> count[2];
  std::array<std::uint8_t, MaxPolys> origin[2];
  std::array<Vec3, kMaxCut> cut;
  std::array<double, kMaxCut> key;
  std::array<Vec3, MaxPts> kv;                 // K's vertices in P's frame
  std::array<double, MaxPts> kx, ky, kz;       // the same as structure of arrays
  std::array<double, MaxPts> kd;               // their distances to the first cutting plane
  std::array<std::uint8_t, MaxPolys> kOrigin;  // K's faces: kFromK or kShared
  std::array<std::uint8_t, MaxPolys> kSel;     // K's faces taken into the first cut
  std::array<int, MaxPolys + 1> kFaceIds;      // + 1: firstCut writes a face before counting it
  std::array<int, MaxPolys> screened;          // P's planes the sphere screen visits (prism)
  std::array<int, MaxPolys> active;            // P's planes that cut K
  std::array<double, MaxPolys> activeKey;
};

enum class ClipStatus { kSeparated, kOverlap, kOverflow };

// K's faces read through their vertex loops (the first cut): only the listed faces.
struct IndexedPolys {
  const ConvexPolyhedron& body;
  const int* faceIds;
  const Vec3* pts;
  const double* dist;
  const std::uint8_t* orig;
  int count(int q) const { return static_cast<int>(body.faceLoop(faceIds[q]).size()); }
  const Vec3& point(int q, int k) const { return pts[body.faceLoop(faceIds[q])[k]]; }
  double distance(int q, int k) const { return dist[body.faceLoop(faceIds[q])[k]]; }
  std::uint8_t origin(int q) const { return orig[faceIds[q]]; }
};

// Polygons in a pool buffer (every later cut).
template <class Buf>
struct PooledPolys {
  const Buf& buf;
  int cur;
  int count(int q) const { return buf.count[cur][q]; }
  const Vec3& point(int q, int k) const { return buf.pts[cur][buf.start[cur][q] + k]; }
  double distance(int q, int k) const { return buf.dist[buf.start[cur][q] + k]; }
  std::uint8_t origin(int q) const { return buf.origin[cur][q]; }
};

// Orders the cap's nCut points (buf.cut) counter-clockwise about the outward normal n,
// by their angle about the mean point.
template <class Buf>
[[gnu::always_inline]] inline void orderCap(Buf& buf, int nCut, const Vec3& n) {
  Vec3 m = Vec3::Zero();
  for (int c = 0; c < nCut; ++c) m += buf.cut[c];
  m /= static_cast<double>(nCut);
  const Vec3 t = std::abs(n.x()) < 0.6 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = n.cross(t);  // length irrelevant for the angle order
  const Vec3 w = n.cross(u);
  for (int c = 0; c < nCut; ++c) {
    const Vec3 r = buf.cut[c] - m;
    buf.key[c] = pseudoAngle(r.dot(u), r.dot(w));
  }
  for (int c = 1; c < nCut; ++c) {  // insertion sort: a handful of points
    const double kc = buf.key[c];
    const Vec3 pc = buf.cut[c];
    int e = c - 1;
    while (e >= 0 && buf.key[e] > kc) {
      buf.key[e + 1] = buf.key[e];
      buf.cut[e + 1] = buf.cut[e];
      --e;
    }
    buf.key[e + 1] = kc;
    buf.cut[e + 1] = pc;
  }
}

// One Sutherland-Hodgman pass of every polygon against the plane with outward normal n
// (distances already computed and snapped: exactly 0 within the on-plane tolerance),
// writing the kept parts and the cap into pool `nxt`.
// Inlined by force, as it was while it lived in intersection.cpp's anonymous namespace:
// out of line it costs 7 % more instructions per intersect() (callgrind, bench_geom).
template <class Buf, class Polys>
[[gnu::always_inline]] inline ClipStatus clipPolygons(Buf& buf, const Polys& in, int nPolyIn,
                                                      const Vec3& n, bool anyOnPlane,
                                                      double dedupe2, int nxt, int& nPolyOut,
                                                      int& nPtsOut) {
  Vec3* outPts = buf.pts[nxt].data();
  int outN = 0, outPoly = 0, nCut = 0;
  // Cut points: every crossing is recorded once, where a face's boundary leaves the half-
  // space (the neighbour face enters through the same point). Points on the plane can be
  // left through several faces: only then are duplicates searched for.
  auto addCut = [&](const Vec3& x) -> bool {
    if (anyOnPlane)
      for (int c = 0; c < nCut; ++c)
        if ((buf.cut[c] - x).squaredNorm() <= dedupe2) return true;
    if (nCut == Buf::kMaxCut) return false;
    buf.cut[nCut++] = x;
    return true;
  };
  for (int q = 0; q < nPolyIn; ++q) {
    const int c = in.count(q);
    const int outStart = outN;
    // Room for the worst case of this polygon: every vertex plus one crossing point.
    if (outN + c + 1 > Buf::kMaxPts || outPoly == Buf::kMaxPolys) return ClipStatus::kOverflow;
    int onPlane = 0;
    double dp = in.distance(q, 0);
    for (int k = 0; k < c; ++k) {
      const int kq = k + 1 == c ? 0 : k + 1;
      const double dq = in.distance(q, kq);
      const Vec3& p = in.point(q, k);
      if (dp <= 0.0) {
        outPts[outN++] = p;
        if (dp == 0.0) {
          ++onPlane;
          if (dq > 0.0 && !addCut(p)) return ClipStatus::kOverflow;  // leaves through p
        }
      }
      if (dp * dq < 0.0) {  // strictly opposite sides (on-plane distances are exactly 0)
        // From the inside end, so both faces sharing the edge get the same bits.
        const Vec3& pq = in.point(q, kq);
        const Vec3 x = dp < 0.0 ? Vec3(p + (dp / (dp - dq)) * (pq - p))
                                : Vec3(pq + (dq / (dq - dp)) * (p - pq));
        outPts[outN++] = x;
        if (dp < 0.0 && !addCut(x)) return ClipStatus::kOverflow;  // leaves here
      }
      dp = dq;
    }
    // A polygon wholly in the plane while the body straddles it cannot be a face of a
    // convex body beyond round-off: the cap (built from its points) replaces it.
    if (onPlane == c || outN - outStart < 3) {
      outN = outStart;
      continue;
    }
    buf.start[nxt][outPoly] = outStart;
    buf.count[nxt][outPoly] = outN - outStart;
    buf.origin[nxt][outPoly] = in.origin(q);
    ++outPoly;
  }
  // The cap: the cut points are the vertices of a convex polygon in the plane.
  if (nCut >= 3) {
    if (outPoly == Buf::kMaxPolys || outN + nCut > Buf::kMaxPts) return ClipStatus::kOverflow;
    orderCap(buf, nCut, n);
    buf.start[nxt][outPoly] = outN;
    buf.count[nxt][outPoly] = nCut;
    buf.origin[nxt][outPoly] = kFromP;
    ++outPoly;
    for (int c = 0; c < nCut; ++c) outPts[outN++] = buf.cut[c];
  }
  nPolyOut = outPoly;
  nPtsOut = outN;
  if (outPoly < 4) return ClipStatus::kSeparated;  // no closed polytope left
  return ClipStatus::kOverlap;
}

}  // namespace kerf::geom::clipping
