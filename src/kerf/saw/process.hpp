#pragma once
// The stepwise sawing process (MODEL.md 6, paper section 2): DEM for a period dT with
// the ingot fixed, contact events -> partition rates -> scale -> profile moved outward,
// repeated until the kerf width is stationary. Prints nothing, reads no files.
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "kerf/analysis/orientation.hpp"
#include "kerf/analysis/sine_fit.hpp"
#include "kerf/dem/world.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/geom/random.hpp"
#include "kerf/saw/config.hpp"
#include "kerf/saw/events.hpp"
#include "kerf/saw/ingot_profile.hpp"
#include "kerf/saw/removal.hpp"
#include "kerf/slurry/slurry_field.hpp"

namespace kerf::saw {

/// Thrown by the constructor when the config, though every key is in its range, gives a
/// set-up that cannot run (a time step that is not finite, or too many DEM steps per
/// process step): bad input. The message names the keys.
struct SetupError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
/// The most DEM steps one process step may take (an int, and weeks of computing per step
/// at today's speeds); the paper's baseline takes about 1e6.
inline constexpr double kMaxDemStepsPerPeriod = 1e9;

/// Thrown by runStep() when the cancel flag was raised (Ctrl-C).
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

/// One row of steps.csv (SI inside; outputs convert).
struct StepRecord {
  int step = 0;
  double time = 0.0;                // process time at the end of the step [s]
  double kerfWidth = 0.0;           // [m]
  double crackWidth = 0.0;          // [m], from this step's largest event forces
  double maxRate = 0.0;             // r_max [m/s]
  double scale = 0.0;               // s
  double feed = 0.0;                // accumulated wire advance along y [m]
  double wireX = 0.0, wireY = 0.0;  // wire centre at the end of the period, before re-centring [m]
  /// Shortest distance from the wire's surface to the moved profile [m]; <= 0: the wire
  /// rests on the ingot, and the lapping load no longer goes through the grains.
  double wireGap = 0.0;
  double removedVolume = 0.0;  // sum of V0 over this step's events [m^3]
  int grainsInZone = 0;
  int grainsLost = 0;  // total so far
  int events = 0;
  std::uint64_t contacts = 0;  // touching pairs at the end of the period
  bool moved = false;
  std::uint64_t demSteps = 0;  // total so far
  double wallSeconds = 0.0;    // this step
  /// Share of the lapping force carried by the wire-ingot contact, averaged over the period
  /// (|F_xy| of the wire-ingot contact / F_L): 0 when all of the load goes through grains.
  double wireLoadShare = 0.0;
  /// Normal impulse of the grains on the ingot over the period, sum of F dt [N s].
  double grainImpulse = 0.0;
  /// Volume removed by the wire-ingot contact this step (wire.ingot_removal = "preston")
  /// [m^3]; removedVolume holds the grains' share only.
  double wireRemovedVolume = 0.0;

  /// The fields in checkpoint order (io::ArchiveWriter stores them without padding).
  template <class S, class F>
  static void fields(S& s, F&& f) {
    f(s.step);
    f(s.time);
    f(s.kerfWidth);
    f(s.crackWidth);
    f(s.maxRate);
    f(s.scale);
    f(s.feed);
    f(s.wireX);
    f(s.wireY);
    f(s.wireGap);
    f(s.removedVolume);
    f(s.grainsInZone);
    f(s.grainsLost);
    f(s.events);
    f(s.contacts);
    f(s.moved);
    f(s.demSteps);
    f(s.wallSeconds);
    f(s.wireLoadShare);
    f(s.grainImpulse);
    f(s.wireRemovedVolume);
  }
};

/// One partition in one step (partitions.csv).
struct PartitionRecord {
  double rate = 0.0;   // [m/s]
  double depth = 0.0;  // moved this step [m]
  int events = 0;
  double maxForce = 0.0;    // [N]
  double crackDepth = 0.0;  // from maxForce [m]

