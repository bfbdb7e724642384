#pragma once
// The DEM world: free polyhedral grains (struct-of-arrays), the rigid wire (kinematic
// along z, dynamic in x and y), the fixed ingot elements, neighbour search, contacts and
// the velocity-Verlet step. Prints nothing, reads no files.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "kerf/dem/contact_law.hpp"
#include "kerf/dem/grain_store.hpp"
#include "kerf/dem/integrator.hpp"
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

/// The wire as one rigid body: translation in x, y under the lapping force, contacts and
/// linear damping (MODEL.md 6); along z only its surface moves (speed), since the
/// prism is invariant under translation along its own axis.
struct WireState {
  double mass = 0.0;
  double damping = 0.0;              // c = M / tau_w
  Vec3 position = Vec3::Zero();      // centre (x, y); z is the middle of the period
  Vec3 velocity = Vec3::Zero();      // x, y dynamic; z = prescribed axial speed
  Vec3 appliedForce = Vec3::Zero();  // lapping force F_L (y)
  Vec3 contactForce = Vec3::Zero();  // sum of contact forces of the last evaluation
  bool free = true;                  // false: x, y fixed (tests)
};

enum class PieceKind : std::uint8_t { Wire = 0, Ingot = 1 };

/// A large convex piece: a wire prism (moves with the wire) or an ingot element (fixed).
struct Piece {
  std::uint32_t shape = 0;  // index into World::shapes(), body frame
  std::uint8_t material = kSteel;
  PieceKind kind = PieceKind::Ingot;
  int partition = -1;   // ingot partition index (0-based), -1 for the wire
  Pose pose;            // ingot: world pose; wire: pose relative to the wire centre
  bool spansZ = false;  // covers the whole period along z (no periodic images)
};

/// Supplies the slurry at each grain (the slurry module implements it).
class FluidField {
 public:
  virtual ~FluidField() = default;
  /// Fill grains.fluidVel / fluidRot for every grain from its current position. Called by
  /// every thread of the World's parallel region (or by one thread outside a region): an
  /// implementation shares its loop with orphaned worksharing (`omp for`, `omp single`),
  /// never a parallel region of its own, which would nest. It writes only the fluid
  /// arrays: a pose it changed would escape the narrow phase's motion bounds.
  virtual void evaluate(GrainStore& grains, const WireState& wire) = 0;
  /// The step's form of evaluate() (World::step), in two parts. prepareStep: once, on one
  /// thread, before the team starts the step and after the wire's drift (e.g. a table that
  /// follows the wire). Then either evaluateRange, where evaluatesByRange() is true: the
  /// grains [begin, end) only, called inside the drift pass by the thread that has just
  /// drifted them, so nothing waits (no worksharing inside; it writes only those grains'
  /// fluid arrays); or else evaluate(), by every thread after a barrier that ends the whole
  /// drift. The defaults: a no-op and no range form.
  virtual void prepareStep(const WireState& wire) { (void)wire; }
  virtual bool evaluatesByRange() const { return false; }
  virtual void evaluateRange(GrainStore& grains, const WireState& wire, std::size_t begin,
                             std::size_t end) {
    (void)grains, (void)wire, (void)begin, (void)end;
  }
};

/// Persistent per-pair state: the cached separating axis and the tangential spring.
struct PairState {
  std::uint32_t a = 0, b = 0;  // grain index a; grain (grain pairs) or piece index b
  std::int8_t shift = 0;       // periodic image of b along z
  geom::SeparationCache cache;
  Vec3 spring = Vec3::Zero();
  bool touching = false;  // overlapped at the last evaluation: skip the separation test
  // Separation proved at the last test (World::evaluatePair): the bodies' summed motion
  // bound then, and the World's epoch it belongs to (0: none). Not checkpointed.
  std::uint32_t sepEpoch = 0;
  double sepMotion = 0.0;
};

/// A pair's history as the checkpoint stores it: PairState with the Eigen members spelled
/// out, field by field (output's archive stores a Record without its padding).
struct PairRecord {
  std::uint32_t a = 0, b = 0;
  std::int8_t shift = 0;
  bool cacheValid = false, touching = false;
  double axis[3] = {0, 0, 0}, spring[3] = {0, 0, 0};

  template <class S, class F>
  static void fields(S& s, F&& f) {
    f(s.a);
    f(s.b);
    f(s.shift);
    f(s.cacheValid);
    f(s.touching);
    f(s.axis);
    f(s.spring);
  }
};
std::vector<PairRecord> toRecords(std::span<const PairState> pairs);
std::vector<PairState> fromRecords(std::span<const PairRecord> records);

