#include "kerf/study/case_runner.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <set>
#include <thread>

#include "kerf/config/config_toml.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/output/table.hpp"
#include "kerf/platform/child_process.hpp"
#include "kerf/platform/exit_codes.hpp"

namespace kerf::study {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<int> gSignal{0};
void onSignal(int sig) {  // C++ linkage: app/run_common.cpp has its own extern "C" one
  gSignal = sig;
}

class Progress {
 public:
  Progress(int total, bool quiet, bool live)
      : total_(total), quiet_(quiet), tty_(live && !quiet && ::isatty(1)) {}
  void line(const std::string& text) {
    if (quiet_) return;
    clearLive();
    std::fputs((text + "\n").c_str(), stdout);
    std::fflush(stdout);
  }
  /// `by`: "" when this process ran it, else who did (the time is then not shown).
  void finished(const SweepCase& c, const Summary& s, double seconds, const std::string& by) {
    ++done_;
    line(fmt::format(
        "case {}/{} {} done{}: rate {:.4g} um/s, rate/speed {:.4g}, kerf {:.4g} um, crack {:.4g} "
        "um{}",
        done_, total_, c.study.id, by.empty() ? "" : " " + by, s.values.at("sawing_rate_um_s"),
        s.values.at("rate_per_wire_speed"), s.values.at("kerf_width_um"),
        s.values.at("crack_width_um"), by.empty() ? fmt::format(" ({:.0f} s)", seconds) : ""));
  }
  void failed(const SweepCase& c, int code, const std::string& tail) {
    ++done_;
    ++failed_;
    // Failures are shown even with --quiet: they decide the exit code.
    clearLive();
    std::fputs(fmt::format("case {}/{} {} FAILED (exit {}); log: {}\n{}\n", done_, total_,
                           c.study.id, code, "cases/" + c.study.id + "/run.log", tail)
                   .c_str(),
               stderr);
    std::fflush(stderr);
  }
  void live(int running, Clock::time_point t0) {
    if (!tty_) return;
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(Clock::now() - t0).count();
    std::fputs(fmt::format("\r\033[K  {}/{} cases done, {} running, {} failed, {}:{:02} elapsed",
                           done_, total_, running, failed_, s / 60, s % 60)
                   .c_str(),
               stdout);
    std::fflush(stdout);
    liveShown_ = true;
  }
  int failures() const { return failed_; }

 private:
  void clearLive() {
    if (liveShown_) std::fputs("\r\033[K", stdout);
    liveShown_ = false;
  }
  int total_, done_ = 0, failed_ = 0;
  bool quiet_, tty_, liveShown_ = false;
};

// The files of a case while it runs: its log and its config, next to its directory (the
// run directory must be empty when a run starts); both move into it when it ends.
fs::path caseLog(const fs::path& dir, const SweepCase& c) {
  return dir / "cases" / (c.study.id + ".log");
}
fs::path caseToml(const fs::path& dir, const SweepCase& c) {
  return dir / "cases" / (c.study.id + ".toml");
}

/// Takes a case's run directory (output::openRunDirectory), creating it; nullptr when another
/// process holds it (`holder` then says which).
std::unique_ptr<output::RunDirectoryLock> claimCase(const fs::path& cdir, std::string* holder) {
  fs::create_directories(cdir);
  try {
    return output::openRunDirectory(cdir);
  } catch (const output::RunDirectoryBusy& e) {
    *holder = e.what();
    return nullptr;
  }
}

class Runner {
 public:
  Runner(const fs::path& dir, const CaseRunOptions& o, Progress& progress)
      : dir_(dir), o_(o), progress_(progress) {}
  CaseRunResult run(const std::vector<const SweepCase*>& todo);

 private:
  struct Running {
    pid_t pid = -1;
    const SweepCase* c = nullptr;
    Clock::time_point start;
    std::shared_ptr<output::RunDirectoryLock> lock;  // held (with the child) until finish()
  };
  enum class Claim { Started, Ended, Busy };
  Claim start(const SweepCase& c);
  void finish(const Running& r, int code);

