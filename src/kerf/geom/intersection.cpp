// Overlap of two convex polyhedra (MODEL.md 1). The hot path of every contact: no heap
// allocation once warm, fixed-capacity stack buffers, one clip per active plane.
//
// Method: the smaller body (K, see chooseClipped) is clipped by the face planes of the
// other (P), in P's body frame. K's face polygons are clipped one plane at a time (Sutherland-
// Hodgman); the cut points of each plane form the "cap", the part of P's face inside the
// current polytope. At the end the polygons are the overlap polytope's faces, each tagged
// with the surface it came from, and the divergence theorem gives V and its centroid.
// The vector area of the intersection-line loop (MODEL.md 1) equals the vector area of
// the faces from A's surface, and minus that of the faces from B's surface (the overlap is
// closed); we use half their difference, which treats both bodies alike. The same pass sums
// the face areas into the whole surface S, and once the normal is known one pass over the
// final points gives the depth along it (both for the Nassauer & Kuna law, MODEL.md 1).
#include "kerf/geom/intersection.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>

#include "kerf/geom/clip_polygons.hpp"
#include "kerf/geom/lanes.hpp"

namespace kerf::geom {
namespace {

using namespace clipping;  // NOLINT(google-build-using-namespace): geom's own internals

struct ClipOutput {
  double volume = 0.0;
  Vec3 centroid = Vec3::Zero();  // P frame
  Vec3 areaKtoP = Vec3::Zero();  // P frame: 1/2 (S_K - S_P)
  double surface = 0.0;          // whole surface of the overlap
  // The overlap's points (P frame, in the clip buffers; repeated where faces share them):
  // the depth along the normal is taken over these once the normal is known.
  const Vec3* pts = nullptr;
  int nPts = 0;
};

// The distances of `n` points to plane `pl`, snapped to exactly 0 within eps; which sides
// they fall on.
struct PlaneSides {
  bool in = false, out = false, on = false;
};
inline PlaneSides planeDistances(const Plane& pl, const Vec3* pts, int n, double eps,
                                 double* dist) {
  // Without branches: which side a point falls on follows no pattern a predictor can learn,
  // and a mispredicted branch per point cost more than the few operations here.
  bool in = false, out = false, on = false;
  for (int p = 0; p < n; ++p) {
    const double d = pl.normal.dot(pts[p]) - pl.offset;
    const bool isOut = d > eps, isIn = d < -eps;
    const bool isOn = !isOut && !isIn;  // also a NaN, as before
    out |= isOut;
    in |= isIn;
    on |= isOn;
    dist[p] = isOn ? 0.0 : d;
  }
  PlaneSides s;
  s.in = in;
  s.out = out;
  s.on = on;
  return s;
}

// K's vertices in P's frame, from K's structure-of-arrays copy two at a time, into both
// layouts: kv for the clipper's polygons, kx/ky/kz for the first cut's distances. The
// operations and their order are those of Eigen's Rrel * v + trel, so the bits are the
// same: Eigen takes rows 0 and 1 as a packet, (r0 x + r1 y) + r2 z, and row 2 as a scalar
// sum split in halves, r0 x + (r1 y + r2 z); then + t. Writes a whole pair: index nk when
// nk is odd (the padding repeats vertex 0).
template <class Buf>
void verticesInFrame(Buf& buf, const ConvexPolyhedron& K, const Mat3& R, const Vec3& t, int nk) {
  const double* sx = K.soaCoords();
  const double* sy = sx + K.soaStride();
  const double* sz = sy + K.soaStride();
  for (int i = 0; i < nk; i += 2) {
    const V2 x = load2(sx + i), y = load2(sy + i), z = load2(sz + i);
    const V2 X = ((splat(R(0, 0)) * x + splat(R(0, 1)) * y) + splat(R(0, 2)) * z) + t.x();
    const V2 Y = ((splat(R(1, 0)) * x + splat(R(1, 1)) * y) + splat(R(1, 2)) * z) + t.y();
    const V2 Z = (splat(R(2, 0)) * x + (splat(R(2, 1)) * y + splat(R(2, 2)) * z)) + t.z();
    store2(buf.kx.data() + i, X);
    store2(buf.ky.data() + i, Y);
    store2(buf.kz.data() + i, Z);
    buf.kv[i] = Vec3(X[0], Y[0], Z[0]);
    buf.kv[i + 1] = Vec3(X[1], Y[1], Z[1]);
  }
}

// planeDistances on points held as structure of arrays, two at a time: the same distances
// (Eigen's dot is (x + y) + z) and flags. Reads and writes a whole last pair; the extra lane
// is a copy of a real point (verticesInFrame), so the flags cannot change. Written with SSE2
// intrinsics on the masks: as GCC vector-extension masks (`on |= ~cut`, `bits &= cut`) GCC 12
// turned the compare results into per-lane selects it cannot do in SSE2 (no 64-bit integer
// compare) and took each lane apart with scalar moves and cmov, 55 instructions a pair
// instead of 22.
inline PlaneSides planeDistancesSoA(const Plane& pl, const double* x, const double* y,
                                    const double* z, int n, double eps, double* dist) {
  const V2 nx = splat(pl.normal.x()), ny = splat(pl.normal.y()), nz = splat(pl.normal.z());
  const V2 off = splat(pl.offset);
  const __m128d hi = _mm_set1_pd(eps), lo = _mm_set1_pd(-eps);
  __m128d in = _mm_setzero_pd(), out = _mm_setzero_pd();
  __m128d allCut = _mm_castsi128_pd(_mm_set1_epi32(-1));
  for (int p = 0; p < n; p += 2) {
    const __m128d d = ((nx * load2(x + p) + ny * load2(y + p)) + nz * load2(z + p)) - off;
    const __m128d isOut = _mm_cmpgt_pd(d, hi), isIn = _mm_cmplt_pd(d, lo);
    // Not on the plane (a NaN counts as on it, as before).
    const __m128d cut = _mm_or_pd(isOut, isIn);
    out = _mm_or_pd(out, isOut);
    in = _mm_or_pd(in, isIn);
    allCut = _mm_and_pd(allCut, cut);
    _mm_storeu_pd(dist + p, _mm_and_pd(d, cut));  // on the plane: +0.0
  }
  PlaneSides s;
  s.in = _mm_movemask_pd(in) != 0;
  s.out = _mm_movemask_pd(out) != 0;
  s.on = _mm_movemask_pd(allCut) != 3;  // some lane not cut
  return s;
}

// The clip of K (the smaller body, vertices mapped into P's frame) by P's face planes, in
// stages: screen P's planes with K's bounding sphere, the first cut straight from K's
// indexed faces, the later cuts on the pooled polygons, and the divergence theorem over
// the faces left. One instance per intersect() call; all state lives in `buf`.
template <class Buf>
class Clipper {
 public:
  Clipper(Buf& buf, const ConvexPolyhedron& K, const ConvexPolyhedron& P, double eps)
      : buf_(buf), K_(K), P_(P), eps_(eps), dedupe2_((1e2 * eps) * (1e2 * eps)) {}