/// What one pair gave in the last force evaluation.
struct PairResult {
  Vec3 force = Vec3::Zero();  // on b; a gets the opposite
  Vec3 point = Vec3::Zero();
  double normal = 0.0;   // normal force along the normal [N] (elastic + dashpot)
  double elastic = 0.0;  // elastic normal force of the law [N]
  double volume = 0.0;   // overlap volume [m^3]
};

struct WorldParams {
  double periodLength = 1e-3;                     // L [m]
  double dt = 1e-10;                              // time step [s]
  double skin = 1e-6;                             // Verlet skin [m]
  double overlapWarnFraction = 0.01;              // MODEL.md 1: warn above 1 % of the grain volume
  double overlapAbortFraction = 0.25;             // stop the run: the time step is far too large
  NormalLaw normalLaw = NormalLaw::NassauerKuna;  // contact.law (MODEL.md 1)
  DampingModel damping = DampingModel::Viscous;   // contact.damping
  TangentialModel tangential = TangentialModel::Spring;  // contact.tangential
  // integrator.long_step_ratio m: grains that provably touch nothing over m steps take one
  // long step of m dt under drag (docs/MODEL.md 9); 1 = every grain takes every step.
  int longStepRatio = 1;
  // contact.geometry_refresh_steps k and contact.geometry_tolerance: a touching pair's overlap
  // is carried from the pair's relative motion (geom::carryTo) for up to k - 1 evaluations
  // after an exact one, while the relative displacement at its centroid stays within the
  // tolerance times its depth (docs/MODEL.md 1); 1 = the exact overlap at every evaluation.
  int geometryRefreshSteps = 1;
  double geometryTolerance = 0.05;
  // contact.geometry_check: every carried contact is also evaluated on the exact overlap and
  // its relative force error recorded (WorldStats::carriedForceError); changes no result.
  bool geometryCheck = false;
  PairTable pairs;
};

/// Relative errors in logarithmic bins (kPerDecade a decade from 10^kMinExponent; smaller
/// ones, zero included, in the first bin, larger in the last) and their largest value.
struct ErrorHistogram {
  static constexpr int kPerDecade = 20, kMinExponent = -12, kDecades = 14;
  static constexpr std::size_t kBins = kPerDecade * kDecades + 2;
  std::array<std::uint64_t, kBins> counts{};
  std::uint64_t total = 0;
  double largest = 0.0;
  void add(double e);
  /// The value below which a share q of the errors lie, to a bin (its upper edge).
  double quantile(double q) const;
  /// The errors added since `earlier` (an earlier copy of this histogram); their largest is
  /// exact where it exceeds earlier's, else the upper edge of their highest bin.
  ErrorHistogram since(const ErrorHistogram& earlier) const;
};

struct WorldStats {
  std::uint64_t steps = 0;
  std::uint64_t neighbourRebuilds = 0;
  std::uint64_t overlapWarnings = 0;  // contacts above overlapWarnFraction
  std::size_t contacts = 0;           // touching pairs in the last evaluation
  double maxOverlapFraction = 0.0;    // largest V / V_grain in the last evaluation
  std::uint64_t separationTests = 0;  // pairs tested for separation, all evaluations
  std::uint64_t separationSkips = 0;  // of those, skipped: a proved separation still stood
  std::uint64_t longGrainSteps = 0;   // grain-steps taken inside a long step (not checkpointed)
  std::uint64_t longStepRecalls = 0;  // grains taken off a long step before its end
  // Contact evaluations (touching pairs) on the exact overlap and on a carried one
  // (WorldParams::geometryRefreshSteps; not checkpointed).
  std::uint64_t exactContacts = 0, carriedContacts = 0;
  // With WorldParams::geometryCheck: |F_carried - F_exact| / max(|F_exact|, F_elastic) of
  // every carried contact, F the contact's whole force on B and F_elastic the exact elastic
  // normal force.
  ErrorHistogram carriedForceError;
  double secondsNeighbour = 0.0, secondsNarrow = 0.0, secondsForces = 0.0, secondsIntegrate = 0.0;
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

