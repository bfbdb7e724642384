#pragma once
// Config resolution shared by the commands: preset (default 'quick') -> file -> --set.
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "kerf/output/run_files.hpp"
#include "kerf/saw/config.hpp"

namespace kerf::app {

struct RunOptions {
  std::string config;             // TOML file ("" none)
  std::string preset;             // preset name ("" none)
  std::vector<std::string> sets;  // "key=value" overrides
  std::string out;                // output directory ("" default out/<name>-<time>)
  bool outGiven = false;          // --out on the command line (an empty one is refused)
  int threads = 0;                // fixed OpenMP threads; 0: follow the free cores
  int maxThreads = 0;             // following the free cores, at most this many; 0: all usable
  bool resume = false;
  bool branch = false;  // with resume: --set may change model keys (loadRunCheckpoint)
  bool quiet = false;
  bool figures = true;
  /// Called after each process step is written and checkpointed (the Python module's
  /// progress); what it throws ends the run there, its checkpoint kept.
  std::function<void(const saw::SawingProcess&, const saw::StepRecord&)> onStep;
};

/// One `kerf run`: resolve the config, simulate until stationary (or max_steps), write
/// every output. Returns the exit code (0 done, 1 failed, 130 interrupted); throws
/// BadInput for bad input. Ctrl-C / SIGTERM stop it after saving a checkpoint; the signal
/// handlers it installs are removed when it returns. `outDir`, when given, receives the run
/// directory once it is known.
int runSimulation(const RunOptions& options, std::filesystem::path* outDir = nullptr);

/// The validated config of `kerf run [CONFIG] [--preset P] [--set K=V]...` (config::resolveConfig:
/// the file on top of its `base` preset, --preset, or the embedded default 'quick'); `from`
/// receives what it was built from. Throws BadInput naming the key, the value and what is
/// allowed.
Config resolveConfig(const std::string& configFile, const std::string& preset,
                     const std::vector<std::string>& sets, std::string* from = nullptr);

/// Locks a run directory (output::RunDirectoryLock) for as long as the result lives; another
/// process holding it is bad input (BadInput naming `option`, the directory and its pid).
std::unique_ptr<output::RunDirectoryLock> lockRunDirectory(const std::filesystem::path& dir,
                                                           std::string_view option = "--out");

}  // namespace kerf::app