  ClipStatus run(const Mat3& Rrel, const Vec3& trel, ClipOutput& out) {
    Buf& buf = buf_;
    const int nk = static_cast<int>(K_.vertices().size());
    const int nf = static_cast<int>(K_.faces().size());
    if (nk > Buf::kMaxPts || nf > Buf::kMaxPolys) return ClipStatus::kOverflow;
    verticesInFrame(buf, K_, Rrel, trel, nk);
    const Vec3 cK = Rrel * K_.centroid() + trel;
    if (auto st = screenPlanes(cK); st != ClipStatus::kOverlap) return st;
    if (nActive_ == 0) return wholeKInside(cK, out);
    if (auto st = firstCut(); st != ClipStatus::kOverlap) return st;
    if (auto st = laterCuts(); st != ClipStatus::kOverlap) return st;
    return integrate(out);
  }

 private:
  // P's planes that may cut K, by one dot product a plane: a plane with K's bounding
  // sphere strictly inside never cuts; one with the sphere on or outside separates. The
  // planes left are taken in order of how far K's centre lies outside them: in a shallow
  // contact the first is the face K pokes through, its cut leaves only K's small tip, and
  // most later planes then hold that tip's box wholly inside and are skipped at once.
  ClipStatus screenPlanes(const Vec3& cK) {
    Buf& buf = buf_;
    const double eps = eps_;
    // The buffer, tolerances and counters are read into locals in every stage: a member
    // would be reloaded after each store into buf's byte and int arrays (they may alias).
    const double rK = K_.circumradius();
    const auto& pFaces = P_.faces();
    // A many-sided prism (the wire) lists the planes to visit: the same planes in the same
    // (ascending) order as the full loop would keep, since the sides left out lie beyond
    // the sphere by a margin (screenedSides); so neither the active list, its order, nor a
    // separating plane can differ. Every other body visits all its planes.
    const int nListed = P_.axialSides() != nullptr ? screenedSides(cK, rK, eps) : -1;
    const int* listed = nListed >= 0 ? buf.screened.data() : nullptr;
    const int np = nListed >= 0 ? nListed : static_cast<int>(pFaces.size());
    int nActive = 0;
    for (int i = 0; i < np; ++i) {
      const int j = listed != nullptr ? listed[i] : i;
      const double sc = pFaces[j].plane.normal.dot(cK) - pFaces[j].plane.offset;
      if (sc + rK < -eps) continue;
      if (sc - rK >= -eps) return ClipStatus::kSeparated;
      if (nActive == Buf::kMaxPolys) return ClipStatus::kOverflow;
      int e = nActive - 1;
      while (e >= 0 && buf.activeKey[e] < sc) {
        buf.active[e + 1] = buf.active[e];
        buf.activeKey[e + 1] = buf.activeKey[e];
        --e;
      }
      buf.active[e + 1] = j;
      buf.activeKey[e + 1] = sc;
      ++nActive;
    }
    nActive_ = nActive;
    return ClipStatus::kOverlap;
  }

