// Issue 12, fault injection: a `tiny` run killed with SIGKILL at many moments (seeded
// random ones, then in its end phase and while its figures are drawn) and resumed each
// time with `kerf run --resume --out D` ends with the files of an uninterrupted run, all
// but the wall-time fields.
//
// The moments are counted in file-system events (inotify on D: every create, write and
// rename of the run's files), not in wall time, so they spread over the whole run on any
// machine load and no test waits on a clock. The figures are drawn by a stand-in Python
// (KERF_PYTHON) that passes kerf's import check and, once, kills kerf while it "draws".
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "run_helpers.hpp"

namespace fs = std::filesystem;
using namespace kerf::testing;

namespace {

const std::vector<std::string> kRunArgs{"--preset",  "tiny",
                                        "--set",     "process.max_steps=4",
                                        "--set",     "process.window_steps=2",
                                        "--set",     "process.period_us=0.5",
                                        "--set",     "output.vtk_every=2",
                                        "--threads", "1",
                                        "--quiet"};

struct Outcome {
  bool killed = false;
  int exitCode = -1;
  long events = 0;  // file-system events seen in the run directory
};

/// Runs `kerf ARGS` (stdout/stderr into `log`, KERF_PYTHON = `python`) while watching
/// `dir`; kills it with SIGKILL `delayMs` after its `killAt`-th event (0: never), or at once
/// at the first event on a file whose name starts with `killOn` ("" none).
Outcome runWatched(const std::vector<std::string>& args, const fs::path& dir,
                   const fs::path& python, const fs::path& log, long killAt,
                   const std::string& killOn, int delayMs = 0) {
  const int in = inotify_init1(IN_CLOEXEC | IN_NONBLOCK);
  EXPECT_GE(in, 0);
  EXPECT_GE(
      inotify_add_watch(in, dir.c_str(), IN_CREATE | IN_MODIFY | IN_MOVED_TO | IN_CLOSE_WRITE), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::setenv("KERF_PYTHON", python.c_str(), 1);
    ::setenv("OMP_WAIT_POLICY", "passive", 1);
    std::vector<char*> argv{const_cast<char*>(KERF_EXE)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(KERF_EXE, argv.data());
    ::_exit(127);
  }
  const int pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
  EXPECT_GE(pidfd, 0);
  Outcome o;
  alignas(inotify_event) char buf[64 * 1024];
  for (bool done = false; !done;) {
    pollfd fds[2] = {{in, POLLIN, 0}, {pidfd, POLLIN, 0}};
    // 20 minutes: only a hung kerf gets there (the whole run takes seconds).
    if (::poll(fds, 2, 20 * 60 * 1000) <= 0) {
      ADD_FAILURE() << "kerf neither exited nor wrote anything for 20 minutes";
      ::kill(pid, SIGKILL);
      break;
    }
    if (fds[0].revents & POLLIN) {
      const ssize_t n = ::read(in, buf, sizeof buf);
      for (ssize_t off = 0; off < n && !done;) {
        const auto* ev = reinterpret_cast<const inotify_event*>(buf + off);
        off += static_cast<ssize_t>(sizeof(inotify_event) + ev->len);
        ++o.events;
        const std::string name = ev->len > 0 ? ev->name : "";
        const bool onName = !killOn.empty() && name.rfind(killOn, 0) == 0;
        if (onName || (killAt > 0 && o.events >= killAt)) {
          // A moment inside the computation that follows the event (a DEM step, a
          // placement), unless kerf ends first.
          pollfd child{pidfd, POLLIN, 0};
          if (onName || delayMs == 0 || ::poll(&child, 1, delayMs) == 0) ::kill(pid, SIGKILL);
          done = true;
        }
      }
    }
    if (!done && (fds[1].revents & POLLIN)) done = true;
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(pidfd);
  ::close(in);
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) o.killed = true;
  o.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return o;
}

/// Every file below `dir` (relative paths), without the lock file and the figures (the
/// stand-in Python draws none).
std::set<std::string> filesBelow(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel == "kerf.lock" || rel.rfind("figures/", 0) == 0) continue;
    out.insert(rel);
  }
  return out;
}

/// steps.csv without its wall_s column (each step's wall time).
std::string withoutWallColumn(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::string line, out;
  std::istringstream in(csv);
  std::size_t col = std::string::npos;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (col == std::string::npos)
      col =
          static_cast<std::size_t>(std::find(cells.begin(), cells.end(), "wall_s") - cells.begin());
    if (col < cells.size()) cells[col].clear();
    for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
    out += "\n";
  }
  return out;
}

nlohmann::json withoutWallTime(nlohmann::json j) {
  j.erase("wall_time_s");
  return j;
}

}  // namespace

