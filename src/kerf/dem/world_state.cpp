// The World's pair histories (restored, remapped, as checkpoint records) and the check of
// a state read back from a checkpoint.
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "kerf/dem/state_check.hpp"
#include "kerf/dem/world.hpp"

namespace kerf::dem {

namespace check {
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
void fail(const std::string& what) {
  throw std::runtime_error(what);
}
void range(const std::string& field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))  // NaN fails too
    fail(field + " = " + number(v) + " is impossible; allowed: " + number(lo) + " to " +
         number(hi));
}
void finite(const std::string& field, double v) {
  if (!std::isfinite(v)) fail(field + " = " + number(v) + " is not a finite number");
}
void finite(const std::string& field, const Vec3& v) {
  for (int k = 0; k < 3; ++k) finite(field, v[k]);
}
}  // namespace check

std::vector<PairRecord> toRecords(std::span<const PairState> pairs) {
  std::vector<PairRecord> out(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const PairState& p = pairs[i];
    out[i] = {p.a,
              p.b,
              p.shift,
              p.cache.valid,
              p.touching,
              {p.cache.axisWorld.x(), p.cache.axisWorld.y(), p.cache.axisWorld.z()},
              {p.spring.x(), p.spring.y(), p.spring.z()}};
  }
  return out;
}

std::vector<PairState> fromRecords(std::span<const PairRecord> records) {
  std::vector<PairState> out(records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    const PairRecord& r = records[i];
    out[i].a = r.a;
    out[i].b = r.b;
    out[i].shift = r.shift;
    out[i].cache.valid = r.cacheValid;
    out[i].touching = r.touching;
    out[i].cache.axisWorld = Vec3(r.axis[0], r.axis[1], r.axis[2]);
    out[i].spring = Vec3(r.spring[0], r.spring[1], r.spring[2]);
  }
  return out;
}

void World::setPairHistory(std::vector<PairState> grainPairs, std::vector<PairState> largePairs) {
  grainPairs_ = std::move(grainPairs);
  largePairs_ = std::move(largePairs);
  // Carried overlaps are not checkpointed: after a save as after a load, each touching pair
  // starts again from an exact one.
  resetCarried();
  incidenceValid_ = false;
  forgetSeparations();
}

void World::remapGrains(std::span<const int> oldToNew) {
  auto remap = [&](std::vector<PairState>& v, bool bIsGrain) {
    std::size_t k = 0;
    for (auto& p : v) {
      const int a = oldToNew[p.a];
      const int b = bIsGrain ? oldToNew[p.b] : static_cast<int>(p.b);
      if (a < 0 || b < 0) continue;
      PairState q = p;
      q.a = static_cast<std::uint32_t>(a);
      q.b = static_cast<std::uint32_t>(b);
      if (bIsGrain && q.a > q.b) continue;  // order is preserved by compaction; never happens
      v[k++] = q;
    }
    v.resize(k);
  };
  remap(grainPairs_, true);
  remap(largePairs_, false);
  resetCarried();  // indexed like the lists: nothing carried until the next exact overlap
  incidenceValid_ = false;
  forgetSeparations();
}

void World::checkState() const {
  using namespace check;
  const GrainStore& g = grains_;
  g.checkArrays();
  for (std::size_t i = 0; i < g.size(); ++i) {
    const std::string grain = "grain " + std::to_string(i);
    for (const double v :
         {g.mass[i], g.invMass[i], g.radius[i], g.lc[i], g.dragLin[i], g.dragRot[i]})
      if (!(v > 0.0) || !std::isfinite(v))
        fail(grain + ": mass, radius or drag coefficient " + number(v) +
             " (positive and finite expected)");
    for (const auto* arr : {&g.inertia, &g.pos, &g.vel, &g.angMom, &g.omega, &g.force, &g.torque,
                            &g.fluidVel, &g.fluidRot})
      finite(grain + " vector", (*arr)[i]);
    // A unit quaternion up to round-off accumulated over many rotations (1e-6 is far
    // above that and far below any damage).
    if (!g.rot[i].coeffs().allFinite() || std::abs(g.rot[i].norm() - 1.0) > 1e-6)
      fail(grain + ": orientation is not a unit quaternion");
  }
  // Contact histories: grain pairs a < b, grain-piece pairs b a piece, images -1..1.
  const double grains = static_cast<double>(g.size());
  const double pieces = static_cast<double>(pieces_.size());
  for (const auto& p : grainPairs_) {
    range("grain pair: first grain", p.a, 0, grains - 1);
    range("grain pair: second grain", p.b, p.a + 1.0, grains - 1);
    range("grain pair: periodic image", p.shift, -1, 1);
  }
  for (const auto& p : largePairs_) {
    range("grain-piece pair: grain", p.a, 0, grains - 1);
    range("grain-piece pair: piece", p.b, 0, pieces - 1);
    range("grain-piece pair: periodic image", p.shift, -1, 1);
  }
  finite("wire position", wire_.position);
  finite("wire velocity", wire_.velocity);
  finite("wire contact force", wire_.contactForce);
  range("DEM time", time_, 0, std::numeric_limits<double>::max());
}

}  // namespace kerf::dem
