// A run directory is never destroyed, replaced or half-accepted: every command takes its
// lock (never through a symlink) before it reads or writes it, only the end phase's last
// file (kerf.done) makes a result finished, and a run cut short at any point is finished
// by --resume. Each test below is one way a directory was lost or a result half-accepted.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "kerf/output/run_files.hpp"
#include "run_helpers.hpp"

namespace fs = std::filesystem;
using namespace kerf::testing;

namespace {

std::string sh(const std::string& s) {
  return "'" + s + "'";
}

/// `kerf ARGS` with the stand-in Python (no figures drawn) and `env` ("NAME=VALUE ...").
CommandResult kerfRun(const std::string& args, const std::string& env = "") {
  return runShell(noFigures() + env + " '" + KERF_EXE + "' " + args);
}

const std::string kRun = std::string(kShortRun) + " --threads 1";

/// A finished short run, made once per test process; each test works on its own copy.
fs::path finishedRun(const std::string& name) {
  static const fs::path made = [] {
    const fs::path d = freshDir("rundir-finished-" + std::to_string(::getpid()));
    const CommandResult r = kerfRun("run " + kRun + " --out " + sh(d.string()));
    EXPECT_EQ(r.exitCode, 0) << r.output;
    return d;
  }();
  const fs::path copy = freshDir("rundir-" + name);
  fs::copy(made, copy, fs::copy_options::recursive);
  return copy;
}

}  // namespace

TEST(RunDirectory, ALockFileThatIsASymlinkIsRefusedNeverFollowed) {
  // kerf.lock was opened through a symlink and truncated: the file it pointed to was
  // overwritten with a pid. Every command refuses it and the target stays as it was.
  const fs::path dir = freshDir("rundir-lock-symlink");
  const fs::path run = dir / "run", victim = dir / "victim";
  fs::create_directories(run);
  std::ofstream(victim) << "precious\n";
  std::ofstream(run / "steps.csv") << "step\n";
  fs::create_symlink(victim, run / kerf::output::kLockFile);
  for (const std::string& cmd :
       {"run " + kRun + " --out " + sh(run.string()), "run --resume --out " + sh(run.string()),
        "report " + sh(run.string())}) {
    const CommandResult r = kerfRun(cmd);
    EXPECT_EQ(r.exitCode, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("symbolic link"), std::string::npos) << cmd << "\n" << r.output;
    EXPECT_EQ(slurp(victim), "precious\n") << cmd;
  }
}

TEST(RunDirectory, GrainsNeverWritesIntoARunDirectory) {
  // `kerf grains --out RUN_DIR` replaced the run's summary.json: it writes only into an
  // empty directory or over its own output, and takes the directory's lock.
  const fs::path dir = freshDir("rundir-grains");
  fs::create_directories(dir / "run");
  const std::string summary = "{\"steps\": 4, \"sawing_rate_um_s\": 0.02}\n";
  std::ofstream(dir / "run" / "summary.json") << summary;
  std::ofstream(dir / "run" / "steps.csv") << "step\n1\n";
  const CommandResult r = kerfRun("grains --count 5 --out " + sh((dir / "run").string()));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("did not write"), std::string::npos) << r.output;
  EXPECT_EQ(slurp(dir / "run" / "summary.json"), summary);
  EXPECT_FALSE(fs::exists(dir / "run" / "grains.csv"));
  // Its own output it replaces (a second `kerf grains` into the same directory).
  const fs::path own = dir / "grains";
  ASSERT_EQ(kerfRun("grains --count 5 --out " + sh(own.string())).exitCode, 0);
  const CommandResult again = kerfRun("grains --count 6 --out " + sh(own.string()));
  EXPECT_EQ(again.exitCode, 0) << again.output;
  EXPECT_EQ(nlohmann::json::parse(slurp(own / "summary.json"))["count"], 6);
  // Held by another process: refused, naming it.
  const int fd = ::open((own / kerf::output::kLockFile).c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const CommandResult held = kerfRun("grains --count 7 --out " + sh(own.string()));
  EXPECT_EQ(held.exitCode, 2) << held.output;
  EXPECT_NE(held.output.find("in use by another kerf process"), std::string::npos) << held.output;
  ::close(fd);
  EXPECT_EQ(nlohmann::json::parse(slurp(own / "summary.json"))["count"], 6);
}

