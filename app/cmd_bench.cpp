// `kerf bench`: the speed of the DEM engine on benchmark scenes (issues 3 and 11):
//   channel  the wire pressed into a kerf full of F800 grains (bench/README.md);
//   sawing   the real process scene of a preset after the wire has closed the gap;
//   box      F800 grains poured into a closed box under gravity and settled (the packing
//            other DEM codes benchmark).
// Every scene times `--steps` DEM steps after an untimed warm-up and reports grain-steps/s,
// contacts per grain and the time split per phase of the step (dem::WorldStats).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "bench_scenes.hpp"
#include "cli_checks.hpp"
#include "command.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/dem/state_hash.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/saw/process.hpp"
#include "run_common.hpp"

namespace kerf::app {
namespace {
constexpr double kUm = 1e-6;

// What a scene hands to the timing: how to advance one DEM step and the world it runs.
struct Scene {
  std::function<void()> step;
  const dem::World* world = nullptr;
  nlohmann::json setup;  // scene facts for the report (untimed preparation)
};

// CPU time of the whole process (all threads) [s]: on a loaded machine wall-clock rates
// measure the share of the cores a run got; with one thread, steps per CPU second do not.
double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
  double wall = 0.0, cpu = 0.0;
  double contactsPerStep = 0.0;
  std::size_t grainGrain = 0, grainLarge = 0;  // touching pairs after the last timed step
  dem::WorldStats before, after;
};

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

// ---------------------------------------------------------------------------------------
// channel: F800 grains in a narrow kerf (gap 12 um, the quick preset's) at 2400 grains per
// mm of wire, about as dense as random placement allows there; the contact model of the
// preset (default quick: stiffness x 0.04; the cost per contact does not depend on it) and
// a 5 MPa lapping pressure, so that the wire crosses the gap and packs the grains against
// the front during the warm-up.
Config channelConfig(const BenchOptions& o, Config c) {
  c.grains.count = o.grains;
  c.domain.length_mm = std::max(0.05, o.grains / 2400.0);
  c.wire.pressure_MPa = o.pressure_MPa;
  c.process.period_us = 1.0;
  return c;
}

// ---------------------------------------------------------------------------------------
// sawing: the preset's own process scene once the wire has closed the initial gap. Crossing
// the gap under the preset's lapping force takes tens of microseconds of DEM time (about
// 10^6 DEM steps at the paper's scale), so the approach runs the same set-up under
// --approach-boost (default 10) times the lapping pressure until the wire has stalled on the grains
// (its velocity towards the front below kStallFraction of its peak); that state (grains, wire,
// contact histories, through the checkpoint serializer) then continues under the preset's
// own pressure and settles for the warm-up steps before the timed steps. The ingot stays
// fixed (SawingProcess::advanceDem: no removal), as within one process step.
constexpr double kStallFraction = 0.1;
constexpr int kApproachChunk = 200;          // DEM steps between looks at the wire
constexpr long kApproachMaxSteps = 4000000;  // a bound: a set-up whose wire never stalls

double wireGap(const saw::SawingProcess& p) {
  const Vec3& w = p.world().wire().position;
  return p.profile().distanceTo(Vec2(w.x(), w.y())) - p.params().wireRadius;
}

// The state of anything with serialize() (a process, a world) through the checkpoint
// serializer, and that state loaded into a fresh one (`source` names it in a loader's
// error), as a checkpoint is saved and resumed.
template <class T>
std::vector<std::byte> stateOf(T& x) {  // saving only reads x
  output::ArchiveWriter w;
  output::ArchiveSaver saver{w};
  x.serialize(saver);
  return w.bytes();
}

template <class T>
void loadState(T& x, const std::vector<std::byte>& bytes, const char* source) {
  output::ArchiveReader r(bytes, source);
  output::ArchiveLoader loader{r};
  x.serialize(loader);
  r.expectEnd();
}

// A fresh process of config `c` in the state `bytes`, as a resumed run continues.
std::unique_ptr<saw::SawingProcess> processInState(const Config& c,
                                                   const std::vector<std::byte>& bytes,
                                                   const char* source) {
  auto p = std::make_unique<saw::SawingProcess>(c);
  loadState(*p, bytes, source);
  p->restored();
  return p;
}

std::unique_ptr<saw::SawingProcess> sawingProcess(const BenchOptions& o, const Config& c,
                                                  nlohmann::json& setup) {
  Config fast = c;
  fast.wire.pressure_MPa *= o.approachBoost;
  saw::SawingProcess approach(fast);
  const double gap0 = wireGap(approach);
  double peak = 0.0;
  long steps = 0;
  for (;;) {
    approach.advanceDem(kApproachChunk);
    steps += kApproachChunk;
    const double vy = approach.world().wire().velocity.y();
    peak = std::max(peak, vy);
    if (peak > 0.0 && vy < kStallFraction * peak) break;
    if (steps >= kApproachMaxSteps)
      throw std::runtime_error(fmt::format(
          "sawing scene: the wire did not stall on the grains within {} DEM steps of the approach "
          "(wire gap {:.2f} um of {:.2f} um at the start)",
          steps, wireGap(approach) * 1e6, gap0 * 1e6));
  }
  auto p = processInState(c, stateOf(approach), "sawing scene approach");
  setup = {{"approach_pressure_MPa", fast.wire.pressure_MPa},
           {"approach_steps", steps},
           {"approach_peak_wire_speed_m_s", peak},
           {"initial_wire_gap_um", gap0 * 1e6},
           {"wire_gap_after_approach_um", wireGap(*p) * 1e6},
           {"pressure_MPa", c.wire.pressure_MPa},
           {"length_mm", c.domain.length_mm},
           {"dem_steps_per_period", p->setup().demStepsPerPeriod}};
  return p;
}

// The options a scene does not take are refused (exit 2), naming the option.
void checkBenchOptions(const BenchOptions& o) {
  static const std::vector<std::string> kScenes = {"channel", "sawing", "box"};
  if (std::find(kScenes.begin(), kScenes.end(), o.scene) == kScenes.end())
    throw BadInput("--scene '" + o.scene + "': unknown scene; allowed: channel, sawing, box");
  if (!o.preset.empty() && !config::isPreset(o.preset)) {
    std::string names;
    for (const auto& p : config::presets()) names += (names.empty() ? "" : ", ") + p.name;
    throw BadInput("--preset '" + o.preset + "': unknown preset; allowed: " + names);
  }
  if (o.scene == "sawing" && o.grainsGiven)
    throw BadInput(
        "--grains applies to --scene channel and box; the sawing scene takes its grains "
        "from --preset (or --set grains.count=N)");
  if (o.scene != "channel" && o.pressureGiven)
    throw BadInput(
        "--pressure applies to --scene channel only; the sawing scene uses the preset's "
        "(--set wire.pressure_MPa=P)");
  if (o.scene != "box" && o.gravityGiven) throw BadInput("--gravity applies to --scene box only");
  if (o.scene != "sawing" && o.boostGiven)
    throw BadInput("--approach-boost applies to --scene sawing only");
}

// A scene built and warmed up: what is timed, and what keeps it alive.
struct PreparedScene {
  Scene scene;
  std::unique_ptr<saw::SawingProcess> process;
  BoxScene box;
  int warmup = 0;
  double timeStep = 0.0;
};

// The scene's state (a process's checkpoint, or the box world's), to time every count of
// --thread-curve from the very same state.
std::vector<std::byte> sceneState(const PreparedScene& ps) {
  return ps.process ? stateOf(*ps.process) : stateOf(*ps.box.world);
}

// A fresh scene of the same set-up in the state `bytes` (sceneState), as a resumed run
// continues a checkpoint.
PreparedScene restoredScene(const PreparedScene& from, const std::vector<std::byte>& bytes,
                            const BenchOptions& o, const Config& c) {
  PreparedScene ps;
  ps.scene.setup = from.scene.setup;
  ps.warmup = from.warmup;
  ps.timeStep = from.timeStep;
  if (from.process) {
    ps.process = processInState(from.process->config(), bytes, "bench scene state");
    saw::SawingProcess* p = ps.process.get();
    ps.scene.world = &p->world();
    ps.scene.step = [p] { p->advanceDem(1); };
  } else {
    ps.box = makeBox(o, c);
    dem::World* w = ps.box.world.get();
    loadState(*w, bytes, "bench scene state");
    w->prepare();
    ps.scene.world = w;
    ps.scene.step = [w] { w->step(); };
  }
  return ps;
}

PreparedScene prepareScene(const BenchOptions& o, const Config& c) {
  PreparedScene ps;
  Scene& scene = ps.scene;
  int& warmup = ps.warmup;
  warmup = o.warmup;
  if (o.scene == "box") {
    if (warmup < 0) warmup = 40000;
    ps.box = makeBox(o, c);
    const BoxScene& box = ps.box;
    dem::World* w = box.world.get();
    scene.world = w;
    scene.step = [w] { w->step(); };
    ps.timeStep = w->params().dt;
    for (int s = 0; s < warmup; ++s) w->step();
    // Settled: the kinetic energy per grain against the work of gravity over one median
    // grain diameter (m g d50); a falling grain is at ~1 and more.
    scene.setup = {{"box_width_um", box.width * 1e6},
                   {"period_length_um", w->params().periodLength * 1e6},
                   {"fill_height_um", box.fillHeight * 1e6},
                   {"gravity_m_s2", o.gravity},
                   {"kinetic_energy_per_m_g_d50", w->kineticEnergy() /
                                                      static_cast<double>(w->grains().size()) /
                                                      (box.meanMass * o.gravity * box.d50)}};
  } else {
    if (o.scene == "channel") {
      if (warmup < 0) warmup = 20000;
      ps.process = std::make_unique<saw::SawingProcess>(channelConfig(o, c));
    } else {
      if (warmup < 0) warmup = 50000;
      ps.process = sawingProcess(o, c, scene.setup);
    }
    saw::SawingProcess* p = ps.process.get();
    scene.world = &p->world();
    scene.step = [p] { p->advanceDem(1); };
    ps.timeStep = p->setup().timeStep;
    p->advanceDem(warmup);
    if (o.scene == "sawing") scene.setup["wire_gap_after_warmup_um"] = wireGap(*p) * 1e6;
  }
  return ps;
}

// --repeat rounds after one warm-up: the rate is their median (a loaded machine slows
// single rounds); contacts and the phase split are over all rounds.
Timing timeRounds(const Scene& scene, const BenchOptions& o, std::vector<double>& roundRates) {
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

// The grains' state after the timed steps (dem::grainStateHash), as 16 hex digits: equal on
// any thread count and for builds that give the same bits.
std::string stateHash(const dem::GrainStore& g) {
  return fmt::format("{:016x}", dem::grainStateHash(g));
}

// One thread count's measurement: --repeat rounds, the median rate, contacts, the phase
// split and the state after them.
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

Measured measure(const Scene& scene, const BenchOptions& o, int threads) {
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

// What one thread count measured, as the JSON report's fields.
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

// --thread-curve: the scene prepared once (on the most threads asked for), its state kept,
// and every count timed from that state in a fresh scene, so that the counts differ in
// nothing but the threads and must end in the same state_hash. Exit 1 where they do not.
int threadCurve(const BenchOptions& o, const Config& c) {
  const int most = *std::max_element(o.threadCurve.begin(), o.threadCurve.end());
  setTeamSize(most);
  const PreparedScene prepared = prepareScene(o, c);
  const std::vector<std::byte> state = sceneState(prepared);
  std::vector<Measured> curve;
  for (const int asked : o.threadCurve) {
    // The team the steps get (1 in a build without OpenMP), as the single-count path reports.
    const int threads = setTeamSize(asked);
    const PreparedScene ps = restoredScene(prepared, state, o, c);
    curve.push_back(measure(ps.scene, o, threads));
  }
  bool same = true;
  for (const auto& m : curve) same &= m.hash == curve.front().hash;
  const double base = curve.front().stepsPerSecond;
  if (o.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& m : curve) {
      nlohmann::json r = measuredJson(m);
      r["speedup"] = m.stepsPerSecond / base;
      rows.push_back(r);
    }
    nlohmann::json j{{"scene", o.scene},
                     {"preset", c.name},
                     {"grains", curve.front().grains},
                     {"steps", o.steps},
                     {"repeat", o.repeat},
                     {"warmup", prepared.warmup},
                     {"time_step_s", prepared.timeStep},
                     {"thread_curve", rows},
                     {"same_state_hash", same}};
    if (!prepared.scene.setup.is_null()) j["setup"] = prepared.scene.setup;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("scene %s (%s): %d grains, %d steps x %d rounds from one state\n", o.scene.c_str(),
                c.name.c_str(), static_cast<int>(curve.front().grains), o.steps, o.repeat);
    for (const auto& m : curve)
      std::printf("  speedup %.2f: %s\n", m.stepsPerSecond / base, measuredLine(m).c_str());
  }
  if (!same) {
    std::fprintf(stderr,
                 "kerf bench: the thread counts ended in different states (state_hash): the "
                 "results depend on the thread count\n");
    return kFailed;
  }
  return kOk;
}

// The scene's memory, estimated as a run's (output::checkRunMemory), before the set-up: exit 2
// naming --grains (or the preset's keys for the sawing scene) rather than std::bad_alloc
// after minutes of set-up.
void checkBenchMemory(const BenchOptions& o, const Config& c) {
  const bool byGrains = o.scene != "sawing";
  try {
    output::checkRunMemory(byGrains ? channelConfig(o, c) : c, "kerf bench --scene " + o.scene);
  } catch (const config::ConfigError& e) {
    if (!byGrains) throw BadInput(e.what());
    throw BadInput(fmt::format(
        "--grains {}: the {} scene needs about {:.3g} GB of memory for its grains, more than the "
        "{:.3g} GB this machine allows (physical memory, cgroup and ulimit); lower --grains",
        o.grains, o.scene, o.grains * output::kBytesPerGrain / 1e9,
        output::memoryBudgetBytes() / 1e9));
  }
}

int benchCommand(const BenchOptions& o) {
  checkBenchOptions(o);
  const Config c = resolveConfig("", o.preset, o.sets);
  checkBenchMemory(o, c);
  // The set-up grows faster than the grain count (placing them, the warm-up): say so first.
  std::fprintf(stderr,
               "kerf bench: setting up the %s scene (%s) and its warm-up; then %d timed "
               "steps x %d round%s\n",
               o.scene.c_str(),
               o.scene == "sawing" ? ("preset " + c.name).c_str()
                                   : fmt::format("{} grains", o.grains).c_str(),
               o.steps, o.repeat, o.repeat == 1 ? "" : "s");
  if (!o.threadCurve.empty()) return threadCurve(o, c);
  const int threads = setTeamSize(o.threads);
  const PreparedScene prepared = prepareScene(o, c);
  const Measured m = measure(prepared.scene, o, threads);
  if (o.json) {
    nlohmann::json j = measuredJson(m);
    j.update({{"scene", o.scene},
              {"preset", c.name},
              {"grains", m.grains},
              {"steps", o.steps},
              {"repeat", o.repeat},
              {"warmup", prepared.warmup},
              {"time_step_s", prepared.timeStep}});
    if (!prepared.scene.setup.is_null()) j["setup"] = prepared.scene.setup;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("scene %s (%s): %d grains, %s\n", o.scene.c_str(), c.name.c_str(),
                static_cast<int>(m.grains), measuredLine(m).c_str());
  }
  return kOk;
}

void setupBench(CLI::App& root, int* code) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* sub =
      root.add_subcommand("bench", "Measure the DEM engine's speed on a benchmark scene");
  sub->add_option(
      "--scene", o->scene,
      "benchmark scene: channel (the wire pressed into a kerf full of F800 grains), sawing "
      "(the preset's process scene after the wire has closed the gap), box (grains poured "
      "into a box under gravity)");
  sub->add_option(
      "--preset", o->preset,
      "preset of the contact model and grains (sawing: the whole scene); default quick");
  sub->add_option("--set", o->sets,
                  "override one key of the preset, e.g. --set contact.dt_safety=0.2");
  CLI::Option* grains = sub->add_option("--grains", o->grains, "number of grains (channel, box)")
                            ->check(integerIn(1, 1000000));
  sub->add_option("--steps", o->steps, "timed DEM steps (per round)")
      ->check(integerIn(1, std::numeric_limits<int>::max()));
  sub->add_option("--repeat", o->repeat,
                  "timed rounds of --steps after one warm-up; steps/s is their median (default 1)")
      ->check(integerIn(1, 1000000));
  sub->add_option(
         "--warmup", o->warmup,
         "untimed DEM steps first (channel: the wire crosses the gap, default 20000; sawing: "
         "the wire slides over the packed grains after the approach, default 50000; box: pouring "
         "and settling, default 40000)")
      ->check(integerIn(0, std::numeric_limits<int>::max()));
  CLI::Option* threads =
      sub->add_option("--threads", o->threads, "OpenMP threads (default: all cores)")
          ->check(integerIn(0, kMaxThreads));
  sub->add_option("--thread-curve", o->threadCurve,
                  "thread counts, e.g. 1,2,4,8,16: the scene prepared once, each count timed "
                  "from the same state (its speedup over the first, and the same state_hash)")
      ->delimiter(',')
      ->check(integerIn(1, kMaxThreads))
      ->excludes(threads);
  CLI::Option* pressure =
      sub->add_option("--pressure", o->pressure_MPa, "lapping pressure of the channel scene [MPa]")
          ->check(numberIn(0.0, 10.0, true));  // as wire.pressure_MPa
  CLI::Option* gravity =
      sub->add_option("--gravity", o->gravity,
                      "gravity of the box scene [m/s^2] (scaled, see bench/README.md)")
          ->check(numberIn(0.0, 1e12, true));
  CLI::Option* boost =
      sub->add_option(
             "--approach-boost", o->approachBoost,
             "sawing: the lapping pressure is this many times the preset's while the wire closes "
             "the gap (untimed)")
          ->check(numberIn(1.0, 1e4, false));  // NaN too is refused (CLI::Range let it by)
  sub->add_flag("--json", o->json, "one machine-readable JSON line");
  sub->callback([o, code, grains, pressure, gravity, boost] {
    o->boostGiven = boost->count() > 0;
    o->grainsGiven = grains->count() > 0;
    o->pressureGiven = pressure->count() > 0;
    o->gravityGiven = gravity->count() > 0;
    *code = benchCommand(*o);
  });
}
}  // namespace
KERF_REGISTER_COMMAND(60, setupBench);
}  // namespace kerf::app
