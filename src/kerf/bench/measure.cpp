#include "kerf/bench/measure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ctime>

#include "kerf/dem/state_hash.hpp"

namespace kerf::bench {
namespace {

// CPU time of the whole process (all threads) [s]: on a loaded machine wall-clock rates
// measure the share of the cores a run got; with one thread, steps per CPU second do not.
double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Timing timeSteps(const Scene& s, int steps) {
  Timing t;
  t.before = s.world->stats();
  std::uint64_t contactSum = 0;
  const double cpu0 = processCpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    s.step();
    contactSum += s.world->stats().contacts;
  }
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.cpu = processCpuSeconds() - cpu0;
  t.after = s.world->stats();
  t.contactsPerStep = static_cast<double>(contactSum) / steps;
  for (const std::uint8_t f : s.world->grainTouching()) t.grainGrain += f;
  for (const std::uint8_t f : s.world->largeTouching()) t.grainLarge += f;
  return t;
}

// --repeat rounds after one warm-up: the rate is their median (a loaded machine slows
// single rounds); contacts and the phase split are over all rounds.
Timing timeRounds(const Scene& scene, const Options& o, std::vector<double>& roundRates) {
  Timing t;
  for (int k = 0; k < o.repeat; ++k) {
    const Timing r = timeSteps(scene, o.steps);
    roundRates.push_back(o.steps / r.wall);
    if (k == 0) {
      t = r;
    } else {
      t.contactsPerStep = (t.contactsPerStep * k + r.contactsPerStep) / (k + 1);
      t.wall += r.wall;
      t.cpu += r.cpu;
      t.after = r.after;
      t.grainGrain = r.grainGrain;
      t.grainLarge = r.grainLarge;
    }
  }
  return t;
}

}  // namespace

std::string stateHash(const dem::GrainStore& g) {
  return fmt::format("{:016x}", dem::grainStateHash(g));
}

Measured measure(const Scene& scene, const Options& o, int threads) {
  Measured m;
  m.threads = threads;
  m.t = timeRounds(scene, o, m.roundRates);
  const Timing& t = m.t;
  std::vector<double> sorted = m.roundRates;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t mid = sorted.size() / 2;
  m.stepsPerSecond = sorted.size() % 2 == 1 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]);
  m.grains = static_cast<double>(scene.world->grains().size());
  m.split[0] = t.after.secondsNeighbour - t.before.secondsNeighbour;
  m.split[1] = t.after.secondsNarrow - t.before.secondsNarrow;
  m.split[2] = t.after.secondsForces - t.before.secondsForces;
  m.split[3] = t.after.secondsIntegrate - t.before.secondsIntegrate;
  // Touching pairs per grain (each pair once, grain-wall and wire-ingot pairs included),
  // mean over the timed steps; and the coordination number of the last step: contacts
  // per grain counted at both grains of a pair, walls once (what DEM codes usually quote).
  m.perGrain = t.contactsPerStep / m.grains;
  m.coordination =
      (2.0 * static_cast<double>(t.grainGrain) + static_cast<double>(t.grainLarge)) / m.grains;
  // Of the pairs that reached the separation test in the timed steps, the share whose
  // separation proved at an earlier step still stood (World::evaluatePair).
  const auto tests = t.after.separationTests - t.before.separationTests;
  m.skipShare = tests > 0
                    ? static_cast<double>(t.after.separationSkips - t.before.separationSkips) /
                          static_cast<double>(tests)
                    : 0.0;
  // Of the timed grain-steps, the share taken inside a long step (docs/MODEL.md 9).
  const auto stepped = t.after.steps - t.before.steps;
  m.longShare = stepped > 0
                    ? static_cast<double>(t.after.longGrainSteps - t.before.longGrainSteps) /
                          (m.grains * static_cast<double>(stepped))
                    : 0.0;
  const auto exact = t.after.exactContacts - t.before.exactContacts;
  const auto carried = t.after.carriedContacts - t.before.carriedContacts;
  m.exactShare =
      exact + carried > 0 ? static_cast<double>(exact) / static_cast<double>(exact + carried) : 1.0;
  m.forceError = t.after.carriedForceError.since(t.before.carriedForceError);
  m.hash = stateHash(scene.world->currentGrains());
  return m;
}

nlohmann::json measuredJson(const Measured& m) {
  const Timing& t = m.t;
  return {{"threads", m.threads},
          {"round_steps_per_s", m.roundRates},
          {"contacts_per_step", t.contactsPerStep},
          {"contacts_per_grain", m.perGrain},
          {"coordination_number", m.coordination},
          {"steps_per_s", m.stepsPerSecond},
          {"grain_steps_per_s", m.stepsPerSecond * m.grains},
          {"seconds",
           {{"neighbour", m.split[0]},
            {"narrow", m.split[1]},
            {"forces", m.split[2]},
            {"integrate", m.split[3]},
            {"total", t.wall},
            {"cpu", t.cpu}}},
          {"neighbour_rebuilds", t.after.neighbourRebuilds - t.before.neighbourRebuilds},
          {"separation_skip_share", m.skipShare},
          {"long_step_share", m.longShare},
          {"exact_contact_share", m.exactShare},
          {"carried_force_error",
           {{"contacts", m.forceError.total},
            {"median", m.forceError.quantile(0.5)},
            {"p99", m.forceError.quantile(0.99)},
            {"largest", m.forceError.largest}}},
          {"state_hash", m.hash}};
}

std::string measuredLine(const Measured& m) {
  const Timing& t = m.t;
  return fmt::format(
      "{} threads, {:.0f} contacts/step ({:.3f} per grain, coordination {:.2f}), {:.1f} steps/s, "
      "{:.3g} grain-steps/s | neighbour {:.1f} %, narrow {:.1f} %, forces {:.1f} %, integration "
      "{:.1f} % ({} rebuilds, {:.0f} % of separation tests skipped, {:.0f} % of grain-steps on the "
      "long step, {:.0f} % of contacts exact) | state {}",
      m.threads, t.contactsPerStep, m.perGrain, m.coordination, m.stepsPerSecond,
      m.stepsPerSecond * m.grains, 100 * m.split[0] / t.wall, 100 * m.split[1] / t.wall,
      100 * m.split[2] / t.wall, 100 * m.split[3] / t.wall,
      t.after.neighbourRebuilds - t.before.neighbourRebuilds, 100.0 * m.skipShare,
      100.0 * m.longShare, 100.0 * m.exactShare, m.hash);
}

}  // namespace kerf::bench
