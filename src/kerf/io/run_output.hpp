#pragma once
// The files of a run directory (issue 5): config.toml, steps.csv, partitions.csv,
// events.csv, profile.csv, grains_start/end.csv, forces.csv, summary.json, vtk/ series,
// the checkpoint; and reading them back for `kerf report`.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kerf/io/table.hpp"
#include "kerf/saw/process.hpp"

namespace kerf::io {

inline constexpr const char* kCheckpointFile = "checkpoint.kerf";

/// Writes a run's files as the run goes. Rows are appended per process step; on resume
/// the files are cut back to the checkpoint's step first.
class RunOutput {
 public:
  /// `resumeStep` < 0: a fresh run (files created); otherwise the step of the checkpoint.
  RunOutput(std::filesystem::path dir, const Config& config, int resumeStep);
  /// Start of a fresh run: config.toml, grains_start.csv, profile step 0, VTK at step 0.
  void writeStart(const saw::SawingProcess& process);
  /// After each process step: rows of steps/partitions/events/profile; VTK when due.
  void writeStep(const saw::SawingProcess& process);
  /// Atomic checkpoint of the whole state after a step.
  void writeCheckpoint(saw::SawingProcess& process);
  /// End: summary.json, grains_end.csv, forces.csv, final VTK.
  void writeEnd(const saw::SawingProcess& process, const saw::Results& results, double wallSeconds);
  const std::filesystem::path& dir() const { return dir_; }

 private:
  void writeVtk(const saw::SawingProcess& process, int step);
  void writePvds() const;

  std::filesystem::path dir_;
  Config config_;
  std::unique_ptr<CsvWriter> steps_, partitions_, events_, profile_;
  std::vector<std::pair<double, std::string>> vtkGrains_, vtkWire_, vtkIngot_;
  int lastVtkStep_ = -1;
};

/// Restores a process from `dir`/checkpoint.kerf; returns the step it holds. The process's
/// config must equal the checkpoint's, unless `branch`: then only the sections that shape
/// the saved state (domain, grains, ingot, slurry, and the wire's geometry) must agree,
/// and the contact, removal, process, output and other wire keys may differ (a
/// sensitivity check from one saved state, `kerf run --resume --branch`).
int loadRunCheckpoint(const std::filesystem::path& dir, saw::SawingProcess& process,
                      bool branch = false);

/// summary.json of a run (wall time given separately so `kerf report` can keep it).
nlohmann::json summaryJson(const Config& config, const saw::Results& results,
                           const std::vector<saw::StepRecord>& steps, double wallSeconds,
                           const saw::SetupInfo* setup, const Vec3& wireCentreEnd);

/// `kerf report`: recompute the post-processing of a run directory from its files.
struct ReportedRun {
  Config config;
  saw::Results results;
  nlohmann::json summary;
};
ReportedRun reportRun(const std::filesystem::path& dir);

/// Column lists (units in the names), shared by writer, reader and figures.
const std::vector<std::string>& stepsColumns();
const std::vector<std::string>& partitionsColumns();
const std::vector<std::string>& eventsColumns();
const std::vector<std::string>& profileColumns();
const std::vector<std::string>& grainsColumns();
const std::vector<std::string>& forcesColumns();

}  // namespace kerf::io