  // P a prism along z with many sides (the wire): the planes the sphere (centre cK, radius
  // rK) can reach, in buf.screened by ascending face index; -1 where the index cannot
  // decide and every face is screened. A side j reaches the sphere only if
  // n_j . c - d_j >= -rK - eps, so only if n_j . u >= q = (d_min - rK - eps) / rho, with u
  // the direction of c in xy and rho its length. n_j . u = cos(angle between) falls
  // monotonically away from the side facing u, so those sides are one run about it. The
  // run is taken with q lowered by 1e-9, far above the round-off of the dot products
  // (1e-16), so that a side left out has n_j . c - d_j below -rK - eps by 1e-9 rho: the
  // full screen, in floating point, would skip it too.
  int screenedSides(const Vec3& c, double rK, double eps) {
    const AxialSides& ax = *P_.axialSides();
    const double h = ax.minOffset - rK - eps;
    const double rho2 = c.x() * c.x() + c.y() * c.y();
    // Near the axis the margin 1e-9 rho would shrink towards round-off: screen everything.
    if (!(h > 0.0) || !(rho2 > 1e-6 * ax.minOffset * ax.minOffset)) return -1;
    const double rho = std::sqrt(rho2);
    const double q = h / rho - 1e-9;
    const int nSides = static_cast<int>(ax.face.size());
    // The faces picked, as bits: at most 128 (a body with more is screened in full).
    if (static_cast<int>(P_.faces().size()) > 128 || Buf::kMaxPolys < 128) return -1;
    std::uint64_t pick[2] = {0, 0};
    int* out = buf_.screened.data();
    if (q <= 1.0) {  // above 1 no side can reach: the sphere is inside all of them
      const double ux = c.x() / rho, uy = c.y() / rho;
      auto dot = [&](int k) { return ax.nx[k] * ux + ax.ny[k] * uy; };
      auto next = [&](int k) { return k + 1 == nSides ? 0 : k + 1; };
      auto prev = [&](int k) { return k == 0 ? nSides - 1 : k - 1; };
      // Climb to the side facing u (one step or none from the bucket's side).
      int j = ax.bucketSide[AxialSides::bucketOf(ux, uy)];
      double dj = dot(j);
      for (int step = 0;; ++step) {
        if (step == 4) return -1;  // not where the bucket promised: let the full screen decide
        const double dr = dot(next(j)), dl = dot(prev(j));
        if (dr > dj && dr >= dl) {
          j = next(j);
          dj = dr;
        } else if (dl > dj) {
          j = prev(j);
          dj = dl;
        } else {
          break;
        }
      }
      // No side facing the sphere within the margin: a sphere inside the prism's inscribed
      // cylinder near a vertex direction. Rare; the full screen decides.
      if (dj < q) return -1;
      int lo = j, run = 1;
      for (int k = next(j); run < nSides && dot(k) >= q; k = next(k)) ++run;
      for (int k = prev(j); run < nSides && dot(k) >= q; k = prev(k)) {
        lo = k;
        ++run;
      }
      for (int i = 0, k = lo; i < run; ++i, k = next(k)) {
        const int f = ax.face[k];
        pick[f >> 6] |= std::uint64_t{1} << (f & 63);
      }
    }
    for (int f : ax.otherFaces) pick[f >> 6] |= std::uint64_t{1} << (f & 63);
    // In ascending face order, as the full screen visits them.
    int n = 0;
    for (int w = 0; w < 2; ++w)
      for (std::uint64_t m = pick[w]; m != 0; m &= m - 1) out[n++] = 64 * w + __builtin_ctzll(m);
    return n;
  }

