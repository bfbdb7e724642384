#pragma once
// `kerf bench`'s measurement of a prepared scene: timed rounds of DEM steps (wall-clock and
// process CPU time), the time split per phase of the step (dem::WorldStats), contacts per
// grain, the state after the steps (state_hash), and the report of it as JSON fields or one
// line of text.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kerf/bench/options.hpp"
#include "kerf/bench/scenes.hpp"
#include "kerf/dem/grain_store.hpp"
#include "kerf/dem/world.hpp"

namespace kerf::bench {

/// The timed steps of one or more rounds.
struct Timing {
  double wall = 0.0, cpu = 0.0;  // [s]; cpu: the whole process's, all threads
  double contactsPerStep = 0.0;
  std::size_t grainGrain = 0, grainLarge = 0;  // touching pairs after the last timed step
  dem::WorldStats before, after;
};

/// One thread count's measurement: `o.repeat` rounds, the median rate, contacts, the phase
/// split and the state after them.
struct Measured {
  int threads = 1;
  Timing t;
  std::vector<double> roundRates;
  double stepsPerSecond = 0.0, grains = 0.0, perGrain = 0.0, coordination = 0.0;
  double skipShare = 0.0;
  double longShare = 0.0;  // grain-steps inside a long step (integrator.long_step_ratio)
  // Contact evaluations on the exact overlap (contact.geometry_refresh_steps); the force
  // errors of the carried ones (contact.geometry_check).
  double exactShare = 1.0;
  dem::ErrorHistogram forceError;
  double split[4] = {0.0, 0.0, 0.0, 0.0};  // neighbour, narrow, forces, integrate [s]
  std::string hash;
};

/// Times `o.repeat` rounds of `o.steps` steps of `scene` on the team as it is set;
/// `threads` is its size, as the report gives it.
Measured measure(const Scene& scene, const Options& o, int threads);

/// The grains' state (dem::grainStateHash) as 16 hex digits: equal on any thread count and
/// for builds that give the same bits.
std::string stateHash(const dem::GrainStore& g);

/// What one thread count measured, as the JSON report's fields.
nlohmann::json measuredJson(const Measured& m);

/// What one thread count measured, as one line of text.
std::string measuredLine(const Measured& m);

}  // namespace kerf::bench
