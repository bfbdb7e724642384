// Construction of convex polyhedra. Not on the hot path: bodies are built once (grains,
// wire bricks) or once per process step (ingot elements), so clarity and robustness win
// over speed here. The representation during construction is "vertices + planes"; face
// loops are re-derived from plane membership, which keeps the topology consistent even
// when a cut passes (nearly) through existing vertices.
#include "kerf/geom/convex_polyhedron.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

namespace kerf::geom {
namespace {

// Relative tolerance for merging vertices and for "vertex lies on plane" during
// construction. Far above double round-off (1e-16) after a dozen successive cuts, far
// below any feature a grain generator or ingot profile makes on purpose.
constexpr double kBuildTolRel = 1e-9;

double bodyScale(const std::vector<Vec3>& verts) {
  if (verts.empty()) return 0.0;
  Vec3 lo = verts.front(), hi = verts.front();
  for (const auto& v : verts) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // Include the distance from the origin so that a small body far from the origin still
  // gets a tolerance above the round-off of its coordinates.
  return std::max((hi - lo).norm(), 1e-3 * std::max(hi.norm(), lo.norm()));
}

// Any unit vector perpendicular to n.
Vec3 perpendicular(const Vec3& n) {
  const Vec3 t = std::abs(n.x()) < 0.6 ? Vec3::UnitX() : Vec3::UnitY();
  return n.cross(t).normalized();
}

}  // namespace

ConvexPolyhedron ConvexPolyhedron::box(const Vec3& h) {
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i)
    v.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  std::vector<Plane> p = {{Vec3::UnitX(), h.x()}, {-Vec3::UnitX(), h.x()},
                          {Vec3::UnitY(), h.y()}, {-Vec3::UnitY(), h.y()},
                          {Vec3::UnitZ(), h.z()}, {-Vec3::UnitZ(), h.z()}};
  return fromVerticesAndPlanes(std::move(v), std::move(p));
}

ConvexPolyhedron ConvexPolyhedron::prism(int sides, double radius, double halfLength) {
  std::vector<Vec2> poly;
  sides = std::max(sides, 3);
  for (int k = 0; k < sides; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / sides;
    poly.emplace_back(radius * std::cos(phi), radius * std::sin(phi));
  }
  return extrudedPolygon(poly, -halfLength, halfLength);
}

ConvexPolyhedron ConvexPolyhedron::extrudedPolygon(std::span<const Vec2> poly, double zMin,
                                                   double zMax) {
  const int n = static_cast<int>(poly.size());
  if (n < 3 || !(zMax > zMin)) return {};
  std::vector<Vec3> v;
  std::vector<Plane> p;
  for (const auto& q : poly) {
    v.emplace_back(q.x(), q.y(), zMin);
    v.emplace_back(q.x(), q.y(), zMax);
  }
  p.push_back({Vec3::UnitZ(), zMax});
  p.push_back({-Vec3::UnitZ(), -zMin});
  for (int i = 0; i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    const Vec2 e = b - a;
    const double len = e.norm();
    if (len <= 0.0) continue;
    const Vec3 normal(e.y() / len, -e.x() / len, 0.0);  // outward for a CCW polygon
    p.push_back({normal, normal.x() * a.x() + normal.y() * a.y()});
  }
  return fromVerticesAndPlanes(std::move(v), std::move(p));
}

std::optional<ConvexPolyhedron> ConvexPolyhedron::fromHalfSpaces(std::span<const Plane> planes,
                                                                 double bound) {
  ConvexPolyhedron body = box(Vec3::Constant(bound));
  for (const auto& pl : planes) {
    const double len = pl.normal.norm();
    if (!(len > 0.0)) continue;
    body = body.clipped({pl.normal / len, pl.offset / len});
    if (body.empty()) return std::nullopt;
  }
  // Unbounded (within `bound`): some vertex still lies on the starting box.
  const double lim = bound * (1.0 - 1e-9);
  for (const auto& v : body.vertices())
    if (v.cwiseAbs().maxCoeff() >= lim) return std::nullopt;
  return body;
}

