#include "run_common.hpp"

#include <fmt/format.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "command.hpp"
#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/figures.hpp"
#include "kerf/output/resume_checks.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/platform/child_process.hpp"
#include "kerf/platform/core_share.hpp"
#include "kerf/platform/output_dir.hpp"
#include "kerf/platform/team_size.hpp"

namespace kerf::app {

Config resolveConfig(const std::string& configFile, const std::string& preset,
                     const std::vector<std::string>& sets, std::string* from) {
  try {
    return config::resolveConfig(config::ConfigRequest{preset, configFile, sets}, from);
  } catch (const config::ConfigError& e) {
    throw BadInput(e.what());
  }
}

namespace fs = std::filesystem;
namespace {
std::atomic<bool> gInterrupted{false};
extern "C" void onSignal(int) {
  gInterrupted.store(true);
}

std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

std::string formatDuration(double s) {
  if (!(s >= 0.0) || s > 1e7) return "?";
  const int t = static_cast<int>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02d}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02d}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

/// True when `dir` holds the finished end of a run of `steps` steps: its marker (written
/// last by the end phase) and the end phase's files. Then a --resume has nothing to redo;
/// otherwise (no marker, or a file of the end phase deleted since) the end phase is redone.
bool endPhaseDone(const fs::path& dir, int steps) {
  std::error_code ec;
  if (output::finishedSteps(dir) != steps) return false;
  for (const char* f : {"grains_end.csv", "forces.csv"})
    if (!fs::is_regular_file(dir / f, ec)) return false;
  try {  // the summary too, whole (a full disk may have cut it since)
    const auto j = nlohmann::json::parse(platform::readFile(dir / "summary.json"));
    return j.is_object() && j.value("steps", -1) == steps;
  } catch (const std::exception&) {
    return false;
  }
}

std::string notEmptyMessage(const fs::path& dir) {
  return fmt::format(
      "--out '{}' exists and is not empty; it is left untouched (use --resume to continue that "
      "run, or choose another directory)",
      dir.string());
}

/// `name` as one safe component of the default output path out/<name>-<time>: letters,
/// digits, '-', '_' and '.' kept, anything else (a '/', "..") made '_', no leading dot, at
/// most 100 characters (`name = "../../x"` must not write outside out/).
std::string safeName(const std::string& name) {
  std::string s;
  for (const char ch : name) {
    const bool keep = std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '-' || ch == '_' ||
                      (ch == '.' && !s.empty());
    s += keep ? ch : '_';
  }
  if (s.size() > 100) s.resize(100);
  return s.empty() ? std::string("run") : s;
}

/// The output directory of a fresh run, checked before anything is written: an existing
/// directory must be empty, and it (or where it is to be created) must take files.
fs::path freshOutputDir(const RunOptions& o, const Config& config) {
  if (o.outGiven && o.out.empty())
    throw BadInput("--out '': the directory name is empty; nothing was written");
  const fs::path dir = o.out.empty() ? fs::path("out") / (safeName(config.name) + "-" + timestamp())
                                     : fs::path(o.out);
  std::error_code ec;
  if (fs::is_directory(dir, ec) && !output::runDirectoryEmpty(dir)) {
    // A run going on in it: say whose (its lock); otherwise leave the directory untouched.
    if (fs::exists(dir / output::kLockFile, ec)) lockRunDirectory(dir);
    throw BadInput(notEmptyMessage(dir));
  }
  if (const std::string problem = platform::outputDirectoryProblem(dir); !problem.empty()) {
    std::string shown = dir.string();  // a 4000-character path is not read: its ends are
    if (shown.size() > 160) shown = shown.substr(0, 80) + "..." + shown.substr(shown.size() - 60);
    throw BadInput(fmt::format("--out '{}': {}; nothing was written", shown, problem));
  }
  return dir;
}

/// The config of `kerf run --resume --out DIR`: the one named again (CONFIG, --preset), else
/// DIR/config.toml, else the checkpoint's own (config.toml deleted), each with --set. A plain
/// resume must match the checkpoint; the keys that differ are named.
Config resumeConfig(const RunOptions& o, const fs::path& dir, std::string* from, bool* restart) {
  const fs::path file = dir / output::kCheckpointFile;
  std::error_code ec;
  if (!fs::exists(file, ec) && output::startedWithoutCheckpoint(dir)) {
    // Stopped before its first checkpoint: nothing of it can be kept, and a run is a
    // function of its config, so it starts again from step 0 under the same config.
    if (o.branch)
      throw BadInput(fmt::format(
          "--resume --branch: '{}' stopped before its first checkpoint; there is no saved state "
          "to branch from",
          dir.string()));
    *restart = true;
    if (!o.config.empty() || !o.preset.empty())
      return resolveConfig(o.config, o.preset, o.sets, from);
    if (fs::is_regular_file(dir / "config.toml", ec)) {
      *from = "its config.toml (it stopped before its first checkpoint: started again)";
      return resolveConfig((dir / "config.toml").string(), "", o.sets);
    }
    throw BadInput(fmt::format(
        "--resume: '{}' holds a run that stopped before its first checkpoint and before it wrote "
        "config.toml; name its config again (kerf run CONFIG --resume --out DIR) to start it "
        "again",
        dir.string()));
  }
  if (!fs::exists(file, ec))
    throw BadInput(
        fmt::format("--resume: no checkpoint {} in '{}'", output::kCheckpointFile, dir.string()));
  if (!fs::is_regular_file(file, ec))
    throw BadInput(
        fmt::format("--resume: '{}' is not a checkpoint file (a directory?)", file.string()));
  std::string saved;
  try {
    saved = output::checkpointConfigToml(dir);
  } catch (const output::CheckpointError& e) {
    throw BadInput(fmt::format("--resume: {}; the run's files are left as they are", e.what()));
  }
  Config config;
  if (!o.config.empty() || !o.preset.empty()) {
    config = resolveConfig(o.config, o.preset, o.sets, from);
  } else if (fs::exists(dir / "config.toml", ec)) {
    config = resolveConfig((dir / "config.toml").string(), "", o.sets);
  } else {
    try {
      config = output::checkpointConfig(saved, file.string(), o.sets);
    } catch (const config::ConfigError& e) {
      throw BadInput(e.what());
    }
    *from = "its checkpoint (config.toml is missing)";
  }
  if (o.branch) return config;
  std::vector<std::string> diffs;
  try {
    diffs = output::differencesFromCheckpoint(config, saved);
  } catch (const output::CheckpointError& e) {
    throw BadInput(fmt::format("--resume: {}; the run's files are left as they are", e.what()));
  }
  if (!diffs.empty()) {
    std::string list;
    for (const auto& d : diffs) list += (list.empty() ? "" : "; ") + d;
    throw BadInput(fmt::format(
        "--resume: the checkpoint in '{}' was written with another configuration: {}. Resume "
        "with the run's own config (no CONFIG, --preset or changing --set), continue under "
        "changed keys with --branch, or start a new output directory",
        dir.string(), list));
  }
  return config;
}
/// Builds the run's process before anything is written: a set-up that cannot be built is
/// bad input, with no outputs.
void buildProcess(std::optional<saw::SawingProcess>& built, const Config& config, int threads) {
  platform::setTeamSize(threads);  // --threads or --max-threads
  try {
    built.emplace(config);
  } catch (const saw::SetupError& e) {
    throw BadInput(e.what());
  } catch (const std::runtime_error& e) {
    // The set-up failed on what the config asks for (nothing was run): bad input, with the
    // keys that decide whether the grains fit (the config fuzz test found
    // grains.zone_behind_wire_um = 1 refused as "failed", exit 1, naming other keys).
    const std::string what = e.what();
    if (what.find("could not place") == std::string::npos) throw;
    throw BadInput(what +
                   "; the grains are set by grains.count and grains.debris_volume_fraction, "
                   "their room by ingot.initial_gap_um, domain.length_mm and "
                   "grains.zone_behind_wire_um");
  }
}

/// Restores `dir`'s checkpoint into `process`; one that does not load, or does not fit the
/// config, is bad input: nothing was run and the run's files are left as they are (exit
/// code 2, like any bad input).
int restoreCheckpoint(const fs::path& dir, saw::SawingProcess& process, bool branch,
                      double* wallSeconds) {
  try {
    return output::loadRunCheckpoint(dir, process, branch, wallSeconds);
  } catch (const output::CheckpointError& e) {
    throw BadInput(e.what());
  }
}

}  // namespace

