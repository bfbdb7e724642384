#pragma once
// Small scenes for the physics tests: one or two grains and a fixed brick.
#include "kerf/dem/world.hpp"
#include "kerf/geom/convex_polyhedron.hpp"

namespace kerf::testing {

/// Adds a free grain of `shape` (centred, principal axes) and material at `pos`.
inline std::size_t addGrain(dem::World& w, const geom::ConvexPolyhedron& shape, int material,
                            const Vec3& pos, const Vec3& vel = Vec3::Zero(),
                            const Quat& rot = Quat::Identity(), const Vec3& omega = Vec3::Zero()) {
  const std::uint32_t sid = w.addShape(shape);
  const auto& mp = shape.massProperties();
  const double rho = dem::kMaterials[material].density;
  dem::GrainStore& g = w.grains();
  const Vec3 inertia = rho * mp.principalMoments;
  g.add(static_cast<std::uint32_t>(g.size()), sid, static_cast<std::uint8_t>(material), 0,
        rho * mp.volume, shape.circumradius(), 0.5 * shape.equivalentDiameter(), inertia, pos, rot);
  g.vel.back() = vel;
  // L = R I R^T omega
  g.angMom.back() = rot * (inertia.asDiagonal() * (rot.conjugate() * omega));
  g.omega.back() = omega;
  return g.size() - 1;
}

/// A fixed brick (ingot material) occupying [lo, hi] in world coordinates.
inline void addBrick(dem::World& w, const Vec3& lo, const Vec3& hi, bool spansZ = true,
                     int partition = 0) {
  const Vec2 quad[4] = {{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}};
  dem::Piece pc;
  pc.shape = w.addShape(geom::ConvexPolyhedron::extrudedPolygon(quad, lo.z(), hi.z()));
  pc.material = dem::kSilicon;
  pc.kind = dem::PieceKind::Ingot;
  pc.partition = partition;
  pc.spansZ = spansZ;
  w.pieces().push_back(pc);
}

inline dem::WorldParams params(double L, double dt, double restitution, double friction,
                               double skin = 0.5e-6,
                               dem::NormalLaw law = dem::NormalLaw::NassauerKuna,
                               dem::DampingModel damping = dem::DampingModel::Viscous,
                               dem::TangentialModel tangential = dem::TangentialModel::Spring) {
  dem::WorldParams p;
  p.normalLaw = law;
  p.damping = damping;
  p.tangential = tangential;
  p.periodLength = L;
  p.dt = dt;
  p.skin = skin;
  p.pairs = dem::PairTable(1.0, friction, restitution);
  return p;
}

}  // namespace kerf::testing