ConvexPolyhedron ConvexPolyhedron::clipped(const Plane& plane) const {
  if (empty()) return {};
  const double len = plane.normal.norm();
  if (!(len > 0.0)) return *this;
  const Plane pl{plane.normal / len, plane.offset / len};
  const double tol = kBuildTolRel * bodyScale(vertices_);
  std::vector<double> d(vertices_.size());
  bool anyOut = false, anyIn = false;
  for (std::size_t i = 0; i < vertices_.size(); ++i) {
    d[i] = pl.signedDistance(vertices_[i]);
    anyOut |= d[i] > tol;
    anyIn |= d[i] < -tol;
  }
  if (!anyOut) return *this;
  if (!anyIn) return {};  // all on or outside: nothing of positive volume is left
  std::vector<Vec3> cand;
  for (std::size_t i = 0; i < vertices_.size(); ++i)
    if (d[i] <= tol) cand.push_back(vertices_[i]);
  for (const auto& [i, j] : edges_) {
    const bool iIn = d[i]<-tol, jIn = d[j]<-tol, iOut = d[i]> tol, jOut = d[j]> tol;
    if ((iIn && jOut) || (jIn && iOut)) {
      const int in = iIn ? i : j, out = iIn ? j : i;
      const double t = d[in] / (d[in] - d[out]);
      cand.push_back(vertices_[in] + t * (vertices_[out] - vertices_[in]));
    }
  }
  std::vector<Plane> planes;
  for (const auto& f : faces_) planes.push_back(f.plane);
  planes.push_back(pl);
  return fromVerticesAndPlanes(std::move(cand), std::move(planes));
}

ConvexPolyhedron ConvexPolyhedron::transformed(const Pose& pose) const {
  ConvexPolyhedron r = *this;
  const Mat3 R = pose.rotation.normalized().toRotationMatrix();
  for (auto& v : r.vertices_) v = R * v + pose.position;
  for (auto& f : r.faces_) {
    f.plane.normal = R * f.plane.normal;
    f.plane.offset += f.plane.normal.dot(pose.position);
  }
  r.finalize();
  return r;
}

ConvexPolyhedron ConvexPolyhedron::scaled(double factor) const {
  ConvexPolyhedron r = *this;
  if (!(factor > 0.0)) return {};
  for (auto& v : r.vertices_) v *= factor;
  for (auto& f : r.faces_) f.plane.offset *= factor;
  r.finalize();
  return r;
}

ConvexPolyhedron ConvexPolyhedron::centredPrincipal(Pose* frame) const {
  const Mat3 R = mass_.principalAxes;  // columns: principal directions, det +1
  const Vec3 c = mass_.centroid;
  // body' = R^T (v - c)  <=>  v = R body' + c, i.e. the pose (c, R) maps back.
  Pose p;
  p.position = c;
  p.rotation = Quat(R).normalized();
  if (frame) *frame = p;
  ConvexPolyhedron r = *this;
  for (auto& v : r.vertices_) v = R.transpose() * (v - c);
  for (auto& f : r.faces_) {
    f.plane.normal = (R.transpose() * f.plane.normal).normalized();
    f.plane.offset -= (R * f.plane.normal).dot(c);
  }
  r.finalize();
  return r;
}

double ConvexPolyhedron::equivalentDiameter() const {
  return std::cbrt(6.0 * mass_.volume / std::numbers::pi);
}

int ConvexPolyhedron::eulerCharacteristic() const {
  return static_cast<int>(vertices_.size()) - static_cast<int>(edges_.size()) +
         static_cast<int>(faces_.size());
}