  const fs::path& dir_;
  const CaseRunOptions& o_;
  Progress& progress_;
  std::vector<Running> running_;
  std::set<const SweepCase*> waitingShown_;
};

// The case's directory is taken first (its lock, which the `kerf run` child then holds on):
// a case that another process runs is left alone and waited for. Under the lock: a case
// finished meanwhile is done; one with a checkpoint resumes; any other starts from nothing.
Runner::Claim Runner::start(const SweepCase& c) {
  const fs::path cdir = caseDir(dir_, c.study);
  const fs::path log = caseLog(dir_, c);
  std::string holder;
  std::shared_ptr<output::RunDirectoryLock> lock;
  try {
    lock = claimCase(cdir, &holder);
  } catch (const std::exception& e) {
    progress_.failed(c, platform::kFailed, e.what());
    return Claim::Ended;
  }
  if (!lock) {
    if (waitingShown_.insert(&c).second)
      progress_.line(fmt::format("case {}: {}; waiting for it", c.study.id, holder));
    return Claim::Busy;
  }
  if (!c.error.empty()) {
    const std::string msg = "kerf sweep: this case cannot be built: " + c.error + "\n";
    std::ofstream(cdir / "run.log", std::ios::app) << msg;
    progress_.failed(c, platform::kBadInput, lastLines(msg, 5));
    return Claim::Ended;
  }
  if (caseDone(dir_, c)) {
    progress_.finished(c, readSummary(cdir), 0.0, "by another process");
    return Claim::Ended;
  }
  // A log left by a sweep that was killed is kept: the new run appends to it.
  std::vector<std::string> args{"kerf", "run"};
  if (fs::exists(cdir / output::kCheckpointFile)) {
    args.insert(args.end(), {"--resume", "--out", cdir.string()});
  } else {
    output::clearRunDirectory(cdir);  // nothing to keep before the first checkpoint
    const fs::path toml = caseToml(dir_, c);
    platform::writeFileAtomic(toml, config::toToml(c.study.config));
    args.insert(args.end(), {toml.string(), "--out", cdir.string()});
  }
  args.insert(args.end(), {o_.fixedThreads ? "--threads" : "--max-threads",
                           std::to_string(o_.threads), "--quiet"});
  platform::ChildOutput out;
  out.log = log;
  out.passFd = lock->fd();
  out.env = {fmt::format("{}={}", output::kLockFdVariable, platform::kPassedFd),
             fmt::format("{}={}", output::kSweepPidVariable, ::getpid())};
  running_.push_back({platform::startProcess(args, out, o_.exe), &c, Clock::now(), lock});
  return Claim::Started;
}

void Runner::finish(const Running& r, int code) {
  const SweepCase& c = *r.c;
  const double seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
  const fs::path cdir = caseDir(dir_, c.study);
  const fs::path log = caseLog(dir_, c);
  fs::create_directories(cdir);
  const std::string text = fs::exists(log) ? platform::readFile(log) : std::string();
  std::ofstream(cdir / "run.log", std::ios::app | std::ios::binary) << text;
  fs::remove(log);
  if (const fs::path toml = caseToml(dir_, c); fs::exists(toml))
    fs::rename(toml, cdir / "case.toml");
  if (code == 0) {
    progress_.finished(c, readSummary(cdir), seconds, "");
  } else if (code == platform::kInterrupted) {
    progress_.line(fmt::format("case {} interrupted; its checkpoint is kept, a re-run resumes it",
                               c.study.id));
  } else {
    progress_.failed(c, code, lastLines(text, 5));
  }
}

CaseRunResult Runner::run(const std::vector<const SweepCase*>& todo) {
  gSignal = 0;  // SIGINT and SIGTERM set it while the scope lives
  const platform::SignalScope signals(onSignal);
  const auto t0 = Clock::now();
  std::vector<const SweepCase*> pending(todo.begin(), todo.end());
  bool forwarded = false;
  fs::create_directories(dir_ / "cases");
  // After Ctrl-C / SIGTERM nothing new starts: wait for the running cases, then stop. A case
  // another process holds stays pending (and is tried again) until that process lets go.
  while ((gSignal == 0 && !pending.empty()) || !running_.empty()) {
    for (auto it = pending.begin();
         gSignal == 0 && it != pending.end() && static_cast<int>(running_.size()) < o_.jobs;)
      it = start(**it) == Claim::Busy ? it + 1 : pending.erase(it);
    // Forwarded, SIGINT too: Ctrl-C in a terminal reaches the children by itself, but a
    // `kill -INT` of the sweep alone does not (a second SIGINT does a child no harm).
    if (gSignal != 0 && !forwarded) {
      for (const auto& r : running_) ::kill(r.pid, gSignal);
      forwarded = true;
    }
    const platform::Finished f = platform::reapFinished();
    if (f.pid == 0) {
      progress_.live(static_cast<int>(running_.size()), t0);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    auto it = std::find_if(running_.begin(), running_.end(),
                           [&f](const Running& r) { return r.pid == f.pid; });
    if (it == running_.end()) continue;
    const Running r = *it;
    running_.erase(it);
    finish(r, f.exitCode);
  }
  return {gSignal != 0, progress_.failures()};
}

// The finished runs of the `--reuse` directories, with their keys.
struct FinishedRun {
  fs::path dir;
  Config config;
};
std::vector<FinishedRun> finishedRuns(const std::vector<fs::path>& sweeps) {
  std::vector<FinishedRun> out;
  for (const auto& sweep : sweeps) {
    const fs::path cases = sweep / "cases";
    if (!fs::is_directory(cases)) continue;
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(cases))
      if (e.is_directory()) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());  // the first match wins, whatever the file system's order
    for (const auto& d : dirs) {
      if (output::finishedSteps(d) < 0 || !readSummary(d).ok) continue;  // not finished (or no run)
      try {
        out.push_back({d, config::parseConfig(platform::readFile(d / "config.toml"),
                                              (d / "config.toml").string())});
      } catch (const std::exception&) {  // not a run kerf can read back: not reusable
      }
    }
  }
  return out;
}

