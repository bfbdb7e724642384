#pragma once
// The stepwise sawing process (MODEL.md 3, paper section 2): DEM for a period dT with
// the ingot fixed, contact events -> partition rates -> scale -> profile moved outward,
// repeated until the kerf width is stationary. Prints nothing, reads no files, and sets
// nothing process-wide (the OpenMP thread count is the caller's: app/).
//
// Its seams: saw/params (the SI parameters, built once from the Config), saw/setup (the
// scene: grains drawn and placed, wire, ingot pieces, time step), this class (the process
// step and the run's state), saw/evaluate (stop rule and Results from the records).
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "kerf/dem/world.hpp"
#include "kerf/geom/random.hpp"
#include "kerf/saw/config.hpp"
#include "kerf/saw/evaluate.hpp"
#include "kerf/saw/events.hpp"
#include "kerf/saw/ingot_profile.hpp"
#include "kerf/saw/params.hpp"
#include "kerf/saw/records.hpp"
#include "kerf/saw/removal.hpp"
#include "kerf/saw/setup.hpp"
#include "kerf/slurry/slurry_field.hpp"

namespace kerf::saw {

/// Thrown by runStep() when the cancel flag was raised (Ctrl-C).
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

class SawingProcess {
 public:
  /// Builds grains, wire and ingot from a validated config. Throws SetupError for a set-up
  /// that cannot run, std::runtime_error when the grains cannot be placed without overlap.
  explicit SawingProcess(const Config& config);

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
  const ProcessParams& params() const { return params_; }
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

  /// Checkpoint: every piece of state that the next steps depend on: the dem state
  /// (World::serialize), then the profile, the random state, the records, the feed, the
  /// lost and waiting grains and the open events. `Ar` is a functor archive (output/ supplies
  /// a saver and a loader): ar(x) for each field.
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
  /// The observer may print and decide on the clock; the process reads it only to time its
  /// steps (`wall_s`) and never decides anything on it. An empty
  /// function (the default) turns it off.
  using DemObserver = std::function<void(int done, int total)>;
  void setDemObserver(DemObserver observer, int every = 1000) {
    demObserver_ = std::move(observer);
    demObserverEvery_ = std::max(1, every);
  }
  /// After loading a checkpoint: rebuild the derived state (the ingot pieces and the grains'
  /// drag coefficients).
  void restored();

 private:
  /// What one DEM period sums besides the events.
  struct PeriodSums {
    double wireLoad = 0.0;      // over DEM steps of |F_xy| of the wire-ingot contact [N]
    double grainImpulse = 0.0;  // the grains' elastic normal impulse on the ingot [N s]
  };
  void startPeriod();
  /// After one DEM step: the grain-ingot forces into the event detector (and the force
  /// samples), the grains' and the wire's normal impulse on the ingot.
  void collectIngotContacts(bool sample, PeriodSums& sums);
  void endPeriod(StepRecord& rec);
  /// The step's removed volume per partition into sumV0_ (events over their footprints,
  /// the Preston wire), then rates, scale and depths (removalStep_).
  void computeStepRemoval(StepRecord& rec);
  std::vector<PartitionRecord> partitionRecords() const;
  /// The profile moved by the step's depths, the frame re-centred on the wire in y (the
  /// feed accumulated), the ingot pieces rebuilt once.
  void moveProfileAndRecentre(StepRecord& rec);
  void removeLostGrains(StepRecord& rec);
  /// grains.inflow_fill: the sectors ahead of the wire below the inflow's fraction filled
  /// from the waiting grains and from behind (saw::fillAhead).
  void fillFromBehind();
  /// Adds V0 of one event to sumV0_, spread over its footprint (removal.footprint_diameters).
  void depositEvent(const RemovalEvent& e, double v0);
  /// checkRestored()'s part for the grains' identities and the waiting grains.
  void checkGrainIds() const;
  /// checkRestored()'s part for the step and partition records and the open events.
  void checkRecords() const;

  Config config_;
  ProcessParams params_;
  const std::atomic<bool>* cancel_ = nullptr;
  DemObserver demObserver_;
  int demObserverEvery_ = 1000;
  SetupInfo setup_;
  RemovalModel removal_;
  geom::Rng rng_;
  std::unique_ptr<dem::World> world_;
  std::unique_ptr<slurry::SlurryField> slurry_;
  IngotProfile profile_, initialProfile_;
  IngotPieces ingot_;
  EventDetector detector_;
  RemovalStep removalStep_;
  std::vector<double> memoryRate_;  // the remembered rates (removal.rate_memory_steps)
  std::vector<double> sumV0_, stepMaxForce_, arcStart_, wireImpulse_;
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
  std::vector<GrainTemplate> templates_;
  bool benchPrepared_ = false;
};

template <class Ar>
void SawingProcess::serialize(Ar& ar) {
  world_->serialize(ar);
  // The profile as plain numbers (Eigen types are not trivially copyable).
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
  // Events still open at the end of the last period continue into the next (MODEL.md 2).
  std::vector<OpenEvent> open = detector_.openEvents();
  ar(open);
  detector_.restoreOpen(open);
}

}  // namespace kerf::saw