std::unique_ptr<output::RunDirectoryLock> lockRunDirectory(const fs::path& dir,
                                                           std::string_view option) {
  try {
    return output::openRunDirectory(dir);
  } catch (const output::RunDirectoryBusy& e) {
    throw BadInput(fmt::format("{}: {}", option, e.what()));
  } catch (const std::runtime_error& e) {
    throw BadInput(fmt::format("{} '{}': {}", option, dir.string(), e.what()));
  }
}

namespace {

using Clock = std::chrono::steady_clock;

/// What a run holds from its set-up to its end.
struct RunSession {
  fs::path outDir;
  Config config;
  std::string from;  // what the config was built from ("": a resume's own config.toml)
  std::optional<saw::SawingProcess> built;
  std::unique_ptr<output::RunDirectoryLock> lock;  // held from the first look into outDir
  bool restart = false;  // a --resume of a run that stopped before its first checkpoint
  int resumeStep = -1;
  double priorWall = 0.0;  // wall time of the run's earlier starts (a resumed run)
  Clock::time_point wall0 = Clock::now();
  double wallSoFar() const {
    return priorWall + std::chrono::duration<double>(Clock::now() - wall0).count();
  }
};

/// The config and the output directory of a new run or a resume, checked before anything
/// is written (the memory estimate included).
void resolveRun(const RunOptions& o, RunSession& s) {
  if (o.branch && !o.resume) throw BadInput("--branch needs --resume (and --out DIR)");
  if (o.resume) {
    if (o.out.empty()) throw BadInput("--resume needs --out DIR: the run directory to continue");
    s.outDir = o.out;
    std::error_code ec;
    if (!fs::is_directory(s.outDir, ec))
      throw BadInput(fmt::format("--resume: '{}' is not a run directory", s.outDir.string()));
    // Locked before anything in it is read: nobody else writes it while it is resumed.
    s.lock = lockRunDirectory(s.outDir);
    s.config = resumeConfig(o, s.outDir, &s.from, &s.restart);
  } else {
    s.config = resolveConfig(o.config, o.preset, o.sets, &s.from);
    s.outDir = freshOutputDir(o, s.config);
  }
  try {
    output::checkRunMemory(s.config, "kerf run");
  } catch (const config::ConfigError& e) {
    throw BadInput(e.what());
  }
}

/// Resuming a finished run (twice, or after a kill while its figures were drawn): its files
/// are complete; rewriting them would only lose the wall time. Figures only if one is
/// missing (they are drawn from the files). True when that was the case.
bool leaveFinishedRun(const RunOptions& o, RunSession& s) {
  if (!o.resume || o.branch || !s.built->finished() || !endPhaseDone(s.outDir, s.resumeStep))
    return false;
  bool figuresThere = true;
  for (const auto name : output::kFigureFiles)
    figuresThere = figuresThere && fs::exists(s.outDir / "figures" / name);
  if (o.figures && !figuresThere) {
    try {
      output::makeFigures(s.outDir);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "kerf run: warning: figures not drawn: %s\n", e.what());
    }
  }
  if (!o.quiet)
    std::fprintf(stderr,
                 "kerf run: the run in %s is already finished (step %d, summary.json written); "
                 "nothing to resume, its files are left as they are\n",
                 s.outDir.string().c_str(), s.resumeStep);
  return true;
}