  // No plane of P reaches K's sphere: the overlap is K itself, its surface, and its
  // vertices for the depth.
  ClipStatus wholeKInside(const Vec3& cK, ClipOutput& out) {
    const Buf& buf = buf_;
    out.volume = K_.volume();
    out.centroid = cK;
    out.areaKtoP.setZero();
    double twiceS = 0.0;
    const int nf = static_cast<int>(K_.faces().size());
    for (int f = 0; f < nf; ++f) {
      const auto loop = K_.faceLoop(f);
      const Vec3& p0 = buf.kv[loop[0]];
      Vec3 area2 = Vec3::Zero();
      for (std::size_t k = 1; k + 1 < loop.size(); ++k)
        area2 += (buf.kv[loop[k]] - p0).cross(buf.kv[loop[k + 1]] - p0);
      twiceS += area2.norm();
    }
    out.surface = 0.5 * twiceS;
    out.pts = buf.kv.data();
    out.nPts = static_cast<int>(K_.vertices().size());
    return ClipStatus::kOverlap;
  }

  // The first plane that cuts works on K's faces straight from their indexed loops: one
  // distance per vertex, and faces wholly outside are never copied. Planes before it that
  // hold all of K are passed over (a face of K lying in one is marked shared).
  ClipStatus firstCut() {
    Buf& buf = buf_;
    const ConvexPolyhedron& K = K_;
    const auto& pFaces = P_.faces();
    const double eps = eps_, dedupe2 = dedupe2_;
    const auto& kFaces = K.faces();
    const int nk = static_cast<int>(K.vertices().size());
    const int nf = static_cast<int>(kFaces.size());
    for (int f = 0; f < nf; ++f) buf.kOrigin[f] = kFromK;
    const int nActive = nActive_;
    int a = a_;
    while (a < nActive) {
      const Plane& pl = pFaces[buf.active[a++]].plane;
      const PlaneSides s = planeDistancesSoA(pl, buf.kx.data(), buf.ky.data(), buf.kz.data(), nk,
                                             eps, buf.kd.data());
      if (!s.in) return ClipStatus::kSeparated;  // all on or outside: zero volume
      if (!s.out) {
        // Nothing to cut. A face lying in the plane belongs to both surfaces (coplanar
        // faces): it must count for neither side of the area vector.
        if (s.on)
          for (int f = 0; f < nf; ++f) {
            bool allOn = true;
            for (int i : kFaces[f].loop) allOn &= buf.kd[i] == 0.0;
            if (allOn) buf.kOrigin[f] = kShared;
          }
        continue;
      }
      a_ = a;
      // One vertex of K inside the plane and none on it: K's tip poking through one face of
      // P, the commonest shallow contact (more than half the channel's). Its faces keep
      // a triangle each, written straight from the vertex's loop turns.
      // The kept vertices (kd <= 0: inside, or on the plane at +0.0) as one bit each, two
      // lanes at a time; the padding lane past an odd nk is masked off.
      if (K.vertexTurnsValid() && nk <= 64) {
        std::uint64_t kept = 0;
        const V2 zero = splat(0.0);
        for (int p = 0; p < nk; p += 2) {
          const M2 k = load2(buf.kd.data() + p) <= zero;
          kept |= static_cast<std::uint64_t>(_mm_movemask_pd(reinterpret_cast<__m128d>(k))) << p;
        }
        if (nk < 64) kept &= (std::uint64_t{1} << nk) - 1;
        // One bit set, without std::has_single_bit: on baseline x86-64 (no popcnt) that is a
        // call into libgcc's __popcountdi2 (0.35 % of the intersect_calls workload).
        if (kept != 0 && (kept & (kept - 1)) == 0) {
          const int tip = std::countr_zero(kept);
          if (buf.kd[tip] < 0.0) return tipCut(tip, pl.normal);
        }
      }
      // Only faces with a vertex on or inside the plane keep anything: those meeting at the
      // kept vertices (in a shallow contact, the few around K's tip).
      int nSel = 0;
      for (int f = 0; f < nf; ++f) buf.kSel[f] = 0;
      // (Each face is written at the end of the list and counted only when new: no branch
      // on the flag, whose pattern is as unpredictable as the contact.)
      for (int i = 0; i < nk; ++i)
        if (buf.kd[i] <= 0.0)
          for (int f : K.vertexFaces(i)) {
            buf.kFaceIds[nSel] = f;
            nSel += buf.kSel[f] ^ 1;
            buf.kSel[f] = 1;
          }
      const IndexedPolys in{K, buf.kFaceIds.data(), buf.kv.data(), buf.kd.data(),
                            buf.kOrigin.data()};
      return clipPolygons(buf, in, nSel, pl.normal, s.on, dedupe2, 0, nPoly_, nPts_);
    }
    a_ = a;
    // No plane cuts K: K inside P, touching some of its faces from inside.
    int nPoly = 0, nPts = 0;
    for (int f = 0; f < nf; ++f) {
      const int c = static_cast<int>(kFaces[f].loop.size());
      if (nPts + c > Buf::kMaxPts) return ClipStatus::kOverflow;
      buf.start[0][nPoly] = nPts;
      buf.count[0][nPoly] = c;
      buf.origin[0][nPoly] = buf.kOrigin[f];
      ++nPoly;
      for (int i : kFaces[f].loop) buf.pts[0][nPts++] = buf.kv[i];
    }
    nPoly_ = nPoly;
    nPts_ = nPts;
    return ClipStatus::kOverlap;
  }

