#pragma once
// The files of a run directory: config.toml, steps.csv, partitions.csv,
// events.csv, profile.csv, grains_start/end.csv, forces.csv, summary.json, vtk/ series,
// the checkpoint; and reading them back for `kerf report`.
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "kerf/output/table.hpp"
#include "kerf/saw/process.hpp"

namespace kerf::output {

inline constexpr const char* kCheckpointFile = "checkpoint.kerf";
/// The lock file of a run directory (openRunDirectory); it holds the last holder's pid.
inline constexpr const char* kLockFile = "kerf.lock";
/// The marker of a finished run: the end phase writes it last, after every other output
/// (VTK and figures included). A run directory holds a finished result only when it is
/// there; `kerf report` never writes it.
inline constexpr const char* kFinishedFile = "kerf.done";
/// The environment variable through which a parent hands a run directory's lock on to the
/// `kerf run` it starts there (a sweep's case): the number of the inherited descriptor.
inline constexpr const char* kLockFdVariable = "KERF_LOCK_FD";
/// Set by a sweep in its cases' environment (its pid): a case stops (SIGTERM, keeping its
/// checkpoint) when the sweep dies.
inline constexpr const char* kSweepPidVariable = "KERF_SWEEP_PID";

/// Another process holds a run directory's lock; the message names its pid.
struct RunDirectoryBusy : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// An exclusive lock on a run directory: flock(2) on DIR/kerf.lock, released when the
/// object goes (or the process ends, however it ends: a kill -9 leaves no stale lock). The
/// holder writes its pid into the file, so a refused process can name it. The file stays
/// (removing it would race with a process about to lock it). Made by openRunDirectory().
class RunDirectoryLock {
 public:
  RunDirectoryLock(int fd, std::filesystem::path dir) : fd_(fd), dir_(std::move(dir)) {}
  ~RunDirectoryLock();
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;
  /// The locked descriptor (to hand on to a child, ChildOutput::lockFd).
  int fd() const { return fd_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  int fd_ = -1;
  std::filesystem::path dir_;
};

/// The one way into a run directory (and a sweep directory): takes DIR/kerf.lock before
/// anything in DIR is read or written. The lock file is opened with O_NOFOLLOW (a symlink
/// there is refused, never followed and truncated) and must be a regular file. `wait`:
/// block until another holder lets go (a sweep directory's short sections); otherwise
/// another holder throws RunDirectoryBusy naming its pid. A lock handed on by the parent
/// (kLockFdVariable, a descriptor on this very file) is taken over without a gap.
/// Throws std::runtime_error naming the file and the system error otherwise.
std::unique_ptr<RunDirectoryLock> openRunDirectory(const std::filesystem::path& dir,
                                                   bool wait = false);

/// The step count a finished run's marker (kFinishedFile) holds, or -1 when `dir` has
/// none (or one that is not kerf's: a symlink, a directory, other text).
int finishedSteps(const std::filesystem::path& dir);
/// Writes the marker of a run finished after `steps` steps (atomically, last).
void writeFinished(const std::filesystem::path& dir, int steps);
/// Removes the marker (a resume that goes on writing): durable before anything changes.
void removeFinished(const std::filesystem::path& dir);

/// True when `dir` holds nothing but the files a fresh `kerf run` writes before its first
/// checkpoint (config.toml, the tables, grains_start.csv, the step-0 VTK files, temporary
/// files, its lock): a run that failed or was killed before it could be resumed, which
/// `kerf run --resume` starts again from step 0.
bool startedWithoutCheckpoint(const std::filesystem::path& dir);
/// Removes every entry of `dir` but its lock file (call it only holding the lock).
void clearRunDirectory(const std::filesystem::path& dir);

/// True when `dir` holds nothing but its lock file (or nothing at all).
bool runDirectoryEmpty(const std::filesystem::path& dir);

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
  /// Atomic checkpoint of the whole state after a step; `wallSeconds`: the run's wall time
  /// so far, over its start and every resume (summary.json's wall_time_s after a resume).
  void writeCheckpoint(saw::SawingProcess& process, double wallSeconds);
  /// End: grains_end.csv, forces.csv, the final VTK files and .pvd series, summary.json
  /// (each file atomic). The marker (writeFinished) comes after these and the figures.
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

/// What this process may allocate, in bytes: the smallest of the physical memory, its
/// cgroup's memory.max and RLIMIT_AS (whichever are known).
double memoryBudgetBytes();
/// Refuses (ConfigError naming `source` and the keys of its largest part) a run of
/// `config` whose rough memory estimate (grains, ingot elements, step records over
/// process.max_steps, force samples) exceeds memoryBudgetBytes(): better exit 2 now than
/// std::bad_alloc or the OOM killer hours into a run.
void checkRunMemory(const Config& config, std::string_view source);
/// The estimate per grain [bytes] (shape, state, contact histories).
inline constexpr double kBytesPerGrain = 10e3;
/// The address space `kerf grains` takes per grain [bytes]: the shape, its row of the table
/// and its polygons in the VTK text while each grows (measured: 36 MB too little for 2000
/// grains, 44 MB enough; 20 kB leaves room for the growth of the largest buffers).
inline constexpr double kBytesPerSampledGrain = 20e3;
/// The address space this process holds now [bytes] (VmSize; 0 where it cannot be read):
/// what RLIMIT_AS leaves for more is memoryBudgetBytes() less this.
double memoryInUseBytes();

/// Restores a process from `dir`/checkpoint.kerf; returns the step it holds. The process's
/// config must equal the checkpoint's, unless `branch`: then only the sections that shape
/// the saved state (domain, grains, ingot, slurry, and the wire's geometry) must agree,
/// and the contact, removal, process, output and other wire keys may differ (a
/// sensitivity check from one saved state, `kerf run --resume --branch`).
/// `wallSeconds` (if given) receives the run's wall time up to the checkpoint (0 for a
/// checkpoint written before kerf kept it). Throws CheckpointError, leaving the files alone,
/// for a checkpoint that does not load or holds an impossible state.
int loadRunCheckpoint(const std::filesystem::path& dir, saw::SawingProcess& process,
                      bool branch = false, double* wallSeconds = nullptr);

/// A run's table as far as whole lines go (a crash mid-row leaves a cut last line); throws
/// CsvError naming the file.
CsvReader wholeLines(const std::filesystem::path& file);

/// Checks a run directory's tables against `steps` steps: one steps.csv row per step 1..n,
/// one partitions.csv row per step and partition, the profile's vertices at steps 0..n,
/// events.csv's rows per step as steps.csv counts them, rows in step order, numbers finite
/// (a cut last line is ignored). `laterRows`: rows after step n are allowed (a resume cuts
/// them). Throws CsvError naming the file and what is wrong.
void checkRunTables(const std::filesystem::path& dir, const Config& config, int steps,
                    bool laterRows);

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

}  // namespace kerf::output
