// `kerf sweep` run as a user runs it: a small study end to end, resuming,
// a broken case, the same study under mpirun, and every example study file.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/kerf_cli.hpp"
#include "kerf/config/study_file.hpp"
#include "kerf/output/table.hpp"
#include "kerf/saw/process.hpp"

namespace kerf::config {
namespace {
namespace fs = std::filesystem;

using Result = ::kerf::testing::CliResult;

fs::path workDir() {
  // One directory per test process: ctest runs the tests of this file in parallel.
  return ::kerf::testing::processDir("sweep");
}

std::string slurp(const fs::path& p) {
  return platform::readFile(p);
}

/// Runs `PREFIX kerf ARGS` (already shell-quoted), capturing output and exit code.
Result kerf(const std::string& args, const std::string& prefix = "") {
  return ::kerf::testing::runKerfCli(args, prefix);
}

// Two pressures x two seeds of the tiny preset, two process steps each: seconds per case.
constexpr const char* kStudy = R"(base = "tiny"
seeds = [1, 2]
[set]
"process.max_steps" = 2
"process.window_steps" = 2
[vary]
"wire.pressure_MPa" = [0.1, 0.5]
)";

const std::vector<std::string> kResults = {"sawing_rate_um_s",
                                           "rate_per_wire_speed",
                                           "kerf_width_um",
                                           "crack_width_um",
                                           "front_mean_rate_um_s",
                                           "mean_kerf_width_um",
                                           "kerf_widening_um",
                                           "window_events",
                                           "max_event_force_mN",
                                           "wire_gap_um",
                                           "window_wire_contact_steps",
                                           "window_removal_rate_um3_s",
                                           "run_removal_rate_um3_s",
                                           "feed_rate_um_s",
                                           "time_weighted_sawing_rate_um_s",
                                           "sine_offset_um_s",
                                           "equivalent_feed_rate_um_s",
                                           "window_wire_load_share",
                                           "window_wire_removal_share",
                                           "front_lag_fraction",
                                           "window_wire_bearing_steps",
                                           "converged",
                                           "steps",
                                           "grains_lost",
                                           "wall_time_s"};

bool isPng(const fs::path& p) {
  const std::string b = slurp(p);
  return b.size() > 8 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

// The plain study (kStudy) runs once per ctest run: SweepSetupSlow.RunsThePlainStudy is a
// ctest FIXTURES_SETUP (tests/CMakeLists.txt) that every SweepSlow test requires; they read
// its directory and what it printed. Run outside ctest (the test binary alone), a SweepSlow
// suite runs the study itself when no result newer than the kerf executable is there.
fs::path sharedDir() {
  return fs::path(KERF_BINARY_DIR) / "test_work" / "sweep_study";
}

Result runPlainStudy() {
  const fs::path dir = sharedDir();
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "pressure.toml") << kStudy;
  const Result r = kerf("sweep '" + (dir / "pressure.toml").string() + "' --out '" +
                        (dir / "plain").string() + "' --jobs 2");
  std::ofstream(dir / "out.txt") << r.out;
  std::ofstream(dir / "err.txt") << r.err;
  std::ofstream(dir / "code.txt") << r.code;  // last: the mark that the study finished
  return r;
}

Result plainStudy() {
  const fs::path code = sharedDir() / "code.txt";
  if (!fs::exists(code) || fs::last_write_time(code) < fs::last_write_time(KERF_EXE))
    return runPlainStudy();
  Result r;
  r.code = std::stoi(slurp(code));
  r.out = slurp(sharedDir() / "out.txt");
  r.err = slurp(sharedDir() / "err.txt");
  return r;
}

TEST(SweepSetupSlow, RunsThePlainStudy) {
  const Result r = runPlainStudy();
  ASSERT_EQ(r.code, 0) << r.out << r.err;
}

class SweepSlow : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = sharedDir() / "plain";
    study_ = sharedDir() / "pressure.toml";
    first_ = plainStudy();
  }
  static fs::path dir_, study_;
  static Result first_;
};
fs::path SweepSlow::dir_, SweepSlow::study_;
Result SweepSlow::first_;