double ConvexPolyhedron::extent(const Vec3& direction) const {
  if (vertices_.empty()) return 0.0;
  double lo = vertices_.front().dot(direction), hi = lo;
  for (const auto& v : vertices_) {
    const double s = v.dot(direction);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  return hi - lo;
}

ConvexPolyhedron ConvexPolyhedron::fromFacePolygons(const std::vector<std::vector<Vec3>>& polys,
                                                    const std::vector<Plane>& planes) {
  std::vector<Vec3> cand;
  for (const auto& p : polys) cand.insert(cand.end(), p.begin(), p.end());
  return fromVerticesAndPlanes(std::move(cand), planes);
}

namespace {

// The side index of a prism along z (see AxialSides), or none: every face normal must be
// exactly perpendicular to z (a side) or exactly along it (a cap), with enough sides.
std::shared_ptr<const AxialSides> buildAxialSides(const std::vector<Face>& faces) {
  auto ax = std::make_shared<AxialSides>();
  std::vector<std::pair<double, int>> sides;
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    const Vec3& n = faces[f].plane.normal;
    if (n.z() == 0.0)
      sides.emplace_back(std::atan2(n.y(), n.x()), f);
    else if (n.x() == 0.0 && n.y() == 0.0)
      ax->otherFaces.push_back(f);
    else
      return nullptr;
  }
  if (static_cast<int>(sides.size()) < AxialSides::kMinSides) return nullptr;
  std::sort(sides.begin(), sides.end());
  ax->minOffset = std::numeric_limits<double>::infinity();
  for (const auto& [angle, f] : sides) {
    ax->face.push_back(f);
    ax->nx.push_back(faces[f].plane.normal.x());
    ax->ny.push_back(faces[f].plane.normal.y());
    ax->minOffset = std::min(ax->minOffset, faces[f].plane.offset);
  }
  // Each bucket starts the search at the side facing the middle of its pseudo-angle range
  // (the inverse of pseudoAngle, quadrant by quadrant).
  for (int b = 0; b < AxialSides::kBuckets; ++b) {
    const double pa = (b + 0.5) * (4.0 / AxialSides::kBuckets);
    const int q = static_cast<int>(pa);
    const double t = pa - q;
    const Vec2 dir = q == 0   ? Vec2(1.0 - t, t)
                     : q == 1 ? Vec2(-t, 1.0 - t)
                     : q == 2 ? Vec2(t - 1.0, -t)
                              : Vec2(t, t - 1.0);
    int best = 0;
    for (int k = 1; k < static_cast<int>(ax->face.size()); ++k)
      if (ax->nx[k] * dir.x() + ax->ny[k] * dir.y() >
          ax->nx[best] * dir.x() + ax->ny[best] * dir.y())
        best = k;
    ax->bucketSide.push_back(best);
  }
  return ax;
}

}  // namespace