TEST(FaultInjectionSlow, KilledAndResumedRunEqualsUninterrupted) {
  const fs::path base = freshDir("i12b-faults");
  const fs::path ref = base / "ref", run = base / "run", mark = base / "figure-kill-done";
  const fs::path python = base / "python", log = base / "kerf.log";
  fs::create_directories(ref);
  // The stand-in interpreter: yes to the import check; then, unless `mark` exists, it
  // kills its parent (kerf, waiting for the figures) once.
  std::ofstream(python) << "#!/bin/sh\ncase \"$2\" in \"import sys\"*) exit 0;; esac\n"
                        << "if [ ! -e '" << mark.string() << "' ]; then : > '" << mark.string()
                        << "'; kill -KILL $PPID; fi\nexit 0\n";
  fs::permissions(python, fs::perms::owner_all);
  std::ofstream(mark).close();  // the reference run is not killed

  std::vector<std::string> fresh{"run"}, resume{"run", "--resume", "--out", run.string()};
  fresh.insert(fresh.end(), kRunArgs.begin(), kRunArgs.end());
  std::vector<std::string> freshRef = fresh;
  freshRef.insert(freshRef.end(), {"--out", ref.string()});
  fresh.insert(fresh.end(), {"--out", run.string()});
  const Outcome r = runWatched(freshRef, ref, python, log, 0, "");
  ASSERT_EQ(r.exitCode, 0) << slurp(log);
  ASSERT_GT(r.events, 60);  // ~7 file events per step, ~25 at the start, ~15 at the end

  // One step of the sequence: a fresh start while no checkpoint exists (a run killed
  // before its first one starts again, as a sweep does), else a resume.
  int kills = 0;
  const auto segment = [&](long killAt, const std::string& killOn, int delayMs = 0) {
    if (!fs::exists(run / "checkpoint.kerf")) {
      fs::remove_all(run);
      fs::create_directories(run);
    }
    const bool isResume = fs::exists(run / "checkpoint.kerf");
    const Outcome o =
        runWatched(isResume ? resume : fresh, run, python, log, killAt, killOn, delayMs);
    if (o.killed) {
      ++kills;
    } else {
      EXPECT_EQ(o.exitCode, 0) << slurp(log);
    }
    return o;
  };
  // 20 kills at seeded random moments: at the k-th file event of a session and 0-30 ms
  // later (inside the computation that follows). A fresh start writes ~25 events before its
  // first checkpoint, k in [1, 40]; a resume ~3 at its start and ~7 at the end of each
  // process step, k in [1, 10], so that some of the sessions finish a step and
  // the kills spread over the run. None gets past the start of the end phase
  // (grains_end.csv), which the kills below take apart.
  std::mt19937 rng(12);
  std::uniform_int_distribution<long> freshMoment(1, 40), resumeMoment(1, 10);
  std::uniform_int_distribution<int> delay(0, 30);
  // On a fast machine a few sessions can carry the run through its last step before their
  // kill lands (the 0-30 ms delay then spans several tiny steps): such a run has nothing
  // left to kill, so the sequence starts over from a fresh run (the final comparison still
  // holds: the run that ends the test was killed and resumed throughout). At most 5
  // restarts, so a run that cannot be killed still fails the test.
  int restarts = 0;
  for (int i = 0; i < 20; ++i) {
    const long k = fs::exists(run / "checkpoint.kerf") ? resumeMoment(rng) : freshMoment(rng);
    if (segment(k, "grains_end.csv", delay(rng)).killed) continue;
    ASSERT_LT(++restarts, 5) << "kill " << i << ": the run kept finishing before its kill";
    fs::remove_all(run);
    --i;
  }
  fs::remove(mark);
  // The end phase: as grains_end.csv, forces.csv and the summary's temporary file appear.
  // The watcher sees a file's creation only after kerf has made it, and on a loaded machine
  // its SIGKILL can land after kerf has written the rest of the end phase (1 run in 6 with
  // two busy loops beside it): such a session is taken back (the directory restored from
  // the copy made before it) and tried again, up to 5 times.
  const fs::path before = base / "before";
  for (const char* file : {"grains_end.csv", "forces.csv", "summary.json.tmp"}) {
    fs::remove_all(before);
    fs::copy(run, before, fs::copy_options::recursive);
    bool landed = false;
    for (int t = 0; t < 5 && !landed; ++t) {
      // Landed in the end phase: killed before the figures (where the stand-in would have
      // killed kerf and left `mark`).
      const bool killed = segment(0, file).killed;
      landed = killed && !fs::exists(mark);
      if (!landed) {
        kills -= killed ? 1 : 0;  // a kill past the end phase does not count
        fs::remove(mark);
        fs::remove_all(run);
        fs::copy(before, run, fs::copy_options::recursive);
      }
    }
    EXPECT_TRUE(landed) << "no kill at " << file << " in 5 tries";
  }
  // The figures (the stand-in kills kerf once, then draws nothing), then to the end.
  EXPECT_TRUE(segment(0, "").killed) << "no kill while drawing the figures";
  EXPECT_TRUE(fs::exists(mark));
  for (int i = 0; i < 3 && segment(0, "").killed; ++i) {
  }
  EXPECT_GE(kills, 20 + 4);  // 20 random, 3 in the end phase, 1 while drawing

  // Every file of the uninterrupted run, and no other (no NAME.tmp.PID left behind).
  ASSERT_EQ(filesBelow(run), filesBelow(ref));
  for (const std::string& f : filesBelow(ref)) {
    SCOPED_TRACE(f);
    if (f == "summary.json") {
      EXPECT_EQ(withoutWallTime(nlohmann::json::parse(slurp(run / f))).dump(1),
                withoutWallTime(nlohmann::json::parse(slurp(ref / f))).dump(1));
    } else if (f == "steps.csv") {
      EXPECT_EQ(withoutWallColumn(slurp(run / f)), withoutWallColumn(slurp(ref / f)));
    } else if (f == "checkpoint.kerf") {
      // It holds each step's wall time (the step records behind steps.csv's wall_s) and the
      // run's, as compare.sh skips it; the state in it is what every other file is
      // written from, and a resume of it goes on to those same files (above). Same layout:
      EXPECT_EQ(fs::file_size(run / f), fs::file_size(ref / f));
    } else {
      EXPECT_TRUE(slurp(run / f) == slurp(ref / f)) << "differs";
    }
  }
}