  // The first cut when K's vertex v alone lies inside the plane (outward normal n) and no
  // vertex on it: what clipPolygons makes of v's faces, point for point and bit for bit,
  // without walking their loops. Each face keeps v and the points where its two edges at v
  // leave the half-space, in the order Sutherland-Hodgman emits them (v first where v opens
  // the loop); a cut point is taken from the inside end, as there, so the two faces sharing
  // an edge hold the same bits. The cap is the faces' exit points, in face order, ordered
  // by orderCap as clipPolygons orders them.
  ClipStatus tipCut(int v, const Vec3& n) {
    Buf& buf = buf_;
    const auto faces = K_.vertexFaces(v);
    const auto turns = K_.vertexTurns(v);
    const int d = static_cast<int>(faces.size());
    if (d >= Buf::kMaxPolys || 4 * d > Buf::kMaxPts || d > Buf::kMaxCut)
      return ClipStatus::kOverflow;
    const Vec3& pv = buf.kv[v];
    const double dv = buf.kd[v];
    // Each edge at v once: face q leaves through its edge to t.next, and enters through the
    // edge that face t.inFrom leaves through.
    for (int q = 0; q < d; ++q) {
      const int u = turns[q].next;
      buf.cut[q] = pv + (dv / (dv - buf.kd[u])) * (buf.kv[u] - pv);
    }
    Vec3* outPts = buf.pts[0].data();
    int outN = 0;
    for (int q = 0; q < d; ++q) {
      const auto& t = turns[q];
      const Vec3& xOut = buf.cut[q];
      const Vec3& xIn = buf.cut[t.inFrom];
      buf.start[0][q] = outN;
      buf.count[0][q] = 3;
      buf.origin[0][q] = buf.kOrigin[faces[q]];
      if (t.first) {
        outPts[outN] = pv;
        outPts[outN + 1] = xOut;
        outPts[outN + 2] = xIn;
      } else {
        outPts[outN] = xIn;
        outPts[outN + 1] = pv;
        outPts[outN + 2] = xOut;
      }
      outN += 3;
    }
    nPoly_ = d;
    nPts_ = outN;
    if (d < 3) return ClipStatus::kSeparated;  // as clipPolygons: no closed polytope
    orderCap(buf, d, n);
    buf.start[0][d] = outN;
    buf.count[0][d] = d;
    buf.origin[0][d] = kFromP;
    for (int c = 0; c < d; ++c) outPts[outN++] = buf.cut[c];
    nPoly_ = d + 1;
    nPts_ = outN;
    return ClipStatus::kOverlap;
  }

  // Box around the current polytope: after a cut it is small, and most later planes have
  // it wholly inside (skipped) without a distance per point.
  static void poolBox(const Vec3* q, int nPts, Vec3& c, Vec3& h) {
    Vec3 lo = q[0], hi = q[0];
    for (int p = 1; p < nPts; ++p) {
      lo = lo.cwiseMin(q[p]);
      hi = hi.cwiseMax(q[p]);
    }
    c = 0.5 * (lo + hi);
    h = 0.5 * (hi - lo);
  }