// Copies, for each case not done in `dir` (and not interrupted there), a finished run of
// another sweep with the same keys. Returns how many; each copy's run.log says where from.
std::size_t reuseFinished(const std::vector<const SweepCase*>& mine, const fs::path& dir,
                          const std::vector<fs::path>& from) {
  if (from.empty()) return 0;
  const std::vector<FinishedRun> runs = finishedRuns(from);
  std::size_t reused = 0;
  for (const auto* c : mine) {
    const fs::path cdir = caseDir(dir, c->study);
    if (!c->error.empty() || caseDone(dir, *c) || fs::exists(cdir / output::kCheckpointFile))
      continue;
    const auto it = std::find_if(runs.begin(), runs.end(), [&](const FinishedRun& r) {
      return sameRun(r.config, c->study.config);
    });
    if (it == runs.end()) continue;
    // Both directories locked: the case's (not done, no checkpoint, checked again under its
    // lock) and the source's (nobody writes it while it is copied). A busy one is not reused.
    std::string holder;
    const auto here = claimCase(cdir, &holder);
    if (!here || caseDone(dir, *c) || fs::exists(cdir / output::kCheckpointFile)) continue;
    std::unique_ptr<output::RunDirectoryLock> source;
    try {
      source = output::openRunDirectory(it->dir);
    } catch (const std::exception&) {
      continue;
    }
    // The marker last: a copy cut short is no finished case (its checkpoint resumes it).
    output::clearRunDirectory(cdir);
    for (const auto& e : fs::directory_iterator(it->dir)) {
      const std::string name = e.path().filename().string();
      if (name != output::kLockFile && name != output::kFinishedFile)
        fs::copy(e.path(), cdir / name, fs::copy_options::recursive);
    }
    std::ofstream(cdir / "run.log", std::ios::app) << fmt::format(
        "kerf sweep: reused the finished run {} (every key the same but name and deviations)\n",
        fs::absolute(it->dir).string());
    fs::copy_file(it->dir / output::kFinishedFile, cdir / output::kFinishedFile);
    ++reused;
  }
  return reused;
}

}  // namespace

bool sameRun(const Config& a, const Config& b) {
  return config::runDifferences(a, b, "other").empty();
}

CaseRunResult runCases(const std::vector<const SweepCase*>& mine, const fs::path& dir,
                       const CaseRunOptions& options) {
  const std::size_t reused = reuseFinished(mine, dir, options.reuse);
  // Finished cases (summary.json) are skipped: a re-run only does what is missing.
  std::vector<const SweepCase*> todo;
  for (const auto* c : mine)
    if (!caseDone(dir, *c)) todo.push_back(c);
  const std::size_t skipped = mine.size() - todo.size();
  Progress progress(static_cast<int>(todo.size()), options.quiet, options.live);
  if (reused > 0)
    progress.line(fmt::format("{} case{} reused from --reuse (the same keys): copied, not run",
                              reused, reused == 1 ? "" : "s"));
  if (skipped > 0)
    progress.line(fmt::format("{} of {} cases already done (skipped)", skipped, mine.size()));
  if (todo.empty()) return {};
  progress.line(fmt::format("running {} cases, {} at a time, {}{} thread{} each", todo.size(),
                            options.jobs, options.fixedThreads ? "" : "up to ", options.threads,
                            options.threads == 1 ? "" : "s"));
  Runner runner(dir, options, progress);
  return runner.run(todo);
}

std::string foreignResults(const std::vector<SweepCase>& cases, const fs::path& dir) {
  for (const auto& c : cases) {
    const fs::path ran = caseDir(dir, c.study) / "config.toml";
    if (!c.error.empty() || !fs::exists(ran)) continue;
    // Read under the case's lock; one another process runs now is that process's to check.
    std::string holder;
    const auto lock = claimCase(caseDir(dir, c.study), &holder);
    if (!lock) continue;
    std::vector<std::string> diff;
    try {
      // The name is a label, not the run: a case reused from another sweep keeps its own.
      diff = config::runDifferences(config::parseConfig(platform::readFile(ran), ran.string()),
                                    c.study.config, "this study");
    } catch (const std::exception& e) {
      diff = {e.what()};
    }
    if (diff.empty()) continue;
    return fmt::format(
        "--out '{}' holds results of another version of this study: case {} ran with {}{}; "
        "they are left untouched (and study.toml with them): choose another --out, or delete "
        "{} to run it again",
        dir.string(), c.study.id, diff.front(),
        diff.size() > 1 ? fmt::format(" and {} more difference(s)", diff.size() - 1) : "",
        caseDir(dir, c.study).string());
  }
  return "";
}

}  // namespace kerf::study