void ConvexPolyhedron::finalize() {
  edges_.clear();
  edgeFaces_.clear();
  std::map<std::pair<int, int>, std::pair<int, int>> edgeMap;
  for (int f = 0; f < static_cast<int>(faces_.size()); ++f) {
    const auto& loop = faces_[f].loop;
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      const auto key = std::minmax(a, b);
      auto [it, inserted] = edgeMap.try_emplace({key.first, key.second}, f, -1);
      if (!inserted) it->second.second = f;
    }
  }
  for (const auto& [e, fs] : edgeMap) {
    edges_.push_back(e);
    edgeFaces_.push_back(fs);
  }
  std::vector<std::vector<Vec3>> polys;
  polys.reserve(faces_.size());
  for (const auto& f : faces_) {
    std::vector<Vec3> poly;
    for (int i : f.loop) poly.push_back(vertices_[i]);
    polys.push_back(std::move(poly));
  }
  mass_ = massPropertiesOf(polys);
  circumradius_ = 0.0;
  for (const auto& v : vertices_)
    circumradius_ = std::max(circumradius_, (v - mass_.centroid).norm());

  const int nv = static_cast<int>(vertices_.size());
  loopStart_.assign(1, 0);
  loopIndex_.clear();
  std::vector<std::vector<int>> vf(nv);
  for (int f = 0; f < static_cast<int>(faces_.size()); ++f) {
    for (int i : faces_[f].loop) {
      loopIndex_.push_back(i);
      vf[i].push_back(f);
    }
    loopStart_.push_back(static_cast<int>(loopIndex_.size()));
  }
  vertexFaceStart_.assign(1, 0);
  vertexFaceIndex_.clear();
  vertexTurn_.clear();
  turnsValid_ = true;
  for (int v = 0; v < nv; ++v) {
    vertexFaceIndex_.insert(vertexFaceIndex_.end(), vf[v].begin(), vf[v].end());
    vertexFaceStart_.push_back(static_cast<int>(vertexFaceIndex_.size()));
    for (int f : vf[v]) {
      const auto& loop = faces_[f].loop;
      const std::size_t c = loop.size();
      LoopTurn t;
      int seen = 0;
      for (std::size_t k = 0; k < c; ++k)
        if (loop[k] == v) {
          ++seen;
          t.prev = loop[(k + c - 1) % c];
          t.next = loop[(k + 1) % c];
          t.first = k == 0;
        }
      turnsValid_ = turnsValid_ && seen == 1 && c >= 3;
      vertexTurn_.push_back(t);
    }
    // The face sharing each face's entry edge: the one whose next vertex is its prev.
    const std::size_t first = vertexTurn_.size() - vf[v].size();
    for (std::size_t q = first; q < vertexTurn_.size(); ++q) {
      int from = -1;
      for (std::size_t r = first; r < vertexTurn_.size(); ++r)
        if (vertexTurn_[r].next == vertexTurn_[q].prev) from = static_cast<int>(r - first);
      turnsValid_ = turnsValid_ && from >= 0;
      vertexTurn_[q].inFrom = std::max(from, 0);
    }
  }
  // Bounding sphere for the separation tests: centred on the body origin when the centroid
  // is there to round-off (1e-9 of the size), so that world centres need no rotation.
  boundAtOrigin_ = mass_.centroid.norm() <= 1e-9 * circumradius_;
  boundCentre_ = boundAtOrigin_ ? Vec3::Zero() : mass_.centroid;
  boundRadius_ = 0.0;
  for (const auto& v : vertices_) boundRadius_ = std::max(boundRadius_, (v - boundCentre_).norm());
  // Padding repeats the first vertex, so min/max loops may run over whole blocks of 4.
  soaStride_ = (nv + 3) / 4 * 4;
  soa_.assign(3 * static_cast<std::size_t>(soaStride_), 0.0);
  for (int i = 0; i < soaStride_; ++i) {
    const Vec3& v = vertices_[i < nv ? i : 0];
    soa_[i] = v.x();
    soa_[soaStride_ + i] = v.y();
    soa_[2 * soaStride_ + i] = v.z();
  }
  axial_ = buildAxialSides(faces_);
}

namespace {

// Step 1: merge coincident vertices (first one wins, so results are order-deterministic).
std::vector<Vec3> mergeCoincident(const std::vector<Vec3>& cand, double tol) {
  std::vector<Vec3> verts;
  for (const auto& c : cand) {
    bool dup = false;
    for (const auto& v : verts)
      if ((v - c).squaredNorm() <= tol * tol) {
        dup = true;
        break;
      }
    if (!dup) verts.push_back(c);
  }
  return verts;
}

// Which vertices lie on which planes, and which of both survive step 2.
struct Incidence {
  std::vector<std::vector<int>> members;  // per plane: the vertices on it
  std::vector<char> vAlive, fAlive;
};

// A live face whose live vertices all lie on another live face duplicates it. Returns the
// first such face (of two faces on the same vertices the earlier goes), or -1.
int duplicateFace(const Incidence& inc) {
  const int np = static_cast<int>(inc.members.size());
  for (int j = 0; j < np; ++j) {
    if (!inc.fAlive[j]) continue;
    for (int k = 0; k < np; ++k) {
      if (k == j || !inc.fAlive[k]) continue;
      bool subset = true;
      for (int i : inc.members[j])
        if (inc.vAlive[i] &&
            std::find(inc.members[k].begin(), inc.members[k].end(), i) == inc.members[k].end()) {
          subset = false;
          break;
        }
      if (subset) return j;
    }
  }
  return -1;
}

// Step 2: plane membership, then iteratively drop faces with fewer than three live
// vertices, duplicate faces, and vertices on fewer than three live faces.
Incidence pruneDegenerate(const std::vector<Vec3>& verts, const std::vector<Plane>& planes,
                          double tol) {
  const int nv = static_cast<int>(verts.size());
  const int np = static_cast<int>(planes.size());
  Incidence inc;
  inc.members.resize(np);
  for (int j = 0; j < np; ++j)
    for (int i = 0; i < nv; ++i)
      if (std::abs(planes[j].signedDistance(verts[i])) <= tol) inc.members[j].push_back(i);
  inc.vAlive.assign(nv, 1);
  inc.fAlive.assign(np, 1);
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = 0; j < np; ++j) {
      if (!inc.fAlive[j]) continue;
      int live = 0;
      for (int i : inc.members[j]) live += inc.vAlive[i];
      if (live < 3) {
        inc.fAlive[j] = 0;
        changed = true;
      }
    }
    if (!changed)
      if (const int j = duplicateFace(inc); j >= 0) {
        inc.fAlive[j] = 0;
        changed = true;
      }
    std::vector<int> faceCount(nv, 0);
    for (int j = 0; j < np; ++j)
      if (inc.fAlive[j])
        for (int i : inc.members[j]) ++faceCount[i];
    for (int i = 0; i < nv; ++i)
      if (inc.vAlive[i] && faceCount[i] < 3) {
        inc.vAlive[i] = 0;
        changed = true;
      }
  }
  return inc;
}