TEST_F(SweepSlow, RunsEveryCaseAndAggregates) {
  ASSERT_EQ(first_.code, 0) << first_.out << first_.err;
  EXPECT_NE(first_.out.find("case 4/4"), std::string::npos)
      << first_.out;  // progress, one line a case

  const output::CsvReader all(dir_ / "sweep.csv");
  ASSERT_EQ(all.rowCount(), 4u);
  std::vector<std::string> expected = {"case", "id", "seed", "wire.pressure_MPa"};
  expected.insert(expected.end(), kResults.begin(), kResults.end());
  EXPECT_EQ(all.columns(), expected);
  // Order of expand(): the grid slowest, seeds fastest.
  EXPECT_EQ(all.numbers("case"), (std::vector<double>{0, 1, 2, 3}));
  EXPECT_EQ(all.numbers("seed"), (std::vector<double>{1, 2, 1, 2}));
  EXPECT_EQ(all.numbers("wire.pressure_MPa"), (std::vector<double>{0.1, 0.1, 0.5, 0.5}));
  EXPECT_EQ(all.text(0, "id"), "c000-wire.pressure_MPa=0.1-s1");
  // Every result is finite, except front_lag_fraction where the wire did not advance over
  // the window (summary.json null: no feed to divide by), which 2-step tiny cases can hit.
  for (const auto& r : kResults) {
    if (r == "front_lag_fraction") continue;
    for (double v : all.numbers(r)) EXPECT_TRUE(std::isfinite(v)) << r;
  }
  EXPECT_EQ(all.numbers("steps"), (std::vector<double>(4, 2.0)));  // process.max_steps = 2
  // Each row is its case's summary.json.
  for (std::size_t i = 0; i < 4; ++i) {
    const auto j =
        nlohmann::json::parse(slurp(dir_ / "cases" / all.text(i, "id") / "summary.json"));
    EXPECT_EQ(all.number(i, "kerf_width_um"), j.at("kerf_width_um").get<double>());
    EXPECT_EQ(all.number(i, "sawing_rate_um_s"), j.at("sawing_rate_um_s").get<double>());
    EXPECT_TRUE(fs::exists(dir_ / "cases" / all.text(i, "id") / "case.toml"));
  }

  const output::CsvReader mean(dir_ / "sweep_mean.csv");
  ASSERT_EQ(mean.rowCount(), 2u);
  EXPECT_EQ(mean.numbers("n_seeds"), (std::vector<double>{2, 2}));
  EXPECT_EQ(mean.numbers("wire.pressure_MPa"), (std::vector<double>{0.1, 0.5}));
  EXPECT_EQ(mean.text(1, "id"), "c001-wire.pressure_MPa=0.5");
  for (const auto& r : kResults) {
    for (std::size_t p = 0; p < 2; ++p) {
      const double a = all.number(2 * p, r), b = all.number(2 * p + 1, r);
      // Mean and sample std of two values: (a+b)/2 and |a-b|/sqrt(2). Relative 1e-12:
      // only the rounding of a sum of two doubles separates the two computations.
      if (std::isnan(a) || std::isnan(b)) {  // undefined for a seed: so is the mean
        EXPECT_TRUE(std::isnan(mean.number(p, r + "_mean"))) << r;
        continue;
      }
      const double tol = 1e-12 * (std::abs(a) + std::abs(b)) + 1e-300;
      EXPECT_NEAR(mean.number(p, r + "_mean"), 0.5 * (a + b), tol) << r;
      EXPECT_NEAR(mean.number(p, r + "_std"), std::abs(a - b) / std::sqrt(2.0), tol) << r;
    }
  }
  EXPECT_TRUE(isPng(dir_ / "figures" / "fig_rate.png"));
  EXPECT_TRUE(isPng(dir_ / "figures" / "fig_widths.png"));
}

TEST_F(SweepSlow, ACaseIsExactlyKerfRunOfItsConfig) {
  ASSERT_EQ(first_.code, 0) << first_.err;
  const fs::path caseDir = dir_ / "cases" / "c001-wire.pressure_MPa=0.5-s2";
  const fs::path alone = workDir() / "alone";
  fs::remove_all(alone);
  const Result r = kerf("run '" + (caseDir / "case.toml").string() + "' --out '" + alone.string() +
                        "' --threads 1 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  auto a = nlohmann::json::parse(slurp(caseDir / "summary.json"));
  auto b = nlohmann::json::parse(slurp(alone / "summary.json"));
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  EXPECT_EQ(a, b);
  // Every step the same, but for the wall-clock column.
  const output::CsvReader sa(caseDir / "steps.csv"), sb(alone / "steps.csv");
  ASSERT_EQ(sa.columns(), sb.columns());
  for (const auto& c : sa.columns()) {
    if (c != "wall_s") {
      EXPECT_EQ(sa.strings(c), sb.strings(c)) << c;
    }
  }
}

TEST_F(SweepSlow, ReRunSkipsFinishedCases) {
  ASSERT_EQ(first_.code, 0) << first_.err;
  const std::string before = slurp(dir_ / "sweep.csv");
  // Every case's files as they are: a re-run must not touch them (nothing is simulated).
  // Their locks aside: a process that looks into a case takes its lock and writes its pid.
  std::map<fs::path, fs::file_time_type> stamps;
  const auto isLock = [](const fs::path& p) { return p.filename() == "kerf.lock"; };
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "cases"))
    if (e.is_regular_file() && !isLock(e.path())) stamps[e.path()] = e.last_write_time();
  const Result again =
      kerf("sweep '" + study_.string() + "' --out '" + dir_.string() + "' --jobs 2");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("4 of 4 cases already done"), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find("running"), std::string::npos) << again.out;
  EXPECT_EQ(slurp(dir_ / "sweep.csv"), before);
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "cases"))
    if (e.is_regular_file() && !isLock(e.path())) {
      ++files;
      ASSERT_TRUE(stamps.count(e.path())) << "new file " << e.path();
      EXPECT_EQ(e.last_write_time(), stamps[e.path()]) << e.path();
    }
  EXPECT_EQ(files, stamps.size());
}

