#pragma once
// The DEM world: free polyhedral grains (struct-of-arrays), the rigid wire (kinematic
// along z, dynamic in x and y), the fixed ingot elements, neighbour search, contacts and
// the velocity-Verlet step. Prints nothing, reads no files.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "kerf/dem/contact_law.hpp"
#include "kerf/dem/materials.hpp"
#include "kerf/dem/neighbour_list.hpp"
#include "kerf/geom/convex_polyhedron.hpp"
#include "kerf/geom/intersection.hpp"

namespace kerf::dem {

/// A run-stopping failure (NaN, an overlap beyond the limit): the message names the
/// step, the grain and the pair.
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Free grains as struct-of-arrays; index i is the same grain in every array. `id` is
/// stable for the whole run (contact history, events and outputs use it).
struct GrainStore {
  std::vector<std::uint32_t> id;
  std::vector<std::uint32_t> shape;      // index into World::shapes()
  std::vector<std::uint8_t> material;    // MaterialId
  std::vector<std::uint8_t> shapeClass;  // geom::ShapeClass (for outputs)
  std::vector<double> mass, invMass;
  std::vector<double> radius;            // circumscribed radius about the centroid (neighbours, drag)
  std::vector<double> lc;                // volume-equivalent radius (contact length L_c)
  std::vector<double> dragLin, dragRot;  // Stokes coefficients 6 pi eta R, 8 pi eta R^3
  std::vector<Vec3> inertia;             // principal moments, body frame
  std::vector<Vec3> pos, vel, angMom, omega;  // world; angMom is the state, omega derived
  std::vector<Quat> rot;
  std::vector<Vec3> force, torque;        // contact forces of the last evaluation
  std::vector<Vec3> fluidVel, fluidRot;   // slurry at the grain centre (from FluidField)
  std::vector<Vec3> externalForce;        // applied loads (tests, body forces); empty = none

  std::size_t size() const { return id.size(); }
  /// Appends one grain at rest: its identity, mass properties and pose, every per-grain
  /// array but `externalForce` (empty = none) and the drag coefficients (World::prepare
  /// sizes those). The one place that lists the arrays a new grain needs.
  void add(std::uint32_t grainId, std::uint32_t shapeIndex, std::uint8_t materialId,
           std::uint8_t shapeClassId, double m, double circumRadius, double contactLength,
           const Vec3& principalInertia, const Vec3& position, const Quat& orientation);
  void reserve(std::size_t n);
  /// Keeps the grains with keep[i] != 0, in order; returns old->new index (-1 removed).
  std::vector<int> compact(std::span<const std::uint8_t> keep);
};

/// The wire as one rigid body: translation in x, y under the lapping force, contacts and
/// linear damping (MODEL.md 2.2); along z only its surface moves (speed), since the
/// prism is invariant under translation along its own axis.
struct WireState {
  double mass = 0.0;
  double damping = 0.0;                     // c = M / tau_w
  Vec3 position = Vec3::Zero();             // centre (x, y); z is the middle of the period
  Vec3 velocity = Vec3::Zero();             // x, y dynamic; z = prescribed axial speed
  Vec3 appliedForce = Vec3::Zero();         // lapping force F_L (y)
  Vec3 contactForce = Vec3::Zero();         // sum of contact forces of the last evaluation
  bool free = true;                          // false: x, y fixed (tests)
};

enum class PieceKind : std::uint8_t { Wire = 0, Ingot = 1 };

/// A large convex piece: a wire prism (moves with the wire) or an ingot element (fixed).
struct Piece {
  std::uint32_t shape = 0;  // index into World::shapes(), body frame
  std::uint8_t material = kSteel;
  PieceKind kind = PieceKind::Ingot;
  int partition = -1;       // ingot partition index (0-based), -1 for the wire
  Pose pose;                // ingot: world pose; wire: pose relative to the wire centre
  bool spansZ = false;      // covers the whole period along z (no periodic images)
};

/// Supplies the slurry at each grain (the slurry module implements it).
class FluidField {
 public:
  virtual ~FluidField() = default;
  /// Fill grains.fluidVel / fluidRot for every grain from its current position. Called by
  /// every thread of the World's parallel region (or by one thread outside a region): an
  /// implementation shares its loop with orphaned worksharing (`omp for`, `omp single`),
  /// never a parallel region of its own, which would nest.
  virtual void evaluate(GrainStore& grains, const WireState& wire) = 0;
};

/// Persistent per-pair state: the cached separating axis and the tangential spring.
struct PairState {
  std::uint32_t a = 0, b = 0;  // grain index a; grain (grain pairs) or piece index b
  std::int8_t shift = 0;       // periodic image of b along z
  geom::SeparationCache cache;
  Vec3 spring = Vec3::Zero();
  bool touching = false;       // overlapped at the last evaluation: skip the separation test
};

/// What one pair gave in the last force evaluation.
struct PairResult {
  Vec3 force = Vec3::Zero();  // on b; a gets the opposite
  Vec3 point = Vec3::Zero();
  double normal = 0.0;        // normal force along the normal [N] (elastic + dashpot)
  double elastic = 0.0;       // elastic normal force of the law [N]
  double volume = 0.0;        // overlap volume [m^3]
  bool touching = false;
};

struct WorldParams {
  double periodLength = 1e-3;      // L [m]
  double dt = 1e-10;               // time step [s]
  double skin = 1e-6;              // Verlet skin [m]
  double overlapWarnFraction = 0.01;   // MODEL.md 3: warn above 1 % of the grain volume
  double overlapAbortFraction = 0.25;  // stop the run: the time step is far too large
  NormalLaw normalLaw = NormalLaw::NassauerKuna;  // contact.law (MODEL.md 3)
  DampingModel damping = DampingModel::Viscous;   // contact.damping
  TangentialModel tangential = TangentialModel::Spring;  // contact.tangential
  PairTable pairs;
};

struct WorldStats {
  std::uint64_t steps = 0;
  std::uint64_t neighbourRebuilds = 0;
  std::uint64_t overlapWarnings = 0;  // contacts above overlapWarnFraction
  std::size_t contacts = 0;           // touching pairs in the last evaluation
  double maxOverlapFraction = 0.0;    // largest V / V_grain in the last evaluation
  double secondsNeighbour = 0.0, secondsNarrow = 0.0, secondsForces = 0.0,
         secondsIntegrate = 0.0;
};

/// Below this many grains and candidate pairs a step runs on one thread: a parallel region
/// costs microseconds.
inline constexpr std::ptrdiff_t kParallelMin = 256;

class World {
 public:
  explicit World(const WorldParams& params);

