// `kerf run`: one simulation from a config, with progress, outputs and restart.
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_checks.hpp"
#include "command.hpp"
#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/figures.hpp"
#include "kerf/output/run_files.hpp"
#include "run_common.hpp"

namespace kerf::app {
namespace fs = std::filesystem;
namespace {

void setupRun(CLI::App& root, int* code) {
  auto opts = std::make_shared<RunOptions>();
  CLI::App* sub = root.add_subcommand(
      "run",
      "Run one sawing simulation until the kerf is stationary (default: the 'quick' preset)");
  sub->add_option("config", opts->config,
                  "TOML config file, applied on top of its base preset (a `base = \"NAME\"` "
                  "line in it, or --preset, default quick)");
  sub->add_option("--preset", opts->preset, "start from a preset (see `kerf presets`)");
  sub->add_option("--set", opts->sets,
                  "override one key, e.g. --set wire.pressure_MPa=0.3 (repeatable)");
  CLI::Option* out =
      sub->add_option("--out", opts->out, "output directory (default out/<config name>-<time>)");
  sub->add_option("--threads", opts->threads,
                  "OpenMP threads, fixed (default: up to the cores this run may use, fewer "
                  "while other programs keep some of them busy)")
      ->check(integerIn(0, kMaxThreads));
  sub->add_option("--max-threads", opts->maxThreads,
                  "at most this many threads, fewer while other programs keep cores busy "
                  "(default: the cores this run may use)")
      ->check(integerIn(1, kMaxThreads))
      ->excludes("--threads");
  sub->add_flag("--resume", opts->resume, "continue the run in --out from its last checkpoint");
  sub->add_flag("--branch", opts->branch,
                "with --resume: continue under changed contact, integrator, removal, process or "
                "output keys, "
                "ingot.update or the wire's speed, pressure, damping, inertia_length_mm or "
                "ingot_removal (--set), "
                "e.g. a stiffness check from one saved state; copy DIR first");
  sub->add_flag("--quiet", opts->quiet, "no progress output");
  sub->callback([opts, code, out] {
    opts->outGiven = out->count() > 0;
    *code = runSimulation(*opts);
  });
}
}  // namespace
KERF_REGISTER_COMMAND(20, setupRun);
}  // namespace kerf::app