  // The mutable views may change poses the step does not see: each call forgets the
  // proved separations (separationEpoch_), so read through a const World where possible.
  GrainStore& grains() {
    forgetSeparations();
    return grains_;
  }
  const GrainStore& grains() const { return grains_; }
  WireState& wire() {
    forgetSeparations();
    return wire_;
  }
  const WireState& wire() const { return wire_; }
  std::vector<Piece>& pieces() {
    forgetSeparations();
    return pieces_;
  }
  const std::vector<Piece>& pieces() const { return pieces_; }
  void setFluid(FluidField* fluid) {
    landLongSteps();
    fluid_ = fluid;
  }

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
  /// Whether pair p touched at the last evaluation (1) or not (0); a result is meaningful
  /// only where its flag is set.
  std::span<const std::uint8_t> grainTouching() const { return grainTouch_; }
  std::span<const std::uint8_t> largeTouching() const { return largeTouch_; }
  /// Force of the ingot on the wire in the last evaluation (wire-ingot contact only) [N].
  const Vec3& wireIngotForce() const { return wireIngotForce_; }
  /// Elastic normal force of the wire on each piece in the last evaluation [N] (indexed
  /// like pieces(); 0 for pieces the wire does not touch).
  std::span<const double> wireIngotNormal() const { return wireIngotNormal_; }
  /// Restores pair histories (checkpoint); they are matched to the rebuilt list by prepare().
  void setPairHistory(std::vector<PairState> grainPairs, std::vector<PairState> largePairs);
  /// After compaction: renumber grain indices of the pair histories (-1: drop).
  void remapGrains(std::span<const int> oldToNew);

  /// Whether a separation proved at an earlier step may stand without a new test (on by
  /// default; it changes no bit of the results, which tests/physics checks with it off).
  void setSeparationSkipping(bool on) {
    skipSeparations_ = on;
    forgetSeparations();
  }

  /// Brings every grain that is on a long step (WorldParams::longStepRatio) to its state at
  /// the current time, and the fluid to its new position; they take the contact step from
  /// there. Any mutable view (grains(), wire(), pieces()), prepare() and serialize() call it
  /// first, so outside the step the grains' arrays always hold the current state. The const
  /// views read a grain on a long step at the start of that step.
  void landLongSteps();
  /// A copy of the grains with those on a long step at their state now (what
  /// landLongSteps() would leave), for a const reader such as a state hash.
  GrainStore currentGrains() const;
  /// Grains on a long step now (0 when longStepRatio is 1).
  std::size_t grainsOnLongStep() const { return flightCount_; }

  /// Kinetic energy of the grains (translation + rotation) [J].
  double kineticEnergy() const;

  /// Checkpoint of the dem state: the grains' State arrays (GrainStore::forEachArray), the
  /// wire's position, velocity and contact force, the clock, the step counters and the
  /// pair histories, in this order (checkpoint format 3). `Ar` is a functor archive (output/
  /// supplies a saver and a loader): ar(x) for each field. Saving passes the histories
  /// through their records too, so a saved and a resumed run step on from the same state.
  /// Shapes, pieces and derived state are the owner's (it rebuilds them, then prepare()).
  template <class Ar>
  void serialize(Ar& ar);
  /// After loading: checks that the state is one a run could have written: the grain
  /// arrays (checkArrays), masses, radii and drag positive and finite, vectors finite,
  /// orientations unit quaternions, pair indices in range, the wire and the clock finite.
  /// Throws std::runtime_error naming the field, the value and what is allowed.
  void checkState() const;

 private:
  // What evaluatePair returns: the separation test's part (0: none, 1: tested, 2: skipped)
  // plus kExactContact or kCarriedContact where the pair touched.
  static constexpr int kExactContact = 3, kCarriedContact = 6, kPairOutcomes = 9;
  void rebuildNeighbours();
  // Every pair's proved separation is forgotten (its next evaluation tests again), and the
  // grains on a long step land.
  void forgetSeparations() {
    if (flightCount_ > 0) landLongSteps();
    ++separationEpoch_;
  }
  // A separation proved earlier in this epoch stands while the two bodies' vertices together
  // cannot have moved by its gap (`motion`: their summed bounds now): then the test would
  // prove it again, by the same plane or sphere and without changing the cache, so skipping
  // it changes no bit. The relative slack covers the round-off of the summed bounds.
  bool separationStands(const PairState& ps, double motion) const {
    return skipSeparations_ && ps.sepEpoch == separationEpoch_ &&
           (motion - ps.sepMotion) + 1e-12 * motion < ps.cache.gap;
  }

