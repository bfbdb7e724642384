#pragma once
// The free grains as struct-of-arrays, with the one list of their arrays: every
// operation on all arrays (reserve, add, compact, the length check, the checkpoint) walks
// that list, so a new array is added in one place and cannot miss any of them.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "kerf/geom/vec.hpp"

namespace kerf::dem {

/// What a grain array holds, for the operations that walk the list.
enum class GrainArray : std::uint8_t {
  /// One entry per grain, always; part of the state (the checkpoint stores it).
  State,
  /// Empty (none) or one entry per grain: loads a scene applies (tests, the bench's gravity),
  /// re-applied by that scene, not part of the checkpoint (the sawing process applies none).
  Applied,
};

/// Free grains as struct-of-arrays; index i is the same grain in every array. `id` is
/// stable for the whole run (contact history, events and outputs use it).
struct GrainStore {
  std::vector<std::uint32_t> id;
  std::vector<std::uint32_t> shape;      // index into World::shapes()
  std::vector<std::uint8_t> material;    // MaterialId
  std::vector<std::uint8_t> shapeClass;  // geom::ShapeClass (for outputs)
  std::vector<double> mass, invMass;
  std::vector<double> radius;  // circumscribed radius about the centroid (neighbours, drag)
  std::vector<double> lc;      // volume-equivalent radius (contact length L_c)
  std::vector<double> dragLin, dragRot;       // Stokes coefficients 6 pi eta R, 8 pi eta R^3
  std::vector<Vec3> inertia;                  // principal moments, body frame
  std::vector<Vec3> pos, vel, angMom, omega;  // world; angMom is the state, omega derived
  std::vector<Quat> rot;
  std::vector<Vec3> force, torque;       // contact forces of the last evaluation
  std::vector<Vec3> fluidVel, fluidRot;  // slurry at the grain centre (from FluidField)
  std::vector<Vec3> externalForce;       // applied loads (tests, body forces); empty = none

  /// The list of the arrays, in checkpoint order: f(name, array, kind) for each. `S` is
  /// GrainStore or const GrainStore. A new per-grain array is a member above and one line
  /// here (kGrainArrays and a static_assert keep the two in step).
  template <class S, class F>
  static constexpr void forEachArray(S& s, F&& f) {
    f("id", s.id, GrainArray::State);
    f("shape", s.shape, GrainArray::State);
    f("material", s.material, GrainArray::State);
    f("shapeClass", s.shapeClass, GrainArray::State);
    f("mass", s.mass, GrainArray::State);
    f("invMass", s.invMass, GrainArray::State);
    f("radius", s.radius, GrainArray::State);
    f("lc", s.lc, GrainArray::State);
    f("dragLin", s.dragLin, GrainArray::State);
    f("dragRot", s.dragRot, GrainArray::State);
    f("inertia", s.inertia, GrainArray::State);
    f("pos", s.pos, GrainArray::State);
    f("vel", s.vel, GrainArray::State);
    f("angMom", s.angMom, GrainArray::State);
    f("omega", s.omega, GrainArray::State);
    f("rot", s.rot, GrainArray::State);
    f("force", s.force, GrainArray::State);
    f("torque", s.torque, GrainArray::State);
    f("fluidVel", s.fluidVel, GrainArray::State);
    f("fluidRot", s.fluidRot, GrainArray::State);
    f("externalForce", s.externalForce, GrainArray::Applied);
  }

  std::size_t size() const { return id.size(); }
  /// Appends one grain at rest: its identity, mass properties and pose; every other array
  /// (an Applied one only where it is in use) gets a zero entry. The one place that knows
  /// which arrays a new grain's arguments go to.
  void add(std::uint32_t grainId, std::uint32_t shapeIndex, std::uint8_t materialId,
           std::uint8_t shapeClassId, double m, double circumRadius, double contactLength,
           const Vec3& principalInertia, const Vec3& position, const Quat& orientation);
  void reserve(std::size_t n);
  /// Keeps the grains with keep[i] != 0, in order; returns old->new index (-1 removed).
  std::vector<int> compact(std::span<const std::uint8_t> keep);
  /// The invariant: every State array holds size() entries, every Applied one 0 or size().
  /// Throws std::logic_error naming the array and both lengths (a programming error: some
  /// code grew an array by hand).
  void checkArrays() const;
};

/// The number of arrays in GrainStore::forEachArray; every member of GrainStore is one.
inline constexpr std::size_t kGrainArrays = 21;
static_assert(sizeof(GrainStore) == kGrainArrays * sizeof(std::vector<double>),
              "a GrainStore member was added or removed: list it in forEachArray and count it "
              "in kGrainArrays");

}  // namespace kerf::dem