void printStart(const RunOptions& o, const RunSession& s) {
  if (o.quiet) return;
  const auto& setup = s.built->setup();
  std::fprintf(
      stderr,
      "kerf run: %s -> %s (%s)\n  %d SiC + %d debris grains, initial volume fraction "
      "%.2f %%, dt = %.3g s, %d DEM steps per process step, up to %d process steps%s\n",
      s.config.name.c_str(), s.outDir.string().c_str(),
      (s.from.empty() ? std::string("its config.toml") : "from " + s.from).c_str(), setup.sicGrains,
      setup.debrisGrains, 100.0 * setup.initialVolumeFraction, setup.timeStep,
      setup.demStepsPerPeriod, s.config.process.max_steps,
      o.resume && !s.restart ? fmt::format(" (resumed at step {})", s.resumeStep).c_str() : "");
}

/// The thread count: fixed (--threads N), or up to the cores this run may use, following
/// the ones other programs leave free.
void printThreads(const RunOptions& o, const platform::CoreShare* share) {
  if (o.quiet) return;
  if (share == nullptr || !share->measuring())
    std::fprintf(stderr, "  %d thread%s%s\n", platform::teamSize(),
                 platform::teamSize() == 1 ? "" : "s",
                 share == nullptr ? " (--threads)" : " (the free cores cannot be read here)");
  else
    std::fprintf(stderr,
                 "  up to %d threads, fewer while other programs keep cores busy (--threads N "
                 "fixes the count)\n",
                 share->maxThreads());
}

void printLine(bool tty, const std::string& line) {
  if (tty)
    std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
  else
    std::fprintf(stderr, "%s\n", line.c_str());
}

/// When the step now running began and when progress was last printed.
struct StepClock {
  Clock::time_point stepStart = Clock::now(), lastProgress = stepStart;
};