  template <class S, class F>
  static void fields(S& s, F&& f) {
    f(s.rate);
    f(s.depth);
    f(s.events);
    f(s.maxForce);
    f(s.crackDepth);
  }
};

/// A sample of a grain-ingot normal force (forces.csv, paper Fig. 9).
struct ForceSample {
  double time;
  std::uint32_t grain;
  int partition;
  double force;  // [N], summed over the partition's elements

  /// The fields in checkpoint order (the end phase's forces.csv needs the last step's).
  template <class S, class F>
  static void fields(S& s, F&& f) {
    f(s.time);
    f(s.grain);
    f(s.partition);
    f(s.force);
  }
};

struct Results {
  double sawingRate = 0.0;        // maximum of the fitted sine [m/s]
  double ratePerWireSpeed = 0.0;  // sawing rate / wire speed [-]
  double kerfWidth = 0.0;         // [m]
  double crackWidth = 0.0;        // [m]
  bool converged = false;
  /// Which rule ended (or would end) the run: "stationary_sawing", "max_steps",
  /// "running" (neither yet), with the reason in words (MODEL.md 6).
  std::string stopReason = "running";
  std::string stopDetail;
  int steps = 0;
  int windowSteps = 0;  // steps actually evaluated
  int grainsLost = 0;
  analysis::SineFit fit{};             // rates in m/s
  std::vector<double> meanRate;        // per partition over the window [m/s]
  std::vector<double> windowMaxForce;  // per partition [N]
  std::vector<double> crackDepth;      // per partition from windowMaxForce [m]
  double meanKerfWidth = 0.0;          // over the window [m]
  /// Robust companions of the fitted maximum, over the same window: the plain mean of the
  /// front partitions' mean rates [m/s] (no fit, no amplitude bias from noise), the number
  /// of removal events, and the largest event force [N].
  double frontMeanRate = 0.0;
  int windowEvents = 0;
  double maxEventForce = 0.0;
  /// Steps of the window that ended with the wire on the ingot (StepRecord::wireGap <= 0).
  int windowWireContactSteps = 0;
  /// Steps of the window in which the wire rested on the ingot (wireOnIngot): the count the
  /// stop rule uses.
  int windowWireBearingSteps = 0;
  /// Removed volume per DEM time [m^3/s], sum of V0 over the events divided by the time:
  /// over the window and over the whole run. No partition areas, no fit: the most robust
  /// measure of how much a set-up removes (Preston), though not the feed rate itself.
  double windowRemovalRate = 0.0, runRemovalRate = 0.0;
  double removedVolume = 0.0;  // whole run [m^3]
  /// Time-consistent rates over the window (MODEL.md 6): each step stands for s dT of
  /// process time. feedRate = wire feed / sum(s dT); timeWeightedSawingRate = the fitted
  /// sine's maximum of sum(du_k) / sum(s dT) per partition [m/s].
  double feedRate = 0.0, timeWeightedSawingRate = 0.0;
  double windowProcessTime = 0.0;    // sum of s dT over the window [s]
  double windowWireLoadShare = 0.0;  // mean over the window
  /// Share of the window's removed volume that the wire-ingot contact removed (Preston).
  double windowWireRemovalShare = 0.0;
  analysis::OrientationStats orientationAll{}, orientationProlate{};
  int prolateCount = 0;
};

/// Static facts of the set-up (reported once).
struct SetupInfo {
  int sicGrains = 0, debrisGrains = 0;
  double sicVolume = 0.0, debrisVolume = 0.0;  // [m^3]
  double gapVolume = 0.0;                      // [m^3]
  double initialVolumeFraction = 0.0;          // grains / gap
  double timeStep = 0.0;                       // [s]
  int demStepsPerPeriod = 0;
  double wireMass = 0.0, lappingForce = 0.0;  // [kg], [N]
  /// Order of the initial random sequential addition: "random" (the grains as drawn) or,
  /// where that jams before every grain fits, "largest first" (denser packings).
  std::string placement = "random";
};

/// The post-processing of MODEL.md 6 over the last window_steps steps, from the records
/// alone (so `kerf report` can recompute it from a run's files). `longAxes` and
/// `shapeClass`: the SiC grains at the end (for the orientation statistics).
Results evaluateRun(const Config& config, const std::vector<StepRecord>& steps,
                    const std::vector<std::vector<PartitionRecord>>& partitions,
                    const IngotProfile& finalProfile, std::span<const Vec3> longAxes,
                    std::span<const std::uint8_t> shapeClass, int grainsLost);
/// The stop rule (MODEL.md 6) over the last window_steps steps: the kerf width stationary,
/// the profile moving in at least half of the steps, the wire off the ingot in all but
/// max_wire_contact_fraction of them, and the front advancing with the wire (the wire's
/// feed over the window positive and the wire-ingot gap, averaged over the window's first
/// and last quarters, changing by less than max_front_lag_fraction of it). `reason` says which
/// condition failed (or "stationary_sawing"). A step in which the wire rests on the ingot: it ended
/// on it (wireGap <= 0), or the wire-ingot contact carried more than kWireBearingShare of the
/// lapping load on average over the period (with wire.ingot_removal = "preston" the contact removes
/// what it presses on, so the wire may be off the ingot at the step's end and still have rested on
/// it).
inline constexpr double kWireBearingShare = 0.5;
bool wireOnIngot(const StepRecord& s);
struct StopCheck {
  bool stationary = false;
  std::string reason;  // "stationary_sawing" or what is missing, in words
};
StopCheck stopCheck(const Config& config, const std::vector<StepRecord>& steps);
/// stopCheck(...).stationary.
bool kerfStationary(const Config& config, const std::vector<StepRecord>& steps);

namespace detail {
/// A contact pair's history as the checkpoint stores it (Eigen members spelled out).
struct PairPod {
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
}  // namespace detail

class SawingProcess {
 public:
  /// Builds grains, wire and ingot from a validated config. Throws std::runtime_error
  /// when the grains cannot be placed without overlap.
  explicit SawingProcess(const Config& config, int threads = 0);

