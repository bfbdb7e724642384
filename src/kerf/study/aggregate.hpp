#pragma once
// A sweep's results: each case's summary.json read back, sweep.csv (one row a
// case) and sweep_mean.csv (one row a parameter point: mean and sample standard deviation
// over its seeds), and the figures drawn from them.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "kerf/config/study_file.hpp"

namespace kerf::study {

/// One case of the study; `error` is set when the case cannot even be built (an invalid
/// value in its [[case]]): it is then reported as failed without being run.
struct SweepCase {
  config::StudyCase study;
  std::string error;
};

/// Every case of the study; a case whose config is invalid comes back with `error` set
/// (config::expandAll), so it costs only its own runs and is reported as failed.
std::vector<SweepCase> expandTolerant(const config::Study& study);

/// DIR/cases/<id>: the case's run directory.
std::filesystem::path caseDir(const std::filesystem::path& dir, const config::StudyCase& c);

/// The results in sweep.csv, in this order: summaryFields() plus `converged` (a flag, 0/1).
std::vector<std::string> resultFields();

/// A case's summary.json as numbers (NaN for a field it lacks); `ok` when it reads back
/// as a run's summary (an object with its step count).
struct Summary {
  bool ok = false;
  std::map<std::string, double> values;
};
Summary readSummary(const std::filesystem::path& runDir);

/// A case is done when its run is finished (its marker, output::kFinishedFile, which the end
/// phase writes last) and its summary.json reads back: any other is run again (resumed
/// from its checkpoint, which redoes only what is missing), never counted done.
bool caseDone(const std::filesystem::path& dir, const SweepCase& c);

/// Writes DIR/sweep.csv and DIR/sweep_mean.csv from the finished cases; returns how many
/// are done.
int aggregate(const config::Study& study, const std::vector<SweepCase>& cases,
              const std::filesystem::path& dir);

/// Writes DIR/figures/kerf_sweep_figures.py (kept: users may adjust and re-run it) and runs
/// it on sweep_mean.csv. Throws std::runtime_error with the end of Python's error output.
void makeSweepFigures(const config::Study& study, const std::filesystem::path& dir);

/// The last `n` lines of `text` (trailing line ends dropped): the end of a log.
std::string lastLines(const std::string& text, int n);

}  // namespace kerf::study
