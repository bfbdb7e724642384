// Overlap of two convex polyhedra (MODEL.md 3). The hot path of every contact: no heap
// allocation once warm, fixed-capacity stack buffers, one clip per active plane.
//
// Method: the smaller body (K, see chooseClipped) is clipped by the face planes of the
// other (P), in P's body frame. K's face polygons are clipped one plane at a time (Sutherland-
// Hodgman); the cut points of each plane form the "cap", the part of P's face inside the
// current polytope. At the end the polygons are the overlap polytope's faces, each tagged
// with the surface it came from, and the divergence theorem gives V and its centroid.
// The vector area of the intersection-line loop (MODEL.md 3) equals the vector area of
// the faces from A's surface, and minus that of the faces from B's surface (the overlap is
// closed); we use half their difference, which treats both bodies alike. The same pass sums
// the face areas into the whole surface S, and once the normal is known one pass over the
// final points gives the depth along it (both for the Nassauer & Kuna law, MODEL.md 3).
#include "kerf/geom/intersection.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

namespace kerf::geom {
namespace {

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
  std::array<double, MaxPts> kd;               // their distances to the first cutting plane
  std::array<std::uint8_t, MaxPolys> kOrigin;  // K's faces: kFromK or kShared
  std::array<std::uint8_t, MaxPolys> kSel;     // K's faces taken into the first cut
  std::array<int, MaxPolys> kFaceIds;
  std::array<int, MaxPolys> active;  // P's planes that cut K
  std::array<double, MaxPolys> activeKey;
};

enum class ClipStatus { kSeparated, kOverlap, kOverflow };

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

// Monotone in atan2(y, x) over [0, 4): orders points by angle without a transcendental.
inline double pseudoAngle(double x, double y) {
  const double s = std::abs(x) + std::abs(y);
  if (s == 0.0) return 0.0;
  if (y >= 0.0) return x >= 0.0 ? y / s : 1.0 - x / s;
  return x < 0.0 ? 2.0 - y / s : 3.0 + x / s;
}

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

// One Sutherland-Hodgman pass of every polygon against the plane with outward normal n
// (distances already computed and snapped: exactly 0 within the on-plane tolerance),
// writing the kept parts and the cap into pool `nxt`.
template <class Buf, class Polys>
ClipStatus clipPolygons(Buf& buf, const Polys& in, int nPolyIn, const Vec3& n, bool anyOnPlane,
                        double dedupe2, int nxt, int& nPolyOut, int& nPtsOut) {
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
  // The cap: the cut points are the vertices of a convex polygon in the plane; order
  // them counter-clockwise about the outward normal n.
  if (nCut >= 3) {
    if (outPoly == Buf::kMaxPolys || outN + nCut > Buf::kMaxPts) return ClipStatus::kOverflow;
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

template <class Buf>
ClipStatus clipCore(Buf& buf, const ConvexPolyhedron& K, const Mat3& Rrel, const Vec3& trel,
                    const ConvexPolyhedron& P, double eps, ClipOutput& out) {
  const auto& kVerts = K.vertices();
  const auto& kFaces = K.faces();
  const int nk = static_cast<int>(kVerts.size());
  const int nf = static_cast<int>(kFaces.size());
  if (nk > Buf::kMaxPts || nf > Buf::kMaxPolys) return ClipStatus::kOverflow;
  for (int i = 0; i < nk; ++i) buf.kv[i] = Rrel * kVerts[i] + trel;
  const Vec3 cK = Rrel * K.centroid() + trel;
  const double rK = K.circumradius();

  // Screening with K's bounding sphere, one dot product a plane: a plane with the sphere
  // strictly inside never cuts; one with the sphere on or outside separates. The planes
  // left are taken in order of how far K's centre lies outside them: in a shallow contact
  // the first is the face K pokes through, its cut leaves only K's small tip, and most
  // later planes then hold that tip's box wholly inside and are skipped at once.
  const auto& pFaces = P.faces();
  const int np = static_cast<int>(pFaces.size());
  int nActive = 0;
  for (int j = 0; j < np; ++j) {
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
  if (nActive == 0) {  // K lies inside P
    out.volume = K.volume();
    out.centroid = cK;
    out.areaKtoP.setZero();
    // The overlap is K itself: its surface, and its vertices for the depth.
    double twiceS = 0.0;
    for (int f = 0; f < nf; ++f) {
      const auto loop = K.faceLoop(f);
      const Vec3& p0 = buf.kv[loop[0]];
      Vec3 area2 = Vec3::Zero();
      for (std::size_t k = 1; k + 1 < loop.size(); ++k)
        area2 += (buf.kv[loop[k]] - p0).cross(buf.kv[loop[k + 1]] - p0);
      twiceS += area2.norm();
    }
    out.surface = 0.5 * twiceS;
    out.pts = buf.kv.data();
    out.nPts = nk;
    return ClipStatus::kOverlap;
  }

  const double dedupe2 = (1e2 * eps) * (1e2 * eps);
  int cur = 0, nPoly = 0, nPts = 0, a = 0;
  for (int f = 0; f < nf; ++f) buf.kOrigin[f] = kFromK;

  // The first plane that cuts works on K's faces straight from their indexed loops: one
  // distance per vertex, and faces wholly outside are never copied.
  bool pooled = false;
  while (a < nActive && !pooled) {
    const Plane& pl = pFaces[buf.active[a++]].plane;
    bool hasIn = false, hasOut = false, hasOn = false;
    for (int i = 0; i < nk; ++i) {
      double d = pl.normal.dot(buf.kv[i]) - pl.offset;
      if (d > eps) {
        hasOut = true;
      } else if (d < -eps) {
        hasIn = true;
      } else {
        d = 0.0;
        hasOn = true;
      }
      buf.kd[i] = d;
    }
    if (!hasIn) return ClipStatus::kSeparated;  // all on or outside: zero volume
    if (!hasOut) {
      // Nothing to cut. A face lying in the plane belongs to both surfaces (coplanar
      // faces): it must count for neither side of the area vector.
      if (hasOn)
        for (int f = 0; f < nf; ++f) {
          bool allOn = true;
          for (int i : kFaces[f].loop) allOn &= buf.kd[i] == 0.0;
          if (allOn) buf.kOrigin[f] = kShared;
        }
      continue;
    }
    // Only faces with a vertex on or inside the plane keep anything: those meeting at the
    // kept vertices (in a shallow contact, the few around K's tip).
    int nSel = 0;
    for (int f = 0; f < nf; ++f) buf.kSel[f] = 0;
    for (int i = 0; i < nk; ++i)
      if (buf.kd[i] <= 0.0)
        for (int f : K.vertexFaces(i))
          if (!buf.kSel[f]) {
            buf.kSel[f] = 1;
            buf.kFaceIds[nSel++] = f;
          }
    const IndexedPolys in{K, buf.kFaceIds.data(), buf.kv.data(), buf.kd.data(), buf.kOrigin.data()};
    const auto st = clipPolygons(buf, in, nSel, pl.normal, hasOn, dedupe2, 0, nPoly, nPts);
    if (st != ClipStatus::kOverlap) return st;
    pooled = true;
  }
  if (!pooled) {  // no plane cuts K: K inside P, touching some of its faces from inside
    for (int f = 0; f < nf; ++f) {
      const int c = static_cast<int>(kFaces[f].loop.size());
      if (nPts + c > Buf::kMaxPts) return ClipStatus::kOverflow;
      buf.start[0][nPoly] = nPts;
      buf.count[0][nPoly] = c;
      buf.origin[0][nPoly] = buf.kOrigin[f];
      ++nPoly;
      for (int i : kFaces[f].loop) buf.pts[0][nPts++] = buf.kv[i];
    }
  }

  // Box around the current polytope: after a cut it is small, and most later planes have
  // it wholly inside (skipped) without a distance per point.
  auto poolBox = [&](Vec3& c, Vec3& h) {
    const Vec3* q = buf.pts[cur].data();
    Vec3 lo = q[0], hi = q[0];
    for (int p = 1; p < nPts; ++p) {
      lo = lo.cwiseMin(q[p]);
      hi = hi.cwiseMax(q[p]);
    }
    c = 0.5 * (lo + hi);
    h = 0.5 * (hi - lo);
  };
  Vec3 boxC, boxH;
  poolBox(boxC, boxH);
  for (; a < nActive; ++a) {
    const Plane& pl = pFaces[buf.active[a]].plane;
    const Vec3& n = pl.normal;
    {
      const double sc = n.dot(boxC) - pl.offset, ext = n.cwiseAbs().dot(boxH);
      if (sc + ext < -eps) continue;
      if (sc - ext > eps) return ClipStatus::kSeparated;
    }
    const Vec3* pts = buf.pts[cur].data();
    bool hasIn = false, hasOut = false, hasOn = false;
    for (int p = 0; p < nPts; ++p) {
      double d = n.dot(pts[p]) - pl.offset;
      if (d > eps) {
        hasOut = true;
      } else if (d < -eps) {
        hasIn = true;
      } else {
        d = 0.0;
        hasOn = true;
      }
      buf.dist[p] = d;
    }
    if (!hasIn) return ClipStatus::kSeparated;  // all on or outside: zero volume
    if (!hasOut) {
      // Nothing to cut. A face lying in the plane belongs to both surfaces (coplanar
      // faces): it must count for neither side of the area vector.
      if (hasOn)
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
    const auto st = clipPolygons(buf, in, nPoly, n, hasOn, dedupe2, nxt, nPoly, nPts);
    if (st != ClipStatus::kOverlap) return st;
    cur = nxt;
    poolBox(boxC, boxH);
  }

  // Divergence theorem over the final faces, about a point on the polytope.
  const Vec3* pts = buf.pts[cur].data();
  const Vec3 ref = pts[0];
  double sixV = 0.0, twiceS = 0.0;
  Vec3 moment = Vec3::Zero(), sK = Vec3::Zero(), sP = Vec3::Zero();
  for (int q = 0; q < nPoly; ++q) {
    const int s = buf.start[cur][q], c = buf.count[cur][q];
    const Vec3 a0 = pts[s] - ref;
    Vec3 prev = pts[s + 1] - ref;
    Vec3 area2 = a0.cross(prev);  // twice the vector area, edge by edge
    for (int k = 2; k < c; ++k) {
      const Vec3 next = pts[s + k] - ref;
      const Vec3 cr = prev.cross(next);
      area2 += cr;
      const double det = a0.dot(cr);
      sixV += det;
      moment += det * (a0 + prev + next);
      prev = next;
    }
    area2 += prev.cross(a0);
    // Every face of the overlap once, whatever its origin: a shared face is one polygon.
    twiceS += area2.norm();
    if (buf.origin[cur][q] == kFromK)
      sK += area2;
    else if (buf.origin[cur][q] == kFromP)
      sP += area2;
  }
  if (!(sixV > 0.0)) return ClipStatus::kSeparated;
  out.volume = sixV / 6.0;
  out.centroid = ref + moment / (4.0 * sixV);
  out.areaKtoP = 0.25 * (sK - sP);  // 1/2 (S_K - S_P), S = area2 / 2
  out.surface = 0.5 * twiceS;
  out.pts = pts;
  out.nPts = nPts;
  return ClipStatus::kOverlap;
}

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
  ClipStatus st = clipCore(buf, K, Rrel, trel, P, eps, out);
  if (st == ClipStatus::kOverflow) {
    // Bodies with very many faces: once per thread, a large heap workspace.
    thread_local std::unique_ptr<HeapBuffers> heap;
    if (!heap) heap = std::make_unique<HeapBuffers>();
    st = clipCore(*heap, K, Rrel, trel, P, eps, out);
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

namespace {
// True when A lies entirely below B along the world axis (A's max + margin < B's min):
// the axis is turned into each body frame once, then one pass over the vertices each.
inline bool separatedAlong(const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b,
                           const Pose& pb, const Vec3& axis, double margin) {
  const double aHi = a.maxProjection(pa.rotation.conjugate() * axis) + pa.position.dot(axis);
  const double bLo = b.minProjection(pb.rotation.conjugate() * axis) + pb.position.dot(axis);
  return aHi + margin < bLo;
}

// Face normals of `f` (in f's frame): is `o` (vertices mapped into f's frame by R, t)
// entirely outside one of them? For f's own normal its support is the plane offset, so
// only `o` is projected. Returns the face index or -1.
int separatingFace(const ConvexPolyhedron& f, const ConvexPolyhedron& o, const Mat3& R,
                   const Vec3& t, double margin) {
  const auto& faces = f.faces();
  for (int j = 0; j < static_cast<int>(faces.size()); ++j) {
    const Vec3& n = faces[j].plane.normal;
    if (o.minProjection(R.transpose() * n) + n.dot(t) > faces[j].plane.offset + margin) return j;
  }
  return -1;
}
}  // namespace

bool provablySeparated(const ConvexPolyhedron& a, const Pose& poseA, const ConvexPolyhedron& b,
                       const Pose& poseB, SeparationCache& cache) {
  if (a.empty() || b.empty()) return true;
  const Vec3 cA = a.boundingCentreAtOrigin() ? poseA.position : poseA.toWorld(a.boundingCentre());
  const Vec3 cB = b.boundingCentreAtOrigin() ? poseB.position : poseB.toWorld(b.boundingCentre());
  const Vec3 d = cB - cA;
  const double rSum = a.boundingRadius() + b.boundingRadius();
  const double dist2 = d.squaredNorm();
  if (dist2 > rSum * rSum) return true;
  // A gap this small is not trusted as a separation (round-off of the projections).
  const double margin = 1e-12 * rSum;
  if (cache.valid && separatedAlong(a, poseA, b, poseB, cache.axisWorld, margin)) return true;

  if (dist2 > 0.0) {
    const Vec3 axis = d / std::sqrt(dist2);
    if (separatedAlong(a, poseA, b, poseB, axis, margin)) {
      cache.axisWorld = axis;
      cache.valid = true;
      return true;
    }
  }
  const Mat3 RA = poseA.rotation.toRotationMatrix();
  const Mat3 RB = poseB.rotation.toRotationMatrix();
  // B in A's frame: x_A = RA^T RB x_B + RA^T (tB - tA).
  const Mat3 RBA = RA.transpose() * RB;
  const Vec3 tBA = RA.transpose() * (poseB.position - poseA.position);
  if (int j = separatingFace(a, b, RBA, tBA, margin); j >= 0) {
    cache.axisWorld = RA * a.faces()[j].plane.normal;  // A below B along A's normal
    cache.valid = true;
    return true;
  }
  const Mat3 RAB = RBA.transpose();
  const Vec3 tAB = RB.transpose() * (poseA.position - poseB.position);
  if (int j = separatingFace(b, a, RAB, tAB, margin); j >= 0) {
    cache.axisWorld = -(RB * b.faces()[j].plane.normal);  // B below A along B's normal
    cache.valid = true;
    return true;
  }
  cache.valid = false;
  return false;
}

}  // namespace kerf::geom