  /// Runs one process step: a DEM period, removal, profile update, re-centring, lost
  /// grains. Throws dem::SimulationError on a blow-up.
  const StepRecord& runStep();
  /// Benchmarks: `n` DEM steps with the ingot fixed, no removal bookkeeping (the first
  /// call prepares the period).
  void advanceDem(int n);
  /// Stationary kerf width over the window (after min_steps), or max_steps reached.
  bool finished() const;
  bool converged() const;
  Results results() const;

  const Config& config() const { return config_; }
  const SetupInfo& setup() const { return setup_; }
  const dem::World& world() const { return *world_; }
  const IngotProfile& profile() const { return profile_; }
  const IngotProfile& initialProfile() const { return initialProfile_; }
  int stepsDone() const { return static_cast<int>(steps_.size()); }
  /// Grains that have left and wait for a free spot to re-enter (grains.replenish).
  std::size_t grainsWaiting() const { return pending_.size(); }
  const std::vector<StepRecord>& steps() const { return steps_; }
  /// partitions()[s][k]: step s (0-based), partition k.
  const std::vector<std::vector<PartitionRecord>>& partitions() const { return partitions_; }
  /// Events of the last step.
  std::span<const RemovalEvent> lastEvents() const { return detector_.events(); }
  /// Force samples of the last step.
  const std::vector<ForceSample>& lastForceSamples() const { return forceSamples_; }
  /// After loading a checkpoint: the force samples of its last step (forces.csv of a run
  /// resumed in its end phase). Throws std::runtime_error for more than
  /// output.force_samples of them or one out of range (as checkRestored()).
  void restoreForceSamples(std::span<const ForceSample> samples);
  const RemovalModel& removal() const { return removal_; }
  /// The configured profile update (ingot.update) applied to a copy.
  IngotProfile movedCopy(std::span<const double> du) const;
  /// Profile offset by the crack depths of the given per-partition forces [N].
  IngotProfile crackProfile(std::span<const double> maxForce) const;