TEST_F(SweepSlow, ReuseCopiesTheFinishedRunOfTheSameKeysFromAnotherSweep) {
  // Studies share cases (the grit study's F800 case is the shape study's normal one): with
  // --reuse, a case whose keys equal a finished case of another sweep in all but its name
  // is that run, copied; only the others run.
  ASSERT_EQ(first_.code, 0) << first_.err;
  std::string other = kStudy;
  other.replace(other.find("seeds = [1, 2]"), 14, "seeds = [2]");
  other.replace(other.find("[0.1, 0.5]"), 10, "[0.5, 0.3]");
  const fs::path study = workDir() / "other.toml";
  std::ofstream(study) << other;
  const fs::path dir = workDir() / "other";
  fs::remove_all(dir);
  const std::string cmd = "sweep '" + study.string() + "' --out '" + dir.string() + "' --jobs 2";
  const Result r = kerf(cmd + " --reuse '" + dir_.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("1 case reused from --reuse"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("running 1 cases"), std::string::npos) << r.out;
  // c000 (0.5 MPa, seed 2) is the plain study's c001 under another name: its files, byte for
  // byte, and its log says where it came from.
  const fs::path mine = dir / "cases" / "c000-wire.pressure_MPa=0.5-s2";
  const fs::path theirs = dir_ / "cases" / "c001-wire.pressure_MPa=0.5-s2";
  for (const char* f : {"steps.csv", "events.csv", "partitions.csv", "summary.json"})
    EXPECT_EQ(slurp(mine / f), slurp(theirs / f)) << f;
  EXPECT_NE(slurp(mine / "run.log").find("reused the finished run"), std::string::npos);
  // c001 (0.3 MPa) matches nothing there and ran.
  const fs::path ran = dir / "cases" / "c001-wire.pressure_MPa=0.3-s2";
  ASSERT_TRUE(fs::exists(ran / "summary.json"));
  EXPECT_EQ(slurp(ran / "run.log").find("reused"), std::string::npos);
  // The copy is this study's result from now on: a re-run without --reuse skips both (its
  // name differs from the case's, its keys do not).
  const Result again = kerf(cmd);
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("2 of 2 cases already done"), std::string::npos) << again.out;
  // A study that shares no keys with it reuses nothing.
  std::string none = other;
  none.replace(none.find("\"process.max_steps\" = 2"), 23, "\"process.max_steps\" = 3");
  std::ofstream(study) << none;
  fs::remove_all(dir);
  const Result fresh = kerf(cmd + " --reuse '" + dir_.string() + "'");
  ASSERT_EQ(fresh.code, 0) << fresh.out << fresh.err;
  EXPECT_EQ(fresh.out.find("reused"), std::string::npos) << fresh.out;
}

