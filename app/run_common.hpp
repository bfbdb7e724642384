#pragma once
// Config resolution shared by the commands: preset (default 'quick') -> file -> --set.
#include <string>
#include <vector>

#include "kerf/saw/config.hpp"

namespace kerf::app {

struct RunOptions {
  std::string config;               // TOML file ("" none)
  std::string preset;               // preset name ("" none)
  std::vector<std::string> sets;    // "key=value" overrides
  std::string out;                  // output directory ("" default out/<name>-<time>)
  int threads = 0;                  // 0: OpenMP default
  bool resume = false;
  bool branch = false;  // with resume: --set may change model keys (loadRunCheckpoint)
  bool quiet = false;
  bool figures = true;
};

/// One `kerf run`: resolve the config, simulate until stationary (or max_steps), write
/// every output. Returns the exit code (0 done, 1 failed, 130 interrupted); throws
/// BadInput for bad input. Ctrl-C / SIGTERM stop it after saving a checkpoint.
int runSimulation(const RunOptions& options);

/// The validated config of `kerf run [CONFIG] [--preset P] [--set K=V]...`. Without a file
/// and a preset, the embedded default (preset 'quick'). Throws BadInput naming the key,
/// the value and what is allowed.
Config resolveConfig(const std::string& configFile, const std::string& preset,
                     const std::vector<std::string>& sets);

}  // namespace kerf::app