TEST(RunDirectory, EmptyOrDanglingOutAndASymlinkLoopConfigAreNamed) {
  const fs::path dir = freshDir("rundir-names");
  fs::create_directories(dir);
  // `--out ''` silently became the default out/<name>-<time>.
  const CommandResult empty = runShell("cd " + sh(dir.string()) + " && " + noFigures() + " '" +
                                       KERF_EXE + "' run " + kRun + " --out ''");
  EXPECT_EQ(empty.exitCode, 2) << empty.output;
  EXPECT_NE(empty.output.find("--out '': the directory name is empty"), std::string::npos)
      << empty.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // A dangling symlink as --out was "File exists".
  fs::create_symlink(dir / "nowhere" / "run", dir / "dangling");
  const CommandResult dangling =
      kerfRun("run " + kRun + " --out " + sh((dir / "dangling").string()));
  EXPECT_EQ(dangling.exitCode, 2) << dangling.output;
  EXPECT_NE(dangling.output.find("is a symbolic link to"), std::string::npos) << dangling.output;
  EXPECT_NE(dangling.output.find("which does not exist"), std::string::npos) << dangling.output;
  // A symlink loop as the config was "file not found".
  fs::create_symlink(dir / "loop.toml", dir / "loop.toml");
  const CommandResult loop = kerfRun("config " + sh((dir / "loop.toml").string()));
  EXPECT_EQ(loop.exitCode, 2) << loop.output;
  EXPECT_NE(loop.output.find("a loop of symbolic links"), std::string::npos) << loop.output;
}

TEST(RunDirectory, AnEndlessConfigOrStudyFileIsRefusedBeforeItFillsTheMemory) {
  // `kerf config /dev/zero` read until the memory ran out. Under a 1 GB address-space cap
  // (far above kerf's few MB, far below an endless read) it is refused with exit 2.
  for (const std::string cmd : {"config /dev/zero", "run /dev/zero --out /nonexistent/x",
                                "sweep /dev/zero --out /nonexistent/x"}) {
    const CommandResult r =
        runShell("ulimit -v 1000000; " + noFigures() + " '" + KERF_EXE + "' " + cmd);
    EXPECT_EQ(r.exitCode, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("/dev/zero: more than 16 MB"), std::string::npos) << cmd << "\n"
                                                                              << r.output;
  }
}

TEST(RunDirectorySlow, ReportTakesOnlyAFinishedRunAndKeepsItsFacts) {
  const fs::path run = finishedRun("report");
  ASSERT_TRUE(fs::exists(run / kerf::output::kFinishedFile));
  const std::string summary = slurp(run / "summary.json");
  const auto before = nlohmann::json::parse(summary);
  // Every report kept the set-up facts but dropped inflow_volume_fraction.
  ASSERT_TRUE(before.contains("inflow_volume_fraction"));
  {
    const CommandResult r = kerfRun("report " + sh(run.string()));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const auto after = nlohmann::json::parse(slurp(run / "summary.json"));
    EXPECT_EQ(after["inflow_volume_fraction"], before["inflow_volume_fraction"]);
    EXPECT_TRUE(fs::exists(run / kerf::output::kFinishedFile));
  }
  std::ofstream(run / "summary.json") << summary;
  // grains_end.csv missing: the orientation statistics were reported for zero grains, exit 0.
  {
    const fs::path copy = finishedRun("report-no-grains-end");
    fs::remove(copy / "grains_end.csv");
    const CommandResult r = kerfRun("report " + sh(copy.string()));
    EXPECT_NE(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("grains_end.csv: missing"), std::string::npos) << r.output;
    EXPECT_EQ(slurp(copy / "summary.json"), summary);
  }
  // A malformed summary.json gave the JSON library's raw errors, naming no file.
  for (const std::string& bad : {std::string("[1, 2]\n"), std::string("{\"wall_time_s\": \"x\"}\n"),
                                 std::string("{\"wire_centre_end_um\": 3}\n"), std::string("")}) {
    const fs::path copy = finishedRun("report-bad-summary");
    if (bad.empty()) {
      fs::remove(copy / "summary.json");
      fs::create_directories(copy / "summary.json");
    } else {
      std::ofstream(copy / "summary.json") << bad;
    }
    const CommandResult r = kerfRun("report " + sh(copy.string()));
    EXPECT_NE(r.exitCode, 0) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find((copy / "summary.json").string() + ": "), std::string::npos)
        << bad << "\n"
        << r.output;
    EXPECT_EQ(r.output.find("[json.exception"), std::string::npos) << r.output;
  }
  // A cut steps.csv was reported as a partitions.csv problem.
  {
    const fs::path copy = finishedRun("report-cut-steps");
    const std::string steps = slurp(copy / "steps.csv");
    std::size_t at = 0;
    for (int k = 0; k < 3; ++k) at = steps.find('\n', at) + 1;  // header and two steps
    std::ofstream(copy / "steps.csv") << steps.substr(0, at);
    const CommandResult r = kerfRun("report " + sh(copy.string()));
    EXPECT_NE(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("steps.csv is cut"), std::string::npos) << r.output;
    EXPECT_EQ(slurp(copy / "summary.json"), summary);
  }
}