TEST(SweepFailureSlow, ABrokenCaseIsReportedAndTheOthersFinish) {
  const fs::path study = workDir() / "broken.toml";
  // The second case is invalid only in combination (its evaluation window of 2 steps does
  // not fit in its 1-step run), so the study loads and only that case's build fails. (A
  // value out of its own range is rejected when the study is read, before anything runs.)
  std::ofstream(study) << "base = \"tiny\"\nseeds = [1]\n[set]\n\"process.window_steps\" = 2\n"
                          "[[case]]\n\"process.max_steps\" = 2\n"
                          "[[case]]\n\"process.max_steps\" = 1\n"
                          "[[case]]\n\"process.max_steps\" = 3\n";
  const fs::path dir = workDir() / "broken";
  fs::remove_all(dir);
  const Result r = kerf("sweep '" + study.string() + "' --out '" + dir.string() + "' --quiet");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("c001-process.max_steps=1-s1 FAILED (exit 2)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("window_steps"), std::string::npos) << r.err;  // the reason, from run.log
  EXPECT_TRUE(fs::exists(dir / "cases" / "c001-process.max_steps=1-s1" / "run.log"));
  const output::CsvReader all(dir / "sweep.csv");
  ASSERT_EQ(all.rowCount(), 2u);
  EXPECT_EQ(all.numbers("case"), (std::vector<double>{0, 2}));
  EXPECT_EQ(all.numbers("process.max_steps"), (std::vector<double>{2, 3}));
  EXPECT_EQ(all.numbers("steps"), (std::vector<double>{2, 3}));
}

TEST(SweepThreadsSlow, EachCaseGetsTheCoresTheSweepMayUseNotTheNodes) {
  // A batch job given part of a node (a cpuset, `taskset`, mpirun's binding) must not start
  // a thread per core of the whole node in every case: with more threads than cores each
  // DEM step waits at its barriers for threads that have no core. The default is the
  // sweep's own cores (its affinity mask, or OMP_NUM_THREADS) over --jobs.
  cpu_set_t own;
  ASSERT_EQ(sched_getaffinity(0, sizeof own, &own), 0);
  const int cores = CPU_COUNT(&own);
  if (cores < 2 || !fs::exists("/usr/bin/taskset"))
    GTEST_SKIP() << "needs two usable cores and /usr/bin/taskset (util-linux) to tell one "
                    "core from the node's "
                 << cores;
  const fs::path study = workDir() / "threads.toml";
  std::ofstream(study) << "base = \"tiny\"\nseeds = [1]\n[set]\n\"process.max_steps\" = 2\n"
                          "\"process.window_steps\" = 2\n";
  auto line = [&](const std::string& prefix, const std::string& jobs) {
    const fs::path dir = workDir() / "threads";
    fs::remove_all(dir);
    const Result r =
        kerf("sweep '" + study.string() + "' --out '" + dir.string() + "' --jobs " + jobs,
             "env -u OMP_NUM_THREADS " + prefix);
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    return r.out;
  };
  auto each = [](int t) { return fmt::format(" {} thread{} each", t, t == 1 ? "" : "s"); };
  // The whole mask: all its cores for the one case; half each with --jobs 2.
  EXPECT_NE(line("", "1").find(each(cores)), std::string::npos) << each(cores);
  EXPECT_NE(line("", "2").find(each(cores / 2)), std::string::npos) << each(cores / 2);
  // One core of the node: one thread, whatever the node has.
  EXPECT_NE(line("/usr/bin/taskset -c 0", "1").find(each(1)), std::string::npos);
  // OMP_NUM_THREADS, as `kerf run` takes it.
  EXPECT_NE(line("OMP_NUM_THREADS=1", "1").find(each(1)), std::string::npos);
}

TEST(SweepResumeSlow, TerminatedSweepResumesToTheSameSweepCsv) {
  // A batch scheduler's SIGTERM in the middle of a case: the sweep forwards it, exits 130
  // and keeps the case's checkpoint; the re-run resumes that case and the aggregate is the
  // uninterrupted sweep's (tests/process checks that a resumed run is byte-identical).
  const fs::path study = workDir() / "long.toml";
  // Two cases of six 2-us steps (about a second each; min_steps keeps the stop rule off), so
  // a case spans several checkpoints.
  std::ofstream(study) << "base = \"tiny\"\nseeds = [1]\n[set]\n\"process.max_steps\" = 6\n"
                          "\"process.min_steps\" = 6\n\"process.window_steps\" = 2\n"
                          "[vary]\n\"wire.pressure_MPa\" = [0.1, 0.5]\n";
  const fs::path ref = workDir() / "long-ref", cut = workDir() / "long-cut";
  fs::remove_all(ref);
  fs::remove_all(cut);
  ASSERT_EQ(kerf("sweep '" + study.string() + "' --out '" + ref.string() + "' --quiet").code, 0);

  const pid_t pid =
      ::kerf::testing::startKerf({"sweep", study.string(), "--out", cut.string(), "--quiet"});
  // Stop once the second case has two steps on disk (its checkpoint is written each step).
  // A guard, not a timing: up to 30 minutes of polling, for a sanitizer build on a loaded
  // machine (there the first case alone took 53 s and the second 133 s).
  const fs::path steps = cut / "cases" / "c001-wire.pressure_MPa=0.5-s1" / "steps.csv";
  bool reached = false;
  for (int i = 0; i < 90000 && !reached; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      reached = fs::exists(steps) && output::CsvReader(steps).rowCount() >= 2;
    } catch (const std::exception&) {  // a line half written: look again
    }
  }
  ::kill(pid, SIGTERM);
  const int code = platform::waitProcess(pid);
  ASSERT_TRUE(reached) << "the second case never had two steps on disk";
  EXPECT_EQ(code, 130);
  EXPECT_TRUE(fs::exists(steps.parent_path() / "checkpoint.kerf"));
  EXPECT_FALSE(fs::exists(steps.parent_path() / "summary.json"));

  const Result again = kerf("sweep '" + study.string() + "' --out '" + cut.string() + "'");
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("1 of 2 cases already done"), std::string::npos) << again.out;
  const output::CsvReader a(ref / "sweep.csv"), b(cut / "sweep.csv");
  ASSERT_EQ(a.columns(), b.columns());
  ASSERT_EQ(b.rowCount(), 2u);
  for (const auto& c : a.columns())
    if (c != "wall_time_s") {
      EXPECT_EQ(a.strings(c), b.strings(c)) << c;
    }
}

TEST(SweepResumeSlow, InterruptOfTheSweepAloneStopsTheRunningCase) {
  // Regression: `kill -INT <sweep pid>` (not a terminal's Ctrl-C, which reaches the
  // whole process group) did not reach the running case; the sweep waited for it to end,
  // hours for real cases. SIGINT is forwarded like SIGTERM: the case stops at its next
  // DEM check, keeps its checkpoint, and the sweep exits 130.
  const fs::path study = workDir() / "interrupt.toml";
  // One case of 40 steps (min_steps keeps the stop rule off): far longer than the test.
  std::ofstream(study) << "base = \"tiny\"\nseeds = [1]\n[set]\n\"process.max_steps\" = 40\n"
                          "\"process.min_steps\" = 40\n\"process.window_steps\" = 2\n";
  const fs::path dir = workDir() / "interrupt";
  fs::remove_all(dir);
  const pid_t pid =
      ::kerf::testing::startKerf({"sweep", study.string(), "--out", dir.string(), "--quiet"});
  const fs::path steps = dir / "cases" / "c000-s1" / "steps.csv";
  for (int i = 0; i < 6000; ++i) {  // until the case is past its start-up (at most 2 min)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      if (fs::exists(steps) && output::CsvReader(steps).rowCount() >= 1) break;
    } catch (const std::exception&) {  // a line half written: look again
    }
  }
  ::kill(pid, SIGINT);  // the sweep only, as `kill -INT` does
  EXPECT_EQ(platform::waitProcess(pid), 130);
  EXPECT_TRUE(fs::exists(steps.parent_path() / "checkpoint.kerf"));
  EXPECT_FALSE(fs::exists(steps.parent_path() / "summary.json")) << "the case ran to its end";
  EXPECT_LT(output::CsvReader(steps).rowCount(), 40u);
  EXPECT_NE(slurp(steps.parent_path() / "run.log").find("interrupted"), std::string::npos);
}

