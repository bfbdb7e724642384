// SawingProcess after a checkpoint was loaded: the checks of the restored state (a
// checksum guards against damage, not against a file that no run wrote) and the rebuild
// of what is derived from it.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "kerf/dem/state_check.hpp"
#include "kerf/saw/process.hpp"

namespace kerf::saw {

using namespace dem::check;

void SawingProcess::checkRestored(int step) const {
  range("step", step, 0, std::numeric_limits<int>::max());
  if (step != stepsDone())
    fail("step = " + std::to_string(step) + ", but the checkpoint holds " +
         std::to_string(stepsDone()) + " step records");
  range("grain count", static_cast<double>(world_->grains().size()), 0,
        static_cast<double>(templates_.size()));
  // The dem state: one entry per grain in every array, physical values, pairs in range,
  // the wire and the clock.
  world_->checkState();
  checkGrainIds();
  for (const Vec2& v : profile_.vertices())
    if (!v.allFinite()) fail("a profile vertex is not finite");
  const auto rs = rng_.state();
  if ((rs[0] | rs[1] | rs[2] | rs[3]) == 0) fail("the random generator's state is all zero");
  checkRecords();
}

void SawingProcess::checkGrainIds() const {
  // Each grain is a template's grain, at most once, in the zone or waiting.
  const dem::GrainStore& g = world_->grains();
  const double templates = static_cast<double>(templates_.size());
  std::vector<std::uint8_t> seen(templates_.size(), 0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const std::string grain = "grain " + std::to_string(i);
    range(grain + " id", g.id[i], 0, templates - 1);
    const GrainTemplate& t = templates_[g.id[i]];
    if (seen[g.id[i]]++) fail("grain id " + std::to_string(g.id[i]) + " appears twice");
    if (g.shape[i] != t.shape || g.material[i] != t.material || g.shapeClass[i] != t.shapeClass)
      fail(grain + " (id " + std::to_string(g.id[i]) +
           "): shape, material or class differ from the grain of that id");
  }
  for (const std::size_t id : pending_) {
    range("waiting grain id", static_cast<double>(id), 0, templates - 1);
    if (seen[id]++)
      fail("waiting grain id " + std::to_string(id) + " is also in the zone or twice");
  }
}

void SawingProcess::checkRecords() const {
  // Step records: steps 1, 2, ... in order, finite, one record per partition each.
  const double templates = static_cast<double>(templates_.size());
  const int np = profile_.partitionCount();
  // grains_lost counts departures since the start. A grain leaves at most once unless
  // grains come back (replenish, or the inflow's moves from behind): then only that the
  // count never falls bounds it.
  const double mostLost = params_.replenish || params_.inflowFill
                              ? static_cast<double>(std::numeric_limits<int>::max())
                              : templates;
  int lostBefore = 0;
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    const StepRecord& r = steps_[i];
    const std::string rec = "step record " + std::to_string(i + 1);
    if (r.step != static_cast<int>(i) + 1) fail(rec + " holds step " + std::to_string(r.step));
    for (const double v : {r.time, r.kerfWidth, r.crackWidth, r.maxRate, r.scale, r.feed, r.wireX,
                           r.wireY, r.wireGap, r.removedVolume, r.wallSeconds, r.wireLoadShare,
                           r.grainImpulse, r.wireRemovedVolume})
      finite(rec + " value", v);
    range(rec + " grains_lost", r.grainsLost, lostBefore, mostLost);
    lostBefore = r.grainsLost;
    range(rec + " grains_in_zone", r.grainsInZone, 0, templates);
    range(rec + " events", r.events, 0, std::numeric_limits<int>::max());
    if (partitions_[i].size() != static_cast<std::size_t>(np))
      fail(rec + ": " + std::to_string(partitions_[i].size()) + " partition records for " +
           std::to_string(np) + " partitions");
    for (const PartitionRecord& p : partitions_[i]) {
      for (const double v : {p.rate, p.depth, p.maxForce, p.crackDepth})
        finite(rec + " partition value", v);
      range(rec + " partition events", p.events, 0, std::numeric_limits<int>::max());
    }
  }
  finite("feed", feed_);
  range("grains lost", grainsLost_, 0, mostLost);
  if (!steps_.empty() && steps_.back().grainsLost != grainsLost_)
    fail("grains lost = " + std::to_string(grainsLost_) + ", but the last step record says " +
         std::to_string(steps_.back().grainsLost));
  for (const OpenEvent& e : detector_.openEvents()) {
    range("open event: partition", static_cast<double>(e.key & 0xffffffffULL), 0, np - 1.0);
    range("open event: grain id", static_cast<double>(e.key >> 32), 0, templates - 1);
    for (const double v : {e.startTime, e.peakTime, e.maxForce, e.along})
      finite("open event value", v);
  }
}

void SawingProcess::restoreForceSamples(std::span<const ForceSample> samples) {
  // Checked as checkRestored() checks the state; assign() stays within the reserved
  // capacity, at which the sampling in runStep() stops.
  if (samples.size() > forceSamples_.capacity())
    throw std::runtime_error(std::to_string(samples.size()) + " force samples; allowed: at most " +
                             std::to_string(forceSamples_.capacity()) + " (output.force_samples)");
  const int np = profile_.partitionCount();
  for (const ForceSample& f : samples)
    if (!std::isfinite(f.time) || !std::isfinite(f.force) || f.partition < 0 || f.partition >= np ||
        f.grain >= templates_.size())
      throw std::runtime_error("a force sample of grain " + std::to_string(f.grain) +
                               " on partition " + std::to_string(f.partition) +
                               " is impossible (grain or partition out of range, or not finite)");
  forceSamples_.assign(samples.begin(), samples.end());
}

void SawingProcess::restored() {
  ingot_.rebuild(profile_, *world_);
  slurry_->assignDragCoefficients(world_->grains());
}

}  // namespace kerf::saw