// Step 3: a face's live vertices (renumbered by newIndex) ordered counter-clockwise seen
// from outside, by angle about their mean in the plane.
std::vector<int> orderedLoop(const std::vector<Vec3>& verts, const Incidence& inc, int face,
                             const Vec3& normal, const std::vector<int>& newIndex) {
  std::vector<int> ids;
  for (int i : inc.members[face])
    if (inc.vAlive[i]) ids.push_back(i);
  Vec3 c = Vec3::Zero();
  for (int i : ids) c += verts[i];
  c /= static_cast<double>(ids.size());
  const Vec3 u = perpendicular(normal), w = normal.cross(u);
  std::vector<std::pair<double, int>> ang;
  for (int i : ids) {
    const Vec3 r = verts[i] - c;
    ang.emplace_back(std::atan2(r.dot(w), r.dot(u)), newIndex[i]);
  }
  std::sort(ang.begin(), ang.end());
  std::vector<int> loop;
  for (const auto& [a, i] : ang) loop.push_back(i);
  return loop;
}

}  // namespace

// Merges coincident vertices, assigns each vertex to the planes it lies on, drops planes
// touching in fewer than three vertices (degenerate faces), duplicate planes, and
// vertices on fewer than three faces (points in the middle of an edge), then orders each
// face loop counter-clockwise seen from outside.
ConvexPolyhedron ConvexPolyhedron::fromVerticesAndPlanes(std::vector<Vec3> cand,
                                                         std::vector<Plane> planes) {
  if (cand.size() < 4 || planes.size() < 4) return {};
  const double scale = bodyScale(cand);
  if (!(scale > 0.0)) return {};
  const double tol = kBuildTolRel * scale;
  const std::vector<Vec3> verts = mergeCoincident(cand, tol);
  const Incidence inc = pruneDegenerate(verts, planes, tol);

  const int nv = static_cast<int>(verts.size());
  std::vector<int> newIndex(nv, -1);
  std::vector<Vec3> outVerts;
  for (int i = 0; i < nv; ++i)
    if (inc.vAlive[i]) {
      newIndex[i] = static_cast<int>(outVerts.size());
      outVerts.push_back(verts[i]);
    }
  std::vector<Face> faces;
  for (int j = 0; j < static_cast<int>(planes.size()); ++j) {
    if (!inc.fAlive[j]) continue;
    Face f;
    f.plane = planes[j];
    f.loop = orderedLoop(verts, inc, j, f.plane.normal, newIndex);
    faces.push_back(std::move(f));
  }
  if (faces.size() < 4 || outVerts.size() < 4) return {};
  ConvexPolyhedron r;
  r.vertices_ = std::move(outVerts);
  r.faces_ = std::move(faces);
  r.finalize();
  if (!(r.mass_.volume > 0.0)) return {};
  return r;
}

}  // namespace kerf::geom