TEST(SweepResumeSlow, ACaseWithAnUnreadableSummaryIsRunAgainNotDropped) {
  // Regression: a case whose summary.json was unreadable (cut by a crash or a full
  // disk) was counted done, silently left out of sweep.csv, exit 0. It is not done: the
  // re-run resumes it (only its end phase is left) and sweep.csv has every case again.
  const fs::path study = workDir() / "unreadable.toml";
  std::ofstream(study) << "base = \"tiny\"\nseeds = [1, 2]\n[set]\n\"process.max_steps\" = 2\n"
                          "\"process.window_steps\" = 2\n\"process.period_us\" = 0.5\n";
  const fs::path dir = workDir() / "unreadable";
  fs::remove_all(dir);
  ASSERT_EQ(kerf("sweep '" + study.string() + "' --out '" + dir.string() + "' --quiet").code, 0);
  const std::string before = slurp(dir / "sweep.csv");
  ASSERT_EQ(output::CsvReader(dir / "sweep.csv").rowCount(), 2u);
  const fs::path summary = dir / "cases" / "c000-s2" / "summary.json";
  const std::string good = slurp(summary);
  for (const std::string& bad : {good.substr(0, good.size() / 2)}) {  // cut by a full disk
    std::ofstream(summary) << bad;
    const Result r = kerf("sweep '" + study.string() + "' --out '" + dir.string() + "'");
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("1 of 2 cases already done"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("2 of 2 cases done"), std::string::npos) << r.out;
    const output::CsvReader all(dir / "sweep.csv");
    ASSERT_EQ(all.rowCount(), 2u);
    EXPECT_EQ(all.text(1, "id"), "c000-s2");
    auto a = nlohmann::json::parse(slurp(summary)), b = nlohmann::json::parse(good);
    a.erase("wall_time_s");
    b.erase("wall_time_s");
    EXPECT_EQ(a, b);
  }
}

TEST(SweepResumeSlow, AnEditedStudyIsNotMixedWithTheOldResults) {
  // Regression: after editing the study's [set], a re-run skipped the cases run
  // under the old values as done (case ids do not include [set]) and overwrote
  // DIR/study.toml, so the record no longer matched the results. It is refused, naming
  // the case and the key, with everything in DIR left as it was.
  const std::string first =
      "base = \"tiny\"\nseeds = [1]\n[set]\n\"process.max_steps\" = 2\n"
      "\"process.window_steps\" = 2\n\"process.period_us\" = 0.5\n"
      "\"wire.pressure_MPa\" = 0.2\n";
  const fs::path study = workDir() / "edited.toml";
  std::ofstream(study) << first;
  const fs::path dir = workDir() / "edited";
  fs::remove_all(dir);
  ASSERT_EQ(kerf("sweep '" + study.string() + "' --out '" + dir.string() + "' --quiet").code, 0);
  const std::string csv = slurp(dir / "sweep.csv");
  std::string edited = first;
  edited.replace(edited.find("= 0.2"), 5, "= 0.3");
  std::ofstream(study) << edited;
  const Result r = kerf("sweep '" + study.string() + "' --out '" + dir.string() + "' --quiet");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("case c000-s1 ran with wire.pressure_MPa = 0.2 (this study: 0.3)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(slurp(dir / "study.toml"), first);
  EXPECT_EQ(slurp(dir / "sweep.csv"), csv);
  // The same cases in other words (a comment here) are the same study: nothing to run.
  std::ofstream(study) << "# the first study, commented\n" << first;
  const Result same = kerf("sweep '" + study.string() + "' --out '" + dir.string() + "'");
  EXPECT_EQ(same.code, 0) << same.out << same.err;
  EXPECT_NE(same.out.find("1 of 1 cases already done"), std::string::npos) << same.out;
}

TEST_F(SweepSlow, UnderMpirunGivesTheSameSweepCsv) {
  ASSERT_EQ(first_.code, 0) << first_.err;
  if (!fs::exists("/usr/bin/mpirun")) GTEST_SKIP() << "no /usr/bin/mpirun (Debian openmpi-bin)";
  const fs::path dir = workDir() / "mpi";
  fs::remove_all(dir);
  // In a sanitizer build (the asan preset) LeakSanitizer reports what Open MPI itself keeps
  // at MPI_Finalize, in libmpi and in plugins it has unloaded by then, which no suppression
  // can name: the ranks then exit 1. kerf's own leaks are checked by every other test.
  // Plain builds ignore ASAN_OPTIONS.
  const Result r =
      kerf("sweep '" + study_.string() + "' --out '" + dir.string() + "'",
           "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader "
           "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" /usr/bin/mpirun -np 2 "
           "--oversubscribe");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("rank 1 of 2: 2 of 4 cases"), std::string::npos) << r.out;
  const output::CsvReader a(dir_ / "sweep.csv"), b(dir / "sweep.csv");
  ASSERT_EQ(a.columns(), b.columns());
  ASSERT_EQ(a.rowCount(), b.rowCount());
  for (const auto& c : a.columns())
    if (c != "wall_time_s") {
      EXPECT_EQ(a.strings(c), b.strings(c)) << c;
    }
  EXPECT_TRUE(isPng(dir / "figures" / "fig_rate.png"));
}