  /// Checkpoint: every piece of state that the next steps depend on. `Ar` is a
  /// functor archive (io/ supplies a saver and a loader): ar(x) for each field.
  template <class Ar>
  void serialize(Ar& ar);
  /// Polled during a DEM period; when it becomes true runStep() throws Interrupted and
  /// the state of the unfinished step is discarded (the last checkpoint stays valid).
  void setCancelFlag(const std::atomic<bool>* flag) { cancel_ = flag; }
  /// After loading a checkpoint (serialize), before restored(): checks that the loaded
  /// state is one this process could have written (sizes, indices in range, finite
  /// numbers, `step` steps done); a checksum guards against damage, not against this.
  /// Throws std::runtime_error naming the field, the value and what is allowed.
  void checkRestored(int step) const;
  /// Progress inside a process step (a paper-scale step takes minutes): runStep() calls
  /// `observer(done, total)` after every `every` DEM steps of the period (done = every,
  /// 2 every, ... < total = DEM steps per period), between DEM steps, never inside one.
  /// The observer may read the clock and print; the process itself does neither. An empty
  /// function (the default) turns it off.
  using DemObserver = std::function<void(int done, int total)>;
  void setDemObserver(DemObserver observer, int every = 1000) {
    demObserver_ = std::move(observer);
    demObserverEvery_ = std::max(1, every);
  }
  /// After loading a checkpoint: rebuild derived state (ingot pieces, gap table, lists).
  void restored();

 private:
  void buildGrains();
  /// Random sequential addition of the grains `which` (template ids) without overlap;
  /// returns how many fit.
  /// Without `unplaced` it stops at the first that does not fit (initial placement);
  /// with it, those are listed there and the rest still placed (re-insertion).
  std::size_t placeGrains(std::span<const std::size_t> which,
                          std::vector<std::size_t>* unplaced = nullptr);
  /// The y below which a grain has left the process zone: the flank ends, or
  /// grains.zone_behind_wire_um behind the wire centre where that is higher.
  double zoneEndY() const;
  bool fitsInGap(const Vec3& p, double radius) const;
  void buildIngotPieces(bool firstTime);
  void startPeriod();
  void endPeriod(StepRecord& rec);
  void removeLostGrains(StepRecord& rec);
  /// Adds V0 of one event to sumV0_, spread over its footprint (removal.footprint_diameters).
  void depositEvent(const RemovalEvent& e, double v0);