/// The team of the next DEM steps (`kerf run` without --threads): as many threads as the
/// cores other programs leave free (platform::CoreShare). Applied between DEM steps; the result
/// does not depend on it.
void followCoreShare(platform::CoreShare& share) {
  const int n = share.poll();
  if (n != platform::teamSize()) platform::setTeamSize(n);
}

/// Inside a process step, every kDemEvery DEM steps: the team follows the free cores
/// (`share`, when the thread count is not fixed) and, unless quiet, progress is printed
/// (a paper-scale step takes minutes or more) at most every few seconds on a terminal (a
/// line that the step's own line then overwrites), less often into a log, with the time
/// left in the step from the rate so far.
void watchDem(saw::SawingProcess& process, const Config& config, bool tty, bool quiet,
              platform::CoreShare* share, StepClock& clock) {
  constexpr int kDemEvery = 1000;
  if (quiet && share == nullptr) return;
  const double interval = tty ? 3.0 : 60.0;  // [s] of wall time
  process.setDemObserver(
      [&process, &config, &clock, tty, quiet, share, interval](int done, int total) {
        if (share != nullptr) followCoreShare(*share);
        if (quiet) return;
        const Clock::time_point now = Clock::now();
        if (std::chrono::duration<double>(now - clock.lastProgress).count() < interval) return;
        clock.lastProgress = now;
        const double elapsed = std::chrono::duration<double>(now - clock.stepStart).count();
        printLine(
            tty,
            fmt::format("step {:4d}/{}  DEM {}/{} ({:.1f} %)  {:6.0f} DEM steps/s  step left ~ {}",
                        process.stepsDone() + 1, config.process.max_steps, done, total,
                        100.0 * done / total, done / std::max(elapsed, 1e-9),
                        formatDuration(elapsed * (total - done) / done)));
      },
      kDemEvery);
}

/// The process steps to the end, each written and checkpointed: kOk, or how it stopped.
int runSteps(const RunOptions& o, RunSession& s, output::RunOutput& output, bool tty,
             StepClock& clock) {
  saw::SawingProcess& process = *s.built;
  const auto& setup = process.setup();
  double stepWallSum = 0.0;
  int stepsThisSession = 0;
  try {
    while (!process.finished()) {
      clock.stepStart = clock.lastProgress = Clock::now();
      const saw::StepRecord& r = process.runStep();
      output.writeStep(process);
      output.writeCheckpoint(process, s.wallSoFar());
      if (o.onStep) o.onStep(process, r);
      stepWallSum += r.wallSeconds;
      ++stepsThisSession;
      if (o.quiet) continue;
      const saw::Results so = process.results();
      const double perStep = stepWallSum / stepsThisSession;
      const double left = perStep * (s.config.process.max_steps - r.step);
      const double demRate = setup.demStepsPerPeriod / std::max(r.wallSeconds, 1e-9);
      printLine(tty, fmt::format("step {:4d}/{}  kerf {:7.2f} um  crack {:7.2f} um  rate {:8.3f} "
                                 "um/s  {:6.0f} DEM steps/s  threads {}  grains {:5d}  left <= {}",
                                 r.step, s.config.process.max_steps, r.kerfWidth * 1e6,
                                 r.crackWidth * 1e6, so.sawingRate * 1e6, demRate,
                                 platform::teamSize(), r.grainsInZone, formatDuration(left)));
    }
  } catch (const saw::Interrupted&) {
    if (tty && !o.quiet) std::fprintf(stderr, "\n");
    std::fprintf(stderr,
                 "kerf run: interrupted; the checkpoint of step %d is saved in %s. Continue with:\n"
                 "  kerf run --resume --out %s\n",
                 process.stepsDone(), s.outDir.string().c_str(), s.outDir.string().c_str());
    return kInterrupted;
  } catch (const dem::SimulationError& e) {
    if (tty && !o.quiet) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "kerf run: failed: %s\n", e.what());
    return kFailed;
  }
  if (tty && !o.quiet) std::fprintf(stderr, "\n");
  return kOk;
}