TEST(RunDirectorySlow, AReportOfAnUnfinishedRunWritesNothing) {
  // `kerf report` of a run killed in its end phase wrote a summary.json of the partial
  // run, which a sweep then counted as a finished case. It is refused and writes nothing;
  // --resume then finishes the run.
  const fs::path run = freshDir("rundir-report-unfinished");
  const CommandResult killed =
      kerfRun("run " + kRun + " --out " + sh(run.string()), "KERF_FAULT_KILL_ON=grains_end.csv");
  ASSERT_EQ(killed.exitCode, 128 + 9) << killed.output;
  ASSERT_FALSE(fs::exists(run / "summary.json"));
  const CommandResult r = kerfRun("report " + sh(run.string()));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("holds no finished run"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(run / "summary.json"));
  EXPECT_FALSE(fs::exists(run / kerf::output::kFinishedFile));
  const CommandResult resumed = kerfRun("run --resume --quiet --out " + sh(run.string()));
  ASSERT_EQ(resumed.exitCode, 0) << resumed.output;
  EXPECT_EQ(nlohmann::json::parse(slurp(run / "summary.json"))["steps"], 4);
  EXPECT_EQ(kerf::output::finishedSteps(run), 4);
}

TEST(RunDirectorySlow, ARunStoppedBeforeItsFirstCheckpointIsStartedAgainByResume) {
  // Killed before its first checkpoint, a run left a directory that neither a fresh run
  // ("not empty, use --resume") nor --resume ("no checkpoint") took. --resume starts it
  // again from step 0 and ends with the uninterrupted run's tables.
  const fs::path ref = finishedRun("before-checkpoint-ref");
  for (const char* at : {"steps.csv", "grains_start.csv", "checkpoint.kerf"}) {
    SCOPED_TRACE(at);
    const fs::path run = freshDir(std::string("rundir-before-checkpoint-") + at);
    const CommandResult killed = kerfRun("run " + kRun + " --out " + sh(run.string()),
                                         std::string("KERF_FAULT_KILL_ON=") + at);
    ASSERT_EQ(killed.exitCode, 128 + 9) << killed.output;
    ASSERT_FALSE(fs::exists(run / "checkpoint.kerf"));
    const CommandResult fresh = kerfRun("run " + kRun + " --out " + sh(run.string()));
    EXPECT_EQ(fresh.exitCode, 2) << fresh.output;
    EXPECT_NE(fresh.output.find("use --resume"), std::string::npos) << fresh.output;
    // Before config.toml was written the config must be named again.
    const bool hasConfig = fs::exists(run / "config.toml");
    const CommandResult resumed =
        kerfRun(std::string("run --resume ") + (hasConfig ? "--quiet" : kRun.c_str()) + " --out " +
                sh(run.string()));
    ASSERT_EQ(resumed.exitCode, 0) << resumed.output;
    EXPECT_EQ(kerf::output::finishedSteps(run), 4);
    for (const char* f : {"partitions.csv", "profile.csv", "events.csv", "grains_end.csv"})
      EXPECT_TRUE(slurp(run / f) == slurp(ref / f)) << f << " differs";
  }
}