  // The remaining active planes, each on the pooled polygons of the cut before.
  ClipStatus laterCuts() {
    Buf& buf = buf_;
    const auto& pFaces = P_.faces();
    const double eps = eps_, dedupe2 = dedupe2_;
    const int nActive = nActive_;
    int cur = 0, nPoly = nPoly_, nPts = nPts_;
    Vec3 boxC, boxH;
    poolBox(buf.pts[cur].data(), nPts, boxC, boxH);
    for (int a = a_; a < nActive; ++a) {
      const Plane& pl = pFaces[buf.active[a]].plane;
      const Vec3& n = pl.normal;
      {
        const double sc = n.dot(boxC) - pl.offset, ext = n.cwiseAbs().dot(boxH);
        if (sc + ext < -eps) continue;
        if (sc - ext > eps) return ClipStatus::kSeparated;
      }
      const PlaneSides s = planeDistances(pl, buf.pts[cur].data(), nPts, eps, buf.dist.data());
      if (!s.in) return ClipStatus::kSeparated;  // all on or outside: zero volume
      if (!s.out) {
        // Nothing to cut; a polygon lying in the plane is shared (as in firstCut).
        if (s.on)
          for (int q = 0; q < nPoly; ++q) {
            bool allOn = true;
            for (int k = 0; k < buf.count[cur][q] && allOn; ++k)
              allOn = buf.dist[buf.start[cur][q] + k] == 0.0;
            if (allOn) buf.origin[cur][q] = kShared;
          }
        continue;
      }
      const PooledPolys<Buf> in{buf, cur};
      const int nxt = 1 - cur;
      const auto st = clipPolygons(buf, in, nPoly, n, s.on, dedupe2, nxt, nPoly, nPts);
      if (st != ClipStatus::kOverlap) return st;
      cur = nxt;
      poolBox(buf.pts[cur].data(), nPts, boxC, boxH);
    }
    cur_ = cur;
    nPoly_ = nPoly;
    nPts_ = nPts;
    return ClipStatus::kOverlap;
  }

  // Divergence theorem over the final faces, about a point on the polytope: volume,
  // centroid, the whole surface, and the vector areas of K's and P's sides.
  ClipStatus integrate(ClipOutput& out) const {
    const Buf& buf = buf_;
    const int cur = cur_, nPoly = nPoly_;
    const Vec3* pts = buf.pts[cur].data();
    const Vec3 ref = pts[0];
    double sixV = 0.0, twiceS = 0.0;
    Vec3 moment = Vec3::Zero(), sK = Vec3::Zero(), sP = Vec3::Zero();
    // In scalars: a cross product built in memory one component at a time and read back two
    // at a time stalled each face (store-to-load forwarding). The operations and their order
    // are Eigen's (cross, dot as (x + y) + z, norm), so the bits are the same.
    for (int q = 0; q < nPoly; ++q) {
      const int s = buf.start[cur][q], c = buf.count[cur][q];
      const double ax = pts[s].x() - ref.x(), ay = pts[s].y() - ref.y(), az = pts[s].z() - ref.z();
      double px = pts[s + 1].x() - ref.x(), py = pts[s + 1].y() - ref.y(),
             pz = pts[s + 1].z() - ref.z();
      // Twice the vector area, edge by edge.
      double sx = ay * pz - az * py, sy = az * px - ax * pz, sz = ax * py - ay * px;
      for (int k = 2; k < c; ++k) {
        const double nx = pts[s + k].x() - ref.x(), ny = pts[s + k].y() - ref.y(),
                     nz = pts[s + k].z() - ref.z();
        const double cx = py * nz - pz * ny, cy = pz * nx - px * nz, cz = px * ny - py * nx;
        sx += cx;
        sy += cy;
        sz += cz;
        const double det = (ax * cx + ay * cy) + az * cz;
        sixV += det;
        moment.x() += det * ((ax + px) + nx);
        moment.y() += det * ((ay + py) + ny);
        moment.z() += det * ((az + pz) + nz);
        px = nx;
        py = ny;
        pz = nz;
      }
      sx += py * az - pz * ay;
      sy += pz * ax - px * az;
      sz += px * ay - py * ax;
      // Every face of the overlap once, whatever its origin: a shared face is one polygon.
      twiceS += std::sqrt((sx * sx + sy * sy) + sz * sz);
      double* const side = buf.origin[cur][q] == kFromK   ? sK.data()
                           : buf.origin[cur][q] == kFromP ? sP.data()
                                                          : nullptr;
      if (side != nullptr) {
        side[0] += sx;
        side[1] += sy;
        side[2] += sz;
      }
    }
    if (!(sixV > 0.0)) return ClipStatus::kSeparated;
    out.volume = sixV / 6.0;
    out.centroid = ref + moment / (4.0 * sixV);
    out.areaKtoP = 0.25 * (sK - sP);  // 1/2 (S_K - S_P), S = area2 / 2
    out.surface = 0.5 * twiceS;
    out.pts = pts;
    out.nPts = nPts_;
    return ClipStatus::kOverlap;
  }

