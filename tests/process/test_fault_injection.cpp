// Fault injection: a `tiny` run killed with SIGKILL at many moments (seeded
// random ones, then in its end phase and while its figures are drawn) and resumed each
// time with `kerf run --resume --out D` ends with the files of an uninterrupted run, all
// but the wall-time fields.
//
// The moments are kerf's own file events (platform/fault.hpp: KERF_FAULT_KILL_AT=N kills kerf at
// its N-th CSV row, CSV creation, atomic write or rename; KERF_FAULT_KILL_ON=P at the first
// on a file named P...). Between two file events kerf changes no file, so these moments
// reach every state the run directory passes through, and the same ones on every machine
// and load: the sequence of kills below is deterministic. The figures are drawn by a
// stand-in Python (KERF_PYTHON) that passes kerf's import check and, once, kills kerf while
// it "draws".
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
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

using Env = std::vector<std::pair<std::string, std::string>>;

/// Runs `kerf ARGS` (stdout/stderr appended to `log`, KERF_PYTHON = `python`, and `env`)
/// to its end; returns its wait status.
int runKerf(const std::vector<std::string>& args, const fs::path& python, const fs::path& log,
            const Env& env) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::setenv("KERF_PYTHON", python.c_str(), 1);
    ::setenv("OMP_WAIT_POLICY", "passive", 1);
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    std::vector<char*> argv{const_cast<char*>(KERF_EXE)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(KERF_EXE, argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

bool killedBySigkill(int status) {
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}
int exitCode(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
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

// The files below `run` are those below `ref` and hold the same bytes, but for the wall
// times: summary.json and steps.csv without them, and the checkpoint, which holds each
// step's wall time and the run's, by its size (the state in it is what every other file is
// written from, and a resume of it goes on to those same files).
void expectTheSameFiles(const fs::path& run, const fs::path& ref) {
  ASSERT_EQ(filesBelow(run), filesBelow(ref));
  for (const std::string& f : filesBelow(ref)) {
    SCOPED_TRACE(f);
    if (f == "summary.json") {
      EXPECT_EQ(withoutWallTime(nlohmann::json::parse(slurp(run / f))).dump(1),
                withoutWallTime(nlohmann::json::parse(slurp(ref / f))).dump(1));
    } else if (f == "steps.csv") {
      EXPECT_EQ(withoutWallColumn(slurp(run / f)), withoutWallColumn(slurp(ref / f)));
    } else if (f == "checkpoint.kerf") {
      EXPECT_EQ(fs::file_size(run / f), fs::file_size(ref / f));
    } else {
      EXPECT_TRUE(slurp(run / f) == slurp(ref / f)) << "differs";
    }
  }
}
}  // namespace

TEST(FaultInjectionSlow, KilledAndResumedRunEqualsUninterrupted) {
  const fs::path base = freshDir("kill-and-resume");
  const fs::path ref = base / "ref", run = base / "run", mark = base / "figure-kill-done";
  const fs::path python = base / "python", log = base / "kerf.log", trace = base / "trace";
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
  // The reference, traced: its file events say where the kills below can land.
  const int r = runKerf(freshRef, python, log, {{"KERF_FAULT_TRACE", trace.string()}});
  ASSERT_EQ(exitCode(r), 0) << slurp(log);
  std::vector<std::string> events;
  {
    std::istringstream in(slurp(trace));
    for (std::string line; std::getline(in, line);) events.push_back(line);
  }
  const auto firstOf = [&](const std::string& prefix) {
    return std::find_if(events.begin(), events.end(),
                        [&](const std::string& e) { return e.rfind(prefix, 0) == 0; }) -
           events.begin();
  };
  const long toCheckpoint = firstOf("checkpoint.kerf") + 1;  // a fresh start's set-up
  const long end = firstOf("grains_end.csv");                // the end phase starts here
  const long steps = std::count(events.begin(), events.end(), std::string("steps.csv")) - 2;
  ASSERT_EQ(steps, 4) << "one steps.csv event per step, besides its creation and header";
  const long perStep = (end - toCheckpoint) / steps;  // rows, VTK files, checkpoint

  // One attempt: a fresh start while no checkpoint exists (a run killed before its first
  // one starts again, as a sweep does), else a resume.
  int kills = 0;
  const auto attempt = [&](long killAt, const std::string& killOn) {
    if (!fs::exists(run / "checkpoint.kerf")) {
      fs::remove_all(run);
      fs::create_directories(run);
    }
    const bool isResume = fs::exists(run / "checkpoint.kerf");
    Env env;
    if (killAt > 0) env.emplace_back("KERF_FAULT_KILL_AT", std::to_string(killAt));
    if (!killOn.empty()) env.emplace_back("KERF_FAULT_KILL_ON", killOn);
    const int st = runKerf(isResume ? resume : fresh, python, log, env);
    const bool killed = killedBySigkill(st);
    if (killed) {
      ++kills;
    } else {
      EXPECT_EQ(exitCode(st), 0) << slurp(log);
    }
    return killed;
  };
  // 20 kills at seeded random file events: a fresh start anywhere in its set-up or first
  // step, a resume anywhere in its first 1.5 steps (so that some attempts finish a step and
  // the kills spread over the run), and every attempt at the latest when the end phase
  // begins (its first grains_end.csv row), which the kills below take apart.
  std::mt19937 rng(12);
  std::uniform_int_distribution<long> freshMoment(1, toCheckpoint + perStep);
  std::uniform_int_distribution<long> resumeMoment(1, perStep + perStep / 2);
  std::set<std::size_t> stepsKilledIn;
  for (int i = 0; i < 20; ++i) {
    const long k = fs::exists(run / "checkpoint.kerf") ? resumeMoment(rng) : freshMoment(rng);
    EXPECT_TRUE(attempt(k, "grains_end.csv")) << "kill " << i << " at event " << k;
    // How far the run had got: its steps.csv rows (the header aside).
    if (fs::exists(run / "steps.csv")) {
      const std::string csv = slurp(run / "steps.csv");
      stepsKilledIn.insert(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')));
    }
  }
  // The kills spread over the run: directories left after 0 .. 4 steps, most of them.
  EXPECT_GE(stepsKilledIn.size(), 4u);
  fs::remove(mark);
  // The end phase: at the first row of grains_end.csv, of forces.csv, and at the summary's
  // temporary file.
  for (const char* file : {"grains_end.csv", "forces.csv", "summary.json.tmp"})
    EXPECT_TRUE(attempt(0, file)) << "no kill at " << file;
  EXPECT_FALSE(fs::exists(mark)) << "a kill in the end phase came after the figures";
  // The figures (the stand-in kills kerf once, then draws nothing), then to the end.
  EXPECT_TRUE(attempt(0, "")) << "no kill while drawing the figures";
  EXPECT_TRUE(fs::exists(mark));
  EXPECT_FALSE(attempt(0, "")) << "the last attempt ends the run";
  EXPECT_EQ(kills, 20 + 4);  // 20 random, 3 in the end phase, 1 while drawing

  // Every file of the uninterrupted run, and no other (no NAME.tmp.PID left behind).
  expectTheSameFiles(run, ref);
}

TEST(FaultInjectionSlow, AKillAtEveryFileEventOfTheEndPhaseResumesToTheSameFiles) {
  // The end phase (grains_end.csv, forces.csv, the last step's VTK files and the .pvd
  // series, summary.json, the figures, kerf.done) killed at each of its file events in
  // turn, not a sample: each time `kerf run --resume` ends with the uninterrupted run's
  // files. Three steps with output.vtk_every = 2: the last step's VTK files are the end
  // phase's own (a run that stops between two VTK steps), written after its checkpoint.
  const fs::path base = freshDir("end-phase-kills");
  const fs::path ref = base / "ref", start = base / "start", run = base / "run";
  const fs::path python = base / "python", log = base / "kerf.log";
  const fs::path refTrace = base / "ref-trace", trace = base / "trace";
  fs::create_directories(base);
  std::ofstream(python) << "#!/bin/sh\nexit 0\n";  // passes the import check, draws nothing
  fs::permissions(python, fs::perms::owner_all);
  std::vector<std::string> args{"run",
                                "--preset",
                                "tiny",
                                "--set",
                                "process.max_steps=3",
                                "--set",
                                "process.min_steps=3",
                                "--set",
                                "process.window_steps=2",
                                "--set",
                                "process.period_us=0.5",
                                "--set",
                                "output.vtk_every=2",
                                "--threads",
                                "1",
                                "--quiet",
                                "--out"};
  const auto fresh = [&](const fs::path& out) {
    std::vector<std::string> a = args;
    a.push_back(out.string());
    return a;
  };
  const auto readTrace = [](const fs::path& file) {
    std::vector<std::string> events;
    std::istringstream in(slurp(file));
    for (std::string line; std::getline(in, line);) events.push_back(line);
    return events;
  };
  const auto endStart = [](const std::vector<std::string>& events) {
    return std::find_if(events.begin(), events.end(),
                        [](const std::string& e) { return e.rfind("grains_end.csv", 0) == 0; }) -
           events.begin();
  };
  ASSERT_EQ(exitCode(runKerf(fresh(ref), python, log, {{"KERF_FAULT_TRACE", refTrace.string()}})),
            0)
      << slurp(log);
  // The state the end phase starts from: the last checkpoint written, nothing of the end.
  ASSERT_TRUE(killedBySigkill(
      runKerf(fresh(start), python, log, {{"KERF_FAULT_KILL_ON", "grains_end.csv"}})));
  const std::vector<std::string> resume{"run", "--resume", "--quiet", "--out", run.string()};
  fs::copy(start, run, fs::copy_options::recursive);
  ASSERT_EQ(exitCode(runKerf(resume, python, log, {{"KERF_FAULT_TRACE", trace.string()}})), 0)
      << slurp(log);
  const std::vector<std::string> events = readTrace(trace), refEvents = readTrace(refTrace);
  const long first = endStart(events);
  const long kills = static_cast<long>(events.size()) - first;
  // The resumed end phase is the uninterrupted run's: the same files in the same order
  // (each atomic file's temporary, then its rename), the step-3 VTK files among them.
  ASSERT_EQ(kills, static_cast<long>(refEvents.size()) - endStart(refEvents));
  const auto named = [&](const std::string& name) {
    return std::count(events.begin() + first, events.end(), name);
  };
  for (const char* f :
       {"grains_end.csv", "forces.csv", "grains_00003.vtp", "wire_00003.vtp", "ingot_00003.vtp",
        "grains.pvd", "wire.pvd", "ingot.pvd", "summary.json", "kerf.done"})
    EXPECT_EQ(named(f), 1) << f << " is not written once, atomically, in the end phase";
  EXPECT_EQ(kills, 20);

  for (long k = first + 1; k <= static_cast<long>(events.size()); ++k) {
    SCOPED_TRACE("killed at end-phase event " + std::to_string(k - first) + " of " +
                 std::to_string(kills) + ": " + events[k - 1]);
    fs::remove_all(run);
    fs::copy(start, run, fs::copy_options::recursive);
    ASSERT_TRUE(
        killedBySigkill(runKerf(resume, python, log, {{"KERF_FAULT_KILL_AT", std::to_string(k)}})));
    // Finished only once its marker is there, and that is the end phase's last event.
    EXPECT_EQ(fs::exists(run / "kerf.done"), k == static_cast<long>(events.size()));
    ASSERT_EQ(exitCode(runKerf(resume, python, log, {})), 0) << slurp(log);
    expectTheSameFiles(run, ref);
  }
}