/// The end phase: summary, final tables, figures, and the closing line.
void finishRun(const RunOptions& o, RunSession& s, output::RunOutput& output) {
  const saw::Results results = s.built->results();
  output.writeEnd(*s.built, results, s.wallSoFar());
  try {
    if (o.figures) output::makeFigures(s.outDir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kerf run: warning: figures not drawn: %s\n", e.what());
  }
  // Last: only now does the directory hold a finished result (a sweep counts it done).
  output::writeFinished(s.outDir, s.built->stepsDone());
  if (o.quiet) return;
  std::fprintf(
      stderr,
      "kerf run: %s after %d steps (%s): sawing rate %.4g um/s (rate/wire speed %.4g), feed "
      "rate %.4g um/s, volume-equivalent feed rate %.4g um/s, kerf width %.2f um (initial "
      "%.2f um), crack-affected width %.2f um; results in %s\n",
      results.converged ? "stationary sawing" : "not stationary", results.steps,
      results.stopDetail.c_str(), results.sawingRate * 1e6, results.ratePerWireSpeed,
      results.feedRate * 1e6, results.equivalentFeedRate * 1e6, results.kerfWidth * 1e6,
      results.initialKerfWidth * 1e6, results.crackWidth * 1e6, s.outDir.string().c_str());
}

}  // namespace

int runSimulation(const RunOptions& o, fs::path* outDir) {
  // A sweep's case: it stops (SIGTERM, keeping its checkpoint) when the sweep dies, rather
  // than go on as an orphan that a re-run of the sweep would find in its way.
  const char* sweepPid = std::getenv(output::kSweepPidVariable);
  if (sweepPid != nullptr) ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  RunSession s;
  resolveRun(o, s);
  if (outDir != nullptr) *outDir = s.outDir;
  s.wall0 = Clock::now();
  // Built before anything is written: a set-up that cannot run is bad input, no outputs.
  // --threads N, or the most that --max-threads allows (the team then follows the free cores).
  buildProcess(s.built, s.config, o.threads > 0 ? o.threads : o.maxThreads);
  saw::SawingProcess& process = *s.built;
  // Held to the end: a second `kerf run` (or --resume) on the same directory is refused.
  if (!o.resume) {
    std::error_code ec;
    fs::create_directories(s.outDir, ec);
    if (ec)
      throw BadInput(fmt::format("--out '{}': cannot create the directory: {}", s.outDir.string(),
                                 ec.message()));
    s.lock = lockRunDirectory(s.outDir);
    // Another run may have started (and ended) in it since the check above.
    if (!output::runDirectoryEmpty(s.outDir)) throw BadInput(notEmptyMessage(s.outDir));
  }
  const bool fresh = !o.resume || s.restart;
  if (s.restart) output::clearRunDirectory(s.outDir);
  if (!fresh) {
    // A kill between an atomic write and its rename left NAME.tmp.PID: no run owns it now.
    platform::removeStaleTempFiles(s.outDir);
    s.resumeStep = restoreCheckpoint(s.outDir, process, o.branch, &s.priorWall);
    if (leaveFinishedRun(o, s)) return kOk;
    // It goes on writing: not finished until its end phase has run again.
    output::removeFinished(s.outDir);
  }
  output::RunOutput output(s.outDir, s.config, s.resumeStep);
  // A branch runs under its own config from here on: record it for --resume and report;
  // a resume whose config.toml was deleted restores it (from the checkpoint's config).
  if (o.branch || (!fresh && !fs::exists(s.outDir / "config.toml")))
    platform::writeFileAtomic(s.outDir / "config.toml", config::toToml(s.config));
  if (fresh) {
    output.writeStart(process);
    output.writeCheckpoint(process, s.wallSoFar());
  }
  gInterrupted.store(false);  // SIGINT and SIGTERM set it while the scope lives
  const platform::SignalScope handlers(onSignal);
  // The sweep that started this case ended before the signal could be asked for.
  if (sweepPid != nullptr && std::to_string(::getppid()) != sweepPid) gInterrupted.store(true);
  process.setCancelFlag(&gInterrupted);
  const bool tty = isatty(STDERR_FILENO) != 0;
  printStart(o, s);
  StepClock clock;
  // Without --threads the team follows the cores other programs leave free.
  std::optional<platform::CoreShare> share;
  if (o.threads <= 0) {
    share.emplace(platform::teamSize());
    followCoreShare(*share);  // no more threads than CPUs from the start
  }
  watchDem(process, s.config, tty, o.quiet, share ? &*share : nullptr, clock);
  printThreads(o, share ? &*share : nullptr);
  const int code = runSteps(o, s, output, tty, clock);
  if (!o.quiet && share && share->changes() > 0)
    std::fprintf(
        stderr, "  the team followed the free cores: %d to %d threads, changed %d time%s\n",
        share->fewest(), share->maxThreads(), share->changes(), share->changes() == 1 ? "" : "s");
  if (code != kOk) return code;
  finishRun(o, s, output);
  return kOk;
}

}  // namespace kerf::app