  /// Narrow phase, accumulation and slurry: inside a parallel region of its own.
  void computeForces();
  /// The same, called by every thread of an enclosing region (World::step()'s), up to the
  /// accumulation by owner and the slurry; finishAccumulation() then follows on one thread.
  /// withFluid: evaluate the fluid after the accumulation (computeForces); the step has
  /// evaluated it in the drift pass instead and passes false.
  void forcesInRegion(bool withFluid);
  /// Sums the pair results onto the grains by owner (orphaned `omp for` over the grains:
  /// each grain adds its own pairs in pair order, so the bytes are those of one thread
  /// summing in pair order) and tallies contacts and overlaps at each pair's first grain,
  /// one slot per thread. No barrier at the end: the caller's next one closes it.
  void accumulateByOwner(const std::uint64_t (&counts)[kPairOutcomes]);
  /// One thread, after the region's accumulation has ended (a barrier): the wire's sum in
  /// pair order, the wire-ingot contacts, the tallies and the overlap guard (throws).
  void finishAccumulation();
  /// Each grain's pairs in pair order (grain pairs, then grain-piece pairs), from the pair
  /// lists; rebuilt whenever they change.
  void buildIncidence();
  /// Before a parallel region that accumulates: the incidence, one tally per thread.
  void prepareAccumulation();
  /// The step's first half kick h of the grains and their drift by `drift`, in one pass
  /// (orphaned `omp for`, four grains at a time), with the checks fused into it: finite
  /// state, the neighbour list's rebuild test, the long steps' allowance; the fluid by range.
  void kickAndDrift(double h, double drift);
  /// The step's closing half kick h of the grains (orphaned `omp for`, two at a time).
  void closingKick(double h);
  void kickWire(double h);
  void driftWire(double h);
  /// Throws on the first grain (in index order) or the wire with a non-finite position,
  /// velocity or angular momentum. The step calls it for the grains only when the drift's
  /// own check (kickAndDrift, nonFiniteGrain_) saw one, so normally it reads just the wire.
  void checkFinite(bool grains) const;
  std::size_t wireIngotContacts();
  // Multi-rate integration (WorldParams::longStepRatio; docs/MODEL.md 9).
  // The allowance A: how far an active grain (or the wire) may move during a block before
  // the grains on a long step beside it are recalled; the long step's own bound D is at
  // most A. A tenth of the skin: a grain on a long step then never forces a rebuild, and in
  // the sawing scene at full stiffness (bench/README.md) it lets 0.45 of the grain-steps
  // take the long step against 0.35 at a quarter (more pairs within reach) or at 0.04 (more
  // grains whose own displacement exceeds it).
  double longStepAllowance() const { return 0.1 * params_.skin; }
  bool multiRate() const {
    return params_.longStepRatio > 1 && (fluid_ == nullptr || fluid_->evaluatesByRange());
  }
  FlightStart flightStart(std::size_t i) const;
  // A lower bound on the distance between the bodies of grain pair p (kLarge: grain-piece)
  // now, from bounding spheres (nearest image), the wire's bounding cylinder or an ingot
  // element's face planes.
  template <bool kLarge>
  double gapBound(std::size_t p) const;
  // Whether grain i may stay on (or start) a long step: every pair of it is apart by more
  // than D_i plus the other body's allowance left (A minus what it moved in this block).
  // fresh: at the block's start, when no body has moved in it yet.
  bool flightSafe(std::size_t i, bool fresh) const;
  // Grain i's state after tau of its long step; off the long step (serial or per grain).
  void landGrain(std::size_t i, double tau);
  // landGrain's state into g (grains_ or a copy); whether z wrapped.
  bool landInto(GrainStore& g, std::size_t i, double tau) const;
  // The fluid at grain i's position (one grain of the range form, or none).
  void fluidAt(std::size_t i);
  // After the closing kick of a step that ends a block: land the grains on the long step
  // and choose those that take the next (orphaned worksharing, every thread).
  void startBlock();
  // In the serial section after the drift: recall the grains on a long step whose neighbour
  // moved beyond its allowance, or that a rebuilt list no longer proves apart; each lands at
  // the previous step's end and takes this step's kick and drift.
  void recallLongSteps(bool rebuilt);
  void kickDriftOne(std::size_t i, double h);
  template <bool kLarge>
  int evaluatePair(std::size_t p);
  // The carried overlaps of a pair list (entries with age 0 carry nothing), sized like it.
  void resetCarried();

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
  std::vector<std::uint8_t> grainTouch_, largeTouch_;  // touching flags, one byte a pair
  // Carried overlaps (WorldParams::geometryRefreshSteps > 1), indexed like the pair lists and
  // reset whenever they are rebuilt, with the evaluations since each one's exact overlap (0:
  // none to carry from); with geometryCheck, each pair's relative force error in the last
  // evaluation (-1: none, an exact overlap).
  std::vector<geom::CarriedOverlap> grainCarried_, largeCarried_;
  std::vector<std::uint32_t> grainAge_, largeAge_;
  std::vector<double> grainCheck_, largeCheck_;
  std::vector<double> grainVolume_;  // per grain, for the overlap guard
  // Incidence of the pairs on the grains (CSR): grain i's entries are
  // incidence_[incidenceStart_[i] .. incidenceStart_[i + 1]), each 2 p (grain pair p, i its
  // first grain), 2 p + 1 (grain pair p, i its second) or 2 (P + p) (grain-piece pair p;
  // P = grainPairs_.size()), in that order of p.
  std::vector<std::uint32_t> incidenceStart_;
  std::vector<std::uint64_t> incidence_;
  bool incidenceValid_ = false;
  // Per-thread tallies of the accumulation (contacts, overlap warnings, worst overlap).
  struct alignas(64) Tally {  // one cache line per thread
    std::size_t contacts = 0, warnings = 0;
    double worst = 0.0;
    std::size_t worstIndex = 0;            // into grain pairs, then grain-piece pairs (p + P)
    std::uint64_t tests = 0, skips = 0;    // separation tests and skips (narrow phase)
    std::uint64_t exact = 0, carried = 0;  // contact evaluations on exact / carried overlaps
  };
  std::vector<Tally> tallies_;
  std::size_t tallyTeam_ = 0;  // the team that wrote them
  double time_ = 0.0;
  Vec3 wireIngotForce_ = Vec3::Zero();
  std::vector<double> wireIngotNormal_;
  double wireRadius_ = 0.0;  // circumradius of the wire prism(s) about their axis
  // Motion bounds for skipping separation tests (evaluatePair): per grain, the summed
  // distance its vertices can have moved (|dx|_1 + 2 r |dq|_1 per drift, r its circumradius
  // about the centroid); the wire's summed |dx|_1. Monotone within an epoch; the epoch
  // changes whenever poses may change outside the step.
  std::vector<double> motion_;
  double wireMotion_ = 0.0;
  // inverseInertia(inertia) of each grain, for both kicks of every step: 6 divisions a grain
  // and step fewer. Derived from GrainStore::inertia and rebuilt at the first step
  // of every epoch (any mutable access to the grains starts one) or when the count changes;
  // the same divisions, so the same bits.
  std::vector<Vec3> invInertia_;
  std::uint32_t invInertiaEpoch_ = 0;
  std::uint32_t separationEpoch_ = 1;
  bool skipSeparations_ = true;
  bool updateHistory_ = true;  // false while prepare() re-evaluates forces at the same time
  // Set (atomic write) by the drift pass when a grain's state has a non-finite entry: the
  // finite check fused into the team's loop instead of a serial pass over all grains.
  char nonFiniteGrain_ = 0;
  // The largest squared displacement of a grain since the neighbour list's build, taken in
  // the drift pass (NeighbourList::displacementSq) for the step's rebuild test.
  double maxDisplacementSq_ = 0.0;
  // Multi-rate state: per grain, on a long step (1), its bound D over the block, the squared
  // bound on its displacement since the neighbour list's build, its motion bound at the
  // block's start (the allowance's origin) and whether it has used its allowance (1 new, 2
  // its neighbours handled); the wire's motion at the block's start; the block's first step.
  std::vector<std::uint8_t> inFlight_, exceeded_;
  std::vector<double> flightBound_, flightDispSq_, blockMotion_;
  double blockWireMotion_ = 0.0;
  std::uint64_t blockStartStep_ = 0;
  std::size_t flightCount_ = 0;
  char newlyExceeded_ = 0;  // set (atomic write) by the drift pass
  double landTau_ = 0.0;    // startBlock's landing time, shared by the team
  // The grains not on a long step (index order, recalled ones appended), and the largest
  // flightDispSq_ of those on one: what the drift pass visits and the bound it takes.
  std::vector<std::uint32_t> active_;
  double flightMaxDispSq_ = 0.0;
  bool landing_ = false;
  std::chrono::steady_clock::time_point phaseStart_;  // timing of the phases (one thread)
  WorldStats stats_;
};

template <class Ar>
void World::serialize(Ar& ar) {
  landLongSteps();
  GrainStore::forEachArray(grains_, [&ar](const char*, auto& v, GrainArray kind) {
    if (kind == GrainArray::State) ar(v);
  });
  ar(wire_.position);
  ar(wire_.velocity);
  ar(wire_.contactForce);
  ar(time_);
  ar(stats_.steps);
  ar(stats_.neighbourRebuilds);
  ar(stats_.overlapWarnings);
  std::vector<PairRecord> grainPairs = toRecords(grainPairs_), largePairs = toRecords(largePairs_);
  ar(grainPairs);
  ar(largePairs);
  setPairHistory(fromRecords(grainPairs), fromRecords(largePairs));
}

}  // namespace kerf::dem