  Buf& buf_;
  const ConvexPolyhedron& K_;
  const ConvexPolyhedron& P_;
  const double eps_, dedupe2_;
  int nActive_ = 0;  // P's planes that cut K's sphere, in buf_.active
  int a_ = 0;        // the next of them to cut with
  int cur_ = 0;      // the pool holding the current polygons
  int nPoly_ = 0, nPts_ = 0;
};

// -1: clip a, 1: clip b, 0: indistinguishable. The smaller body (circumradius) is
// clipped: its vertices are screened against the larger body's planes, of which only the
// few near the contact cut it (a grain against a 1 mm ingot brick or the 64-sided wire:
// one or two planes, instead of most of the grain's planes cutting the big body). Then
// fewer faces, then a tie-break that does not depend on the argument order, so
// intersect(a,b) and intersect(b,a) run the very same arithmetic.
int chooseClipped(const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b,
                  const Pose& pb) {
  auto cmp = [](double x, double y) { return x < y ? -1 : (x > y ? 1 : 0); };
  if (int c = cmp(a.circumradius(), b.circumradius())) return c;
  if (a.faces().size() != b.faces().size()) return a.faces().size() < b.faces().size() ? -1 : 1;
  if (a.vertices().size() != b.vertices().size())
    return a.vertices().size() < b.vertices().size() ? -1 : 1;
  for (int k = 0; k < 3; ++k)
    if (int c = cmp(pa.position[k], pb.position[k])) return c;
  for (int k = 0; k < 4; ++k)
    if (int c = cmp(pa.rotation.coeffs()[k], pb.rotation.coeffs()[k])) return c;
  if (int c = cmp(a.volume(), b.volume())) return c;
  for (std::size_t i = 0; i < a.vertices().size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (int c = cmp(a.vertices()[i][k], b.vertices()[i][k])) return c;
  return 0;
}

using StackBuffers = ClipBuffers<128, 1024>;  // ~100 KB of stack
using HeapBuffers = ClipBuffers<2048, 65536>;

}  // namespace

ContactGeometry intersect(const ConvexPolyhedron& a, const Pose& poseA, const ConvexPolyhedron& b,
                          const Pose& poseB) {
  ContactGeometry g;
  if (a.empty() || b.empty()) return g;
  {
    const Vec3 sA = a.boundingCentreAtOrigin() ? poseA.position : poseA.toWorld(a.boundingCentre());
    const Vec3 sB = b.boundingCentreAtOrigin() ? poseB.position : poseB.toWorld(b.boundingCentre());
    const double rSum = a.boundingRadius() + b.boundingRadius();
    if ((sB - sA).squaredNorm() > rSum * rSum) return g;
  }

  const bool kIsA = chooseClipped(a, poseA, b, poseB) <= 0;
  const ConvexPolyhedron& K = kIsA ? a : b;
  const ConvexPolyhedron& P = kIsA ? b : a;
  const Pose& poseK = kIsA ? poseA : poseB;
  const Pose& poseP = kIsA ? poseB : poseA;
  const Mat3 RK = poseK.rotation.toRotationMatrix();
  const Mat3 RP = poseP.rotation.toRotationMatrix();
  const Mat3 Rrel = RP.transpose() * RK;
  const Vec3 trel = RP.transpose() * (poseK.position - poseP.position);
  const double eps =
      kOnPlaneRel * (K.circumradius() + P.circumradius() + P.centroid().norm() + trel.norm());

  ClipOutput out;
  StackBuffers buf;
  ClipStatus st = Clipper<StackBuffers>(buf, K, P, eps).run(Rrel, trel, out);
  if (st == ClipStatus::kOverflow) {
    // Bodies with very many faces: once per thread, a large heap workspace.
    thread_local std::unique_ptr<HeapBuffers> heap;
    if (!heap) heap = std::make_unique<HeapBuffers>();
    st = Clipper<HeapBuffers>(*heap, K, P, eps).run(Rrel, trel, out);
  }
  if (st != ClipStatus::kOverlap || !(out.volume > 0.0)) return g;

  g.overlapping = true;
  g.volume = out.volume;
  g.centroid = RP * out.centroid + poseP.position;
  const Vec3 areaKtoP = RP * out.areaKtoP;
  const double area = areaKtoP.norm();
  const double rMin = std::min(K.circumradius(), P.circumradius());
  // Below this the area vector is round-off (containment: the overlap is one body's whole
  // closed surface); then fall back to the centre-to-centre direction.
  const double areaTol = 1e-12 * rMin * rMin;
  Vec3 nKtoP;
  if (area > areaTol) {
    nKtoP = areaKtoP / area;
  } else {
    const Vec3 d = poseP.toWorld(P.centroid()) - poseK.toWorld(K.centroid());
    const double dn = d.norm();
    nKtoP = dn > 0.0 ? Vec3(d / dn) : Vec3(Vec3::UnitX());
  }
  g.area = area;
  g.normal = kIsA ? nKtoP : Vec3(-nKtoP);
  g.surface = out.surface;
  // Depth: the extent along K->P's normal (never the argument-order dependent g.normal,
  // so intersect(b, a) gives the same bits), over the final points in P's frame.
  {
    const Vec3 nP = RP.transpose() * nKtoP;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int p = 0; p < out.nPts; ++p) {
      const double d = nP.dot(out.pts[p]);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    g.depth = out.nPts > 0 ? hi - lo : 0.0;
  }
  return g;
}

TouchBracket firstTouch(const ConvexPolyhedron& moving, Pose pose, const ConvexPolyhedron& fixed,
                        const Pose& fixedPose, const Vec3& origin, const Vec3& dir, double lo,
                        double hi, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    const double mid = 0.5 * (lo + hi);
    pose.position = origin + mid * dir;
    (intersect(moving, pose, fixed, fixedPose).overlapping ? lo : hi) = mid;
  }
  return {lo, hi};
}

CarriedOverlap carryFrom(const ContactGeometry& g, const Pose& poseA, const Pose& poseB) {
  CarriedOverlap c;
  c.centroidA = poseA.toBody(g.centroid);
  c.centroidB = poseB.toBody(g.centroid);
  c.normalA = poseA.rotation.conjugate() * g.normal;
  c.normalB = poseB.rotation.conjugate() * g.normal;
  c.volume = g.volume;
  c.depth = g.depth;
  // 1 for a prism along the normal (V = A_c delta), 3 for a cone on the loop; outside that
  // range (a loop off the overlap's widest section) the nearer end.
  c.exponent = std::clamp(g.area * g.depth / g.volume, 1.0, 3.0);
  c.shape = g.depth * g.surface / g.volume;
  c.rootArea = std::sqrt(g.area);
  return c;
}

bool carryTo(const CarriedOverlap& c, const Pose& poseA, const Pose& poseB, double tolerance,
             ContactGeometry& g) {
  const Vec3 pA = poseA.toWorld(c.centroidA), pB = poseB.toWorld(c.centroidB);
  const Vec3 u = pB - pA;
  const Vec3 nA = poseA.rotation * c.normalA, nB = poseB.rotation * c.normalB;
  const double limit = tolerance * c.depth;
  // The tilt |nA - nB| (the relative rotation's angle about axes across the normal) moves the
  // overlap's rim by about that angle times its half-width.
  if (!(u.squaredNorm() <= limit * limit &&
        (nA - nB).squaredNorm() * c.rootArea * c.rootArea <= limit * limit))
    return false;
  const Vec3 n = (nA + nB).normalized();
  const double depth = c.depth - n.dot(u);  // u along +n: B moves away from A
  if (!(depth > 0.0)) return false;         // only for a tolerance of 1 or more
  const double volume = c.volume * std::pow(depth / c.depth, c.exponent);
  g.overlapping = true;
  g.volume = volume;
  g.centroid = 0.5 * (pA + pB);
  g.normal = n;
  g.area = c.exponent * volume / depth;
  g.surface = c.shape * volume / depth;
  g.depth = depth;
  return true;
}

}  // namespace kerf::geom