TEST(SweepExamples, EveryExampleStudyLoadsAndExpands) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(fs::path(KERF_SOURCE_DIR) / "examples")) {
    if (e.path().extension() != ".toml") continue;
    ++files;
    SCOPED_TRACE(e.path().string());
    Study s;
    ASSERT_NO_THROW(s = loadStudy(e.path()));
    std::vector<StudyCase> cases;
    ASSERT_NO_THROW(cases = expand(s));
    EXPECT_GE(cases.size(), 4u);
    for (const auto& p : s.vary)
      if (p.first == "wire.pressure_MPa") {
        EXPECT_GE(p.second.size(), 2u);
      }
    const bool reduced = e.path().stem().string().ends_with("_reduced");
    EXPECT_EQ(s.base, reduced ? "quick" : "paper");
    if (!reduced) {
      // The paper's pressures, and its scale (L = 1 mm, or 0.5 mm for debris).
      EXPECT_EQ(s.vary.back().first, "wire.pressure_MPa");
      EXPECT_EQ(s.vary.back().second.size(), 4u);
      EXPECT_TRUE(
          fs::exists(e.path().parent_path() / (e.path().stem().string() + "_reduced.toml")));
    }
  }
  // Five paper sections and the sawing-state check, each reduced too, and the reduced grit
  // study in a 0.2 mm cell (grit_L02_reduced.toml).
  EXPECT_EQ(files, 13);
}

// The example studies, one test each (the paper-scale ones place thousands of grains a
// case: together they take a minute and a half, too long for one test on a busy machine).
std::vector<std::string> exampleStudies() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(KERF_SOURCE_DIR) / "examples"))
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

class SweepExamplesSlow : public ::testing::TestWithParam<std::string> {};

TEST_P(SweepExamplesSlow, EveryCaseCanPlaceItsGrains) {
  // Building a case's process places its grains in the initial gap: a grit too coarse for
  // its gap fails there, before the first step (it did for F400 in a 12 um gap). Cases
  // that differ only in what placement does not read (pressure, wire speed) are built once.
  const fs::path path = fs::path(KERF_SOURCE_DIR) / "examples" / (GetParam() + ".toml");
  std::set<std::string> built;
  for (const auto& c : expand(loadStudy(path))) {
    const auto& g = c.config.grains;
    const std::string key =
        fmt::format("{} {} {} {} {} {} {}", g.grit, g.count, g.shape, g.debris_volume_fraction,
                    g.seed, c.config.ingot.initial_gap_um, c.config.domain.length_mm);
    if (!built.insert(key).second) continue;
    SCOPED_TRACE(c.id);
    EXPECT_NO_THROW(saw::SawingProcess(c.config));
  }
  EXPECT_FALSE(built.empty()) << path << " has no case";
}

INSTANTIATE_TEST_SUITE_P(Examples, SweepExamplesSlow, ::testing::ValuesIn(exampleStudies()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;  // file stems: letters, digits and '_'
                         });

TEST(SweepExamples, GritCountsFollowEquation8) {
  const Study s = loadStudy(fs::path(KERF_SOURCE_DIR) / "examples" / "grit.toml");
  const auto cases = expand(s);
  // n = 4800 (6.5 / d50)^2 with d50 from MODEL.md 5, rounded to the nearest grain.
  const std::map<std::string, int> expected = {
      {"F400", 678}, {"F500", 1238}, {"F600", 2345}, {"F800", 4800}};
  ASSERT_EQ(cases.size(), 4u * 4u * 2u);
  for (const auto& c : cases)
    EXPECT_EQ(c.config.grains.count, expected.at(c.config.grains.grit)) << c.id;
}

TEST(SweepLimits, AGridTooLargeToRunIsRefusedBeforeExpanding) {
  // Regression: a 20^10-case grid grew memory until the OOM killer, a 256^8
  // one overflowed to "0 of 0 cases", exit 0. The case count is checked (without
  // overflow) when the study is read: exit 2 naming the count, nothing created.
  const std::vector<std::string> keys = {"wire.pressure_MPa",   "wire.speed_m_s",
                                         "wire.damping_time_s", "contact.friction",
                                         "contact.restitution", "slurry.viscosity_Pa_s",
                                         "removal.alpha",       "removal.hardness_GPa",
                                         "removal.n",           "grains.debris_volume_fraction"};
  for (const int values : {20, 256}) {
    const int nKeys = values == 20 ? 10 : 8;
    std::string toml = "base = \"tiny\"\n[vary]\n";
    for (int k = 0; k < nKeys; ++k) {
      toml += "\"" + keys[k] + "\" = [";
      // 0.101 ... 0.356: inside the range of every one of these keys (the keys' bounds:
      // hardness_GPa and n from 0.1, wire.speed_m_s from 0.01)
      for (int v = 1; v <= values; ++v)
        toml += (v > 1 ? ", " : "") + fmt::format("{}", 0.1 + v / 1000.0);
      toml += "]\n";
    }
    const fs::path study = workDir() / fmt::format("grid{}.toml", values);
    std::ofstream(study) << toml;
    const fs::path dir = workDir() / fmt::format("grid{}", values);
    fs::remove_all(dir);
    const Result r = kerf("sweep '" + study.string() + "' --out '" + dir.string() + "' --quiet");
    EXPECT_EQ(r.code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find(values == 20 ? "1.024e+13 cases" : "1.84467e+19 cases"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("at most"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir));
  }
}

}  // namespace

