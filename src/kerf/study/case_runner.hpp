#pragma once
// Running the cases of a sweep: every case (parameter point x seed) is one
// ordinary `kerf run` in DIR/cases/<id>/, run as a child process of this one, so a case's
// run is byte-for-byte what `kerf run` gives and a crash of one case cannot take the
// others down. At most `jobs` run at once; finished cases are skipped, interrupted ones
// resumed from their checkpoint.
#include <filesystem>
#include <string>
#include <vector>

#include "kerf/config/config_toml.hpp"
#include "kerf/study/aggregate.hpp"

namespace kerf::study {

struct CaseRunOptions {
  std::filesystem::path exe;  // the kerf executable the cases run (this one)
  int jobs = 1;               // cases at once
  int threads = 1;            // OpenMP threads of each case
  bool fixedThreads = false;  // true: always `threads`; false: at most, fewer while other
                              // programs keep cores busy (kerf run --max-threads)
  bool quiet = false;         // no progress lines (failures are still shown)
  bool live = false;          // a live status line when stdout is a terminal
  /// Other sweeps' directories (`--reuse`): a case not yet done here whose keys equal those
  /// of a finished case there (all but `name` and `deviations`) takes a copy of that run instead of
  /// running.
  std::vector<std::filesystem::path> reuse;
};

struct CaseRunResult {
  bool interrupted = false;  // SIGINT/SIGTERM: running cases were stopped, none started
  int failed = 0;            // cases that ended with an error
};

/// Runs `mine` (cases of `dir`'s study), printing a line a finished case. SIGINT and
/// SIGTERM are forwarded to the running cases, which keep their checkpoints.
CaseRunResult runCases(const std::vector<const SweepCase*>& mine, const std::filesystem::path& dir,
                       const CaseRunOptions& options);

/// Whether two configs describe the same run: every key equal but the top-level `name`
/// (a case's label, with the study's name and the case's index) and `deviations` (notes). A run is
/// a function of its keys (the seed among them), so two such cases give the same bytes from the
/// same kerf build.
bool sameRun(const Config& a, const Config& b);

/// Results in DIR must be this study's: a case run before under other keys (the study's
/// [set] edited since) would be skipped as done and aggregated as if it were this study's.
/// Returns the message that says so for the first such case, "" when there is none.
std::string foreignResults(const std::vector<SweepCase>& cases, const std::filesystem::path& dir);

}  // namespace kerf::study