  Config config_;
  const std::atomic<bool>* cancel_ = nullptr;
  DemObserver demObserver_;
  int demObserverEvery_ = 1000;
  SetupInfo setup_;
  RemovalModel removal_;
  geom::Rng rng_;
  std::unique_ptr<dem::World> world_;
  std::unique_ptr<slurry::SlurryField> slurry_;
  IngotProfile profile_, initialProfile_;
  std::vector<std::uint32_t> ingotPieceFirst_;  // first piece index of each partition
  int elementsAlongWire_ = 1;
  EventDetector detector_;
  RemovalStep removalStep_;
  std::vector<double> sumV0_, area_, stepMaxForce_, arcStart_, wireImpulse_;
  std::vector<int> stepEvents_;
  std::vector<ForceSample> forceSamples_;
  std::vector<StepRecord> steps_;
  std::vector<std::vector<PartitionRecord>> partitions_;
  // Grains that have left and did not yet find a spot to re-enter (grains.replenish).
  std::vector<std::size_t> pending_;
  double feed_ = 0.0;
  int grainsLost_ = 0;
  std::uint64_t demSteps_ = 0;
  double zMargin_ = 0.0;
  // The full set of generated grains (shape, class, material, d), indexed by id.
  struct GrainTemplate {
    std::uint32_t shape;
    std::uint8_t material, shapeClass;
    double dEq;
  };
  std::vector<GrainTemplate> templates_;
  bool benchPrepared_ = false;
  bool radialUpdate_ = true, elasticEventForce_ = true, prestonWire_ = true;
};

template <class Ar>
void SawingProcess::serialize(Ar& ar) {
  dem::GrainStore& g = world_->grains();
  ar(g.id);
  ar(g.shape);
  ar(g.material);
  ar(g.shapeClass);
  ar(g.mass);
  ar(g.invMass);
  ar(g.radius);
  ar(g.lc);
  ar(g.dragLin);
  ar(g.dragRot);
  ar(g.inertia);
  ar(g.pos);
  ar(g.vel);
  ar(g.angMom);
  ar(g.omega);
  ar(g.rot);
  ar(g.force);
  ar(g.torque);
  ar(g.fluidVel);
  ar(g.fluidRot);
  dem::WireState& w = world_->wire();
  ar(w.position);
  ar(w.velocity);
  ar(w.contactForce);
  double t = world_->time();
  ar(t);
  world_->setTime(t);
  dem::WorldStats& st = world_->stats();
  ar(st.steps);
  ar(st.neighbourRebuilds);
  ar(st.overlapWarnings);
  // Pair histories and the profile as plain arrays (Eigen types are not trivially copyable).
  using detail::PairPod;
  auto toPods = [](std::span<const dem::PairState> v) {
    std::vector<PairPod> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      out[i] = {v[i].a,
                v[i].b,
                v[i].shift,
                v[i].cache.valid,
                v[i].touching,
                {v[i].cache.axisWorld.x(), v[i].cache.axisWorld.y(), v[i].cache.axisWorld.z()},
                {v[i].spring.x(), v[i].spring.y(), v[i].spring.z()}};
    return out;
  };
  auto fromPods = [](const std::vector<PairPod>& v) {
    std::vector<dem::PairState> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      out[i].a = v[i].a;
      out[i].b = v[i].b;
      out[i].shift = v[i].shift;
      out[i].cache.valid = v[i].cacheValid;
      out[i].touching = v[i].touching;
      out[i].cache.axisWorld = Vec3(v[i].axis[0], v[i].axis[1], v[i].axis[2]);
      out[i].spring = Vec3(v[i].spring[0], v[i].spring[1], v[i].spring[2]);
    }
    return out;
  };
  std::vector<PairPod> gp = toPods(world_->grainPairs()), lp = toPods(world_->largePairs());
  ar(gp);
  ar(lp);
  world_->setPairHistory(fromPods(gp), fromPods(lp));
  std::vector<double> xy;
  for (const Vec2& v : profile_.vertices()) {
    xy.push_back(v.x());
    xy.push_back(v.y());
  }
  ar(xy);
  std::vector<Vec2> verts(xy.size() / 2);
  for (std::size_t i = 0; i < verts.size(); ++i) verts[i] = Vec2(xy[2 * i], xy[2 * i + 1]);
  profile_.setVertices(std::move(verts));
  auto rs = rng_.state();
  ar(rs);
  rng_.setState(rs);
  ar(steps_);
  std::size_t ns = partitions_.size();
  ar(ns);
  // One record per step: a damaged count must not allocate (checkRestored checks the rest).
  if (ns != steps_.size())
    throw std::runtime_error("checkpoint: " + std::to_string(ns) + " partition records for " +
                             std::to_string(steps_.size()) + " steps");
  partitions_.resize(ns);
  for (auto& p : partitions_) ar(p);
  ar(feed_);
  ar(grainsLost_);
  ar(demSteps_);
  ar(pending_);
  // Events still open at the end of the last period continue into the next (MODEL.md 5).
  std::vector<OpenEvent> open = detector_.openEvents();
  ar(open);
  detector_.restoreOpen(open);
}

}  // namespace kerf::saw
