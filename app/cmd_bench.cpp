// `kerf bench`'s command line: its options, the checks of which options a scene takes, and
// the call into the bench (the scenes, their timing and report: src/kerf/bench/).
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cli_checks.hpp"
#include "command.hpp"
#include "kerf/bench/options.hpp"
#include "kerf/bench/run.hpp"
#include "kerf/bench/scenes.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/resume_checks.hpp"
#include "kerf/output/run_files.hpp"
#include "run_common.hpp"

namespace kerf::app {
namespace {

// The bench's options, the preset and its overrides, and which options the user gave (a
// scene refuses those that do not apply to it).
struct BenchCommandLine {
  bench::Options bench;
  std::string preset;             // "" the embedded default (quick)
  std::vector<std::string> sets;  // --set KEY=VALUE on top of the preset
  bool grainsGiven = false, pressureGiven = false, gravityGiven = false, boostGiven = false;
};

// The options a scene does not take are refused (exit 2), naming the option.
void checkBenchOptions(const BenchCommandLine& cl) {
  const bench::Options& o = cl.bench;
  if (std::find(bench::kScenes.begin(), bench::kScenes.end(), o.scene) == bench::kScenes.end())
    throw BadInput("--scene '" + o.scene + "': unknown scene; allowed: " +
                   fmt::format("{}", fmt::join(bench::kScenes, ", ")));
  if (!cl.preset.empty() && !config::isPreset(cl.preset)) {
    std::string names;
    for (const auto& p : config::presets()) names += (names.empty() ? "" : ", ") + p.name;
    throw BadInput("--preset '" + cl.preset + "': unknown preset; allowed: " + names);
  }
  if (o.scene == "sawing" && cl.grainsGiven)
    throw BadInput(
        "--grains applies to --scene channel and box; the sawing scene takes its grains "
        "from --preset (or --set grains.count=N)");
  if (o.scene != "channel" && cl.pressureGiven)
    throw BadInput(
        "--pressure applies to --scene channel only; the sawing scene uses the preset's "
        "(--set wire.pressure_MPa=P)");
  if (o.scene != "box" && cl.gravityGiven) throw BadInput("--gravity applies to --scene box only");
  if (o.scene != "sawing" && cl.boostGiven)
    throw BadInput("--approach-boost applies to --scene sawing only");
  if (!o.from.empty()) {
    if (o.scene != "sawing") throw BadInput("--from applies to --scene sawing only");
    if (!cl.preset.empty())
      throw BadInput("--from takes the run's own config; --preset does not apply (--set does)");
    if (cl.boostGiven)
      throw BadInput("--from starts from the run's state; there is no approach to boost");
  }
}

// --from DIR: the config the run's checkpoint was written with, and --set on top, as a
// `kerf run --resume --branch` builds it.
Config configOfRun(const BenchCommandLine& cl) {
  try {
    return output::checkpointConfig(output::checkpointConfigToml(cl.bench.from),
                                    cl.bench.from + "/" + output::kCheckpointFile, cl.sets);
  } catch (const config::ConfigError& e) {
    throw BadInput("--from: " + std::string(e.what()));
  } catch (const output::CheckpointError& e) {
    throw BadInput("--from: " + std::string(e.what()));
  }
}

// The scene's memory, estimated as a run's (output::checkRunMemory), before the set-up: exit 2
// naming --grains (or the preset's keys for the sawing scene) rather than std::bad_alloc
// after minutes of set-up.
void checkBenchMemory(const bench::Options& o, const Config& c) {
  const bool byGrains = o.scene != "sawing";
  try {
    output::checkRunMemory(byGrains ? bench::channelConfig(o, c) : c,
                           "kerf bench --scene " + o.scene);
  } catch (const config::ConfigError& e) {
    if (!byGrains) throw BadInput(e.what());
    throw BadInput(fmt::format(
        "--grains {}: the {} scene needs about {:.3g} GB of memory for its grains, more than the "
        "{:.3g} GB this machine allows (physical memory, cgroup and ulimit); lower --grains",
        o.grains, o.scene, o.grains * output::kBytesPerGrain / 1e9,
        output::memoryBudgetBytes() / 1e9));
  }
}

int benchCommand(const BenchCommandLine& cl) {
  checkBenchOptions(cl);
  const Config c = cl.bench.from.empty() ? resolveConfig("", cl.preset, cl.sets) : configOfRun(cl);
  checkBenchMemory(cl.bench, c);
  try {
    return bench::run(cl.bench, c);
  } catch (const output::CheckpointError& e) {
    throw BadInput("--from: " + std::string(e.what()));  // a state that does not fit or load
  }
}

void setupBench(CLI::App& root, int* code) {
  auto o = std::make_shared<BenchCommandLine>();
  CLI::App* sub =
      root.add_subcommand("bench", "Measure the DEM engine's speed on a benchmark scene");
  sub->add_option(
      "--scene", o->bench.scene,
      "benchmark scene: channel (the wire pressed into a kerf full of F800 grains), sawing "
      "(the preset's process scene after the wire has closed the gap), box (grains poured "
      "into a box under gravity)");
  sub->add_option(
      "--preset", o->preset,
      "preset of the contact model and grains (sawing: the whole scene); default quick");
  sub->add_option("--set", o->sets,
                  "override one key of the preset, e.g. --set contact.dt_safety=0.2");
  CLI::Option* grains =
      sub->add_option("--grains", o->bench.grains, "number of grains (channel, box)")
          ->check(integerIn(1, 1000000));
  sub->add_option("--steps", o->bench.steps, "timed DEM steps (per round)")
      ->check(integerIn(1, std::numeric_limits<int>::max()));
  sub->add_option("--repeat", o->bench.repeat,
                  "timed rounds of --steps after one warm-up; steps/s is their median (default 1)")
      ->check(integerIn(1, 1000000));
  sub->add_option(
         "--warmup", o->bench.warmup,
         "untimed DEM steps first (channel: the wire crosses the gap, default 20000; sawing: "
         "the wire slides over the packed grains after the approach, default 50000, or 0 with "
         "--from; box: pouring and settling, default 40000)")
      ->check(integerIn(0, std::numeric_limits<int>::max()));
  CLI::Option* threads =
      sub->add_option("--threads", o->bench.threads, "OpenMP threads (default: all cores)")
          ->check(integerIn(0, kMaxThreads));
  sub->add_option("--thread-curve", o->bench.threadCurve,
                  "thread counts, e.g. 1,2,4,8,16: the scene prepared once, each count timed "
                  "from the same state (its speedup over the first, and the same state_hash)")
      ->delimiter(',')
      ->check(integerIn(1, kMaxThreads))
      ->excludes(threads);
  CLI::Option* pressure = sub->add_option("--pressure", o->bench.pressure_MPa,
                                          "lapping pressure of the channel scene [MPa]")
                              ->check(numberIn(0.0, 10.0, true));  // as wire.pressure_MPa
  CLI::Option* gravity =
      sub->add_option("--gravity", o->bench.gravity,
                      "gravity of the box scene [m/s^2] (scaled, see bench/README.md)")
          ->check(numberIn(0.0, 1e12, true));
  CLI::Option* boost =
      sub->add_option(
             "--approach-boost", o->bench.approachBoost,
             "sawing: the lapping pressure is this many times the preset's while the wire closes "
             "the gap (untimed)")
          ->check(numberIn(1.0, 1e4, false));  // NaN too is refused (CLI::Range let it by)
  sub->add_option("--from", o->bench.from,
                  "sawing: time the state of a `kerf run` directory's last checkpoint, as its "
                  "next process step starts (the real process's contacts; its own config, "
                  "--set on top as for --resume --branch), instead of the approach; warm-up "
                  "default 0")
      ->check(CLI::ExistingDirectory);
  sub->add_flag("--json", o->bench.json, "one machine-readable JSON line");
  sub->callback([o, code, grains, pressure, gravity, boost] {
    o->grainsGiven = grains->count() > 0;
    o->pressureGiven = pressure->count() > 0;
    o->gravityGiven = gravity->count() > 0;
    o->boostGiven = boost->count() > 0;
    *code = benchCommand(*o);
  });
}
}  // namespace
KERF_REGISTER_COMMAND(60, setupBench);
}  // namespace kerf::app