  std::uint32_t addShape(geom::ConvexPolyhedron shape);
  const std::vector<geom::ConvexPolyhedron>& shapes() const { return shapes_; }
  /// Replaces a shape (ingot elements after removal). Invalidates pair caches that use it.
  void replaceShape(std::uint32_t shape, geom::ConvexPolyhedron newShape);

  GrainStore& grains() { return grains_; }
  const GrainStore& grains() const { return grains_; }
  WireState& wire() { return wire_; }
  const WireState& wire() const { return wire_; }
  std::vector<Piece>& pieces() { return pieces_; }
  const std::vector<Piece>& pieces() const { return pieces_; }
  void setFluid(FluidField* fluid) { fluid_ = fluid; }

  const WorldParams& params() const { return params_; }
  void setTimeStep(double dt) { params_.dt = dt; }
  double time() const { return time_; }
  void setTime(double t) { time_ = t; }
  const WorldStats& stats() const { return stats_; }
  WorldStats& stats() { return stats_; }

  /// Call after adding/removing grains or pieces or changing shapes: rebuilds the
  /// neighbour list (keeping matching pair histories) and evaluates forces at t.
  void prepare();
  /// One velocity-Verlet step of length dt.
  void step();

  /// Pose of a piece in the world now.
  Pose piecePose(std::size_t k) const;
  Pose grainPose(std::size_t i) const { return {grains_.pos[i], grains_.rot[i]}; }

  std::span<const PairState> grainPairs() const { return grainPairs_; }
  std::span<const PairState> largePairs() const { return largePairs_; }
  std::span<const PairResult> grainResults() const { return grainResults_; }
  std::span<const PairResult> largeResults() const { return largeResults_; }
  /// Force of the ingot on the wire in the last evaluation (wire-ingot contact only) [N].
  const Vec3& wireIngotForce() const { return wireIngotForce_; }
  /// Elastic normal force of the wire on each piece in the last evaluation [N] (indexed
  /// like pieces(); 0 for pieces the wire does not touch).
  std::span<const double> wireIngotNormal() const { return wireIngotNormal_; }
  /// Restores pair histories (checkpoint); they are matched to the rebuilt list by prepare().
  void setPairHistory(std::vector<PairState> grainPairs, std::vector<PairState> largePairs);
  /// After compaction: renumber grain indices of the pair histories (-1: drop).
  void remapGrains(std::span<const int> oldToNew);

  /// Kinetic energy of the grains (translation + rotation) [J].
  double kineticEnergy() const;

 private:
  void rebuildNeighbours();
  /// Narrow phase, accumulation and slurry: inside a parallel region of its own.
  void computeForces();
  /// The same, called by every thread of an enclosing region (World::step()'s); an error
  /// (the overlap guard) is stored in `error` instead of thrown.
  void forcesInRegion(std::exception_ptr& error);
  /// Sums the pair results onto the grains and the wire in pair order; the overlap guard.
  void accumulate();
  /// Half kick h of the grains (orphaned `omp for`), then, if drift > 0, their drift by
  /// `drift` in the same pass.
  void kickGrains(double h, double drift);
  void kickWire(double h);
  void driftWire(double h);
  void checkFinite() const;
  std::size_t wireIngotContacts();
  template <bool kLarge>
  void evaluatePair(std::size_t p);

  WorldParams params_;
  std::vector<geom::ConvexPolyhedron> shapes_;
  GrainStore grains_;
  WireState wire_;
  std::vector<Piece> pieces_;
  FluidField* fluid_ = nullptr;

  NeighbourList neighbours_;
  std::vector<LargeBody> largeBoxes_;
  Vec3 wireAtBuild_ = Vec3::Zero();
  std::vector<PairState> grainPairs_, largePairs_, scratchPairs_;
  std::vector<PairResult> grainResults_, largeResults_;
  std::vector<double> grainVolume_;  // per grain, for the overlap guard
  double time_ = 0.0;
  Vec3 wireIngotForce_ = Vec3::Zero();
  std::vector<double> wireIngotNormal_;
  double wireRadius_ = 0.0;    // circumradius of the wire prism(s) about their axis
  bool updateHistory_ = true;  // false while prepare() re-evaluates forces at the same time
  std::chrono::steady_clock::time_point phaseStart_;  // timing of the phases (one thread)
  WorldStats stats_;
};

}  // namespace kerf::dem