// The sweep's own run-directory rules: a case is taken by its lock, a case is done only
// by its marker, and several sweeps on one --out share the cases.
namespace {

/// A study of `cases` (at most 9) cases (pressures 0.1, 0.2, ... MPa), one seed, `steps`
/// steps of the tiny preset each.
fs::path smallStudy(const std::string& name, int cases, int steps) {
  std::string pressures;
  for (int k = 1; k <= cases; ++k) pressures += fmt::format("{}0.{}", k > 1 ? ", " : "", k);
  const fs::path study = workDir() / (name + ".toml");
  std::ofstream(study) << fmt::format(
      "base = \"tiny\"\nseeds = [1]\n[set]\n\"process.max_steps\" = {0}\n"
      "\"process.min_steps\" = {0}\n\"process.window_steps\" = 2\n\"process.period_us\" = 0.5\n"
      "{1}",
      steps, cases > 1 ? "[vary]\n\"wire.pressure_MPa\" = [" + pressures + "]\n" : "");
  return study;
}

/// Polls `file` until it holds `text` while the child `pid` runs (a guard of up to 30
/// minutes for a sanitizer build on a loaded machine, not a timing); true when it did. A
/// child that ends first has its exit code in `*ended`.
bool waitForText(const fs::path& file, const std::string& text, pid_t pid, int* ended) {
  for (int i = 0; i < 90000; ++i) {
    std::error_code ec;
    if (fs::exists(file, ec) && platform::readFile(file).find(text) != std::string::npos)
      return true;
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      *ended = platform::exitCodeOf(status);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

/// sweep.csv's columns but the wall times, as text.
std::map<std::string, std::vector<std::string>> sweepTable(const fs::path& dir) {
  const output::CsvReader t(dir / "sweep.csv");
  std::map<std::string, std::vector<std::string>> out;
  for (const auto& c : t.columns())
    if (c != "wall_time_s") out[c] = t.strings(c);
  return out;
}

}  // namespace

TEST(SweepLocksSlow, ACaseAnotherProcessHoldsIsWaitedForNeverCleared) {
  // A case without a checkpoint was removed with everything in it, although another
  // process held its kerf.lock. The sweep waits for it, and only then starts it again.
  const fs::path study = smallStudy("held", 1, 2), dir = workDir() / "held";
  fs::remove_all(dir);
  const fs::path cdir = dir / "cases" / "c000-s1";
  fs::create_directories(cdir);
  std::ofstream(cdir / "partitions.csv") << "being written\n";
  const int fd = ::open((cdir / "kerf.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const fs::path log = workDir() / "held.log";
  fs::remove(log);
  const pid_t pid =
      ::kerf::testing::startKerf({"sweep", study.string(), "--out", dir.string()}, log);
  int ended = -1;
  const bool waited = waitForText(log, "waiting for it", pid, &ended);
  EXPECT_TRUE(waited) << "the sweep ended (exit " << ended << ") without waiting:\n"
                      << platform::readFile(log);
  EXPECT_TRUE(fs::exists(cdir / "partitions.csv") &&
              platform::readFile(cdir / "partitions.csv") == "being written\n")
      << "the held case's file was removed or changed";
  ::close(fd);  // the other process ends: the case is the sweep's now
  if (waited) {
    EXPECT_EQ(platform::waitProcess(pid), 0) << platform::readFile(log);
  }
  EXPECT_EQ(output::CsvReader(cdir / "steps.csv").rowCount(), 2u);
  EXPECT_TRUE(fs::exists(cdir / "kerf.done"));
}

TEST(SweepLocksSlow, TwoSweepsOnOneOutRunEveryCaseOnceAndAgree) {
  // A resubmitted batch job: two sweeps started on one --out at once. Each case runs once
  // (one sweep runs it, the other waits for it or takes the next), and sweep.csv is a
  // single sweep's.
  const fs::path study = smallStudy("twice", 2, 2);
  const fs::path ref = workDir() / "twice-ref", dir = workDir() / "twice";
  fs::remove_all(ref);
  fs::remove_all(dir);
  ASSERT_EQ(kerf("sweep '" + study.string() + "' --out '" + ref.string() + "' --quiet").code, 0);
  const fs::path logA = workDir() / "twice-a.log", logB = workDir() / "twice-b.log";
  fs::remove(logA);
  fs::remove(logB);
  const pid_t a =
      ::kerf::testing::startKerf({"sweep", study.string(), "--out", dir.string()}, logA);
  const pid_t b =
      ::kerf::testing::startKerf({"sweep", study.string(), "--out", dir.string()}, logB);
  EXPECT_EQ(platform::waitProcess(a), 0) << platform::readFile(logA);
  EXPECT_EQ(platform::waitProcess(b), 0) << platform::readFile(logB);
  const std::string both = platform::readFile(logA) + platform::readFile(logB);
  // "case k/n ID done: ..." from the sweep that ran it; "done by another process" (or, for a
  // sweep that started after the case had ended, "already done") from the other.
  for (const char* id : {"c000-wire.pressure_MPa=0.1-s1", "c001-wire.pressure_MPa=0.2-s1"}) {
    SCOPED_TRACE(id);
    std::size_t ran = 0;
    for (std::size_t at = both.find(std::string(id) + " done: "); at != std::string::npos;
         at = both.find(std::string(id) + " done: ", at + 1))
      ++ran;
    EXPECT_EQ(ran, 1u) << both;
    EXPECT_TRUE(fs::exists(dir / "cases" / id / "kerf.done"));
  }
  EXPECT_EQ(both.find("FAILED"), std::string::npos) << both;
  EXPECT_EQ(sweepTable(dir), sweepTable(ref));
}

TEST(SweepLocksSlow, AKilledSweepsCaseStopsAndTheNextSweepResumesIt) {
  // SIGKILL of a sweep left its running case going on as an orphan; the next sweep found
  // it in its way (FAILED) and deleted its log. The case stops with its sweep (keeping its
  // checkpoint), and the next sweep resumes it, its log kept.
  const fs::path study = smallStudy("orphan", 1, 8), dir = workDir() / "orphan";
  fs::remove_all(dir);
  const pid_t pid = ::kerf::testing::startKerf({"sweep", study.string(), "--out", dir.string()});
  const fs::path steps = dir / "cases" / "c000-s1" / "steps.csv";
  bool reached = false;
  for (int i = 0; i < 90000 && !reached; ++i) {  // a guard of 30 minutes, not a timing
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      reached = fs::exists(steps) && output::CsvReader(steps).rowCount() >= 1;
    } catch (const std::exception&) {  // a line half written: look again
    }
  }
  ASSERT_TRUE(reached);
  ::kill(pid, SIGKILL);
  EXPECT_EQ(platform::waitProcess(pid), 128 + 9);
  const Result again = kerf("sweep '" + study.string() + "' --out '" + dir.string() + "'");
  EXPECT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_EQ(again.err.find("FAILED"), std::string::npos) << again.err;
  EXPECT_EQ(output::CsvReader(steps).rowCount(), 8u);
  EXPECT_NE(slurp(steps.parent_path() / "run.log").find("interrupted"), std::string::npos)
      << "the orphan's log was not kept";
}

TEST(SweepLocksSlow, ACaseIsDoneOnlyByItsMarkerWhateverItsSummarySays) {
  // A summary.json in an unfinished case (a `kerf report` of it, before reports refused
  // unfinished runs) made the sweep count it done: "1 of 2 cases already done" and a
  // result of part of the run in sweep.csv. Only kerf.done counts.
  const fs::path study = smallStudy("marker", 1, 3), dir = workDir() / "marker";
  fs::remove_all(dir);
  const Result killed = kerf("sweep '" + study.string() + "' --out '" + dir.string() + "'",
                             "KERF_FAULT_KILL_ON=grains_end.csv");
  EXPECT_NE(killed.code, 0);
  const fs::path cdir = dir / "cases" / "c000-s1";
  ASSERT_TRUE(fs::exists(cdir / "checkpoint.kerf"));
  ASSERT_FALSE(fs::exists(cdir / "kerf.done"));
  std::ofstream(cdir / "summary.json") << "{\"steps\": 2, \"sawing_rate_um_s\": 0.0136}\n";
  const Result again = kerf("sweep '" + study.string() + "' --out '" + dir.string() + "'");
  EXPECT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_EQ(again.out.find("already done"), std::string::npos) << again.out;
  const output::CsvReader all(dir / "sweep.csv");
  ASSERT_EQ(all.rowCount(), 1u);
  EXPECT_EQ(all.number(0, "steps"), 3.0);
  EXPECT_TRUE(fs::exists(cdir / "kerf.done"));
}

TEST(SweepOptions, OutReuseAndCaseAreCheckedBeforeAnythingRuns) {
  const fs::path study = smallStudy("options", 2, 2);
  const fs::path base = workDir() / "options";
  fs::remove_all(base);
  fs::create_directories(base);
  std::ofstream(base / "file") << "x\n";
  fs::create_directories(base / "cases-file");
  std::ofstream(base / "cases-file" / "cases") << "x\n";
  fs::create_directories(base / "plain-dir");
  struct Case {
    std::string args, message;
  };
  const std::string s = "sweep '" + study.string() + "' ";
  const Case cases[] = {
      // A file, or a directory whose cases/ is a file: a raw "filesystem error", exit 1.
      {s + "--out '" + (base / "file").string() + "'", "it exists and is not a directory"},
      {s + "--out '" + (base / "cases-file").string() + "'", "not a directory"},
      // An empty --out silently became out/<study name>.
      {s + "--out ''", "--out '': the directory name is empty"},
      // --reuse of a directory that is no sweep was silently ignored.
      {s + "--out '" + (base / "ok").string() + "' --reuse '" + (base / "plain-dir").string() + "'",
       "not a sweep directory"},
      // Not integers, called "out of range".
      {s + "--case abc --out '" + (base / "case").string() + "'",
       "--case: 'abc' is not an integer"},
      {s + "--case ' 0' --out '" + (base / "case").string() + "'",
       "--case: ' 0' is not an integer"},
      {s + "--case 0x1 --out '" + (base / "case").string() + "'",
       "--case: '0x1' is not an integer"},
      {s + "--case 1e0 --out '" + (base / "case").string() + "'",
       "--case: '1e0' is not an integer"},
  };
  for (const Case& c : cases) {
    const Result r = kerf(c.args + " --quiet");
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("filesystem error"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(base / "ok" / "cases"));
  EXPECT_FALSE(fs::exists(base / "case"));
}

}  // namespace kerf::config
