// `kerf run` and `kerf report` end to end through the real executable.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "kerf/output/checkpoint.hpp"
#include "kerf/output/table.hpp"
#include "kerf/platform/python_interpreter.hpp"
#include "run_helpers.hpp"

using namespace kerf::testing;
namespace fs = std::filesystem;

TEST(RunCli, BadInputNamesKeyValueAndAllowedAndExitsTwo) {
  struct Case {
    std::string args;
    std::vector<std::string> mustMention;
  };
  const fs::path toml = freshDir("bad-config.toml");
  {
    std::ofstream f(toml);
    f << "[wire]\nspeed_m_s = \"fast\"\n";
  }
  const std::vector<Case> cases{
      {"--set wire.presure_MPa=0.3", {"wire.presure_MPa", "wire.pressure_MPa"}},  // unknown key
      {"--set wire.speed_m_s=-5", {"wire.speed_m_s", "-5"}},                      // out of range
      {"--set wire.pressure_MPa=0", {"wire.pressure_MPa", "0"}},                  // non-positive
      {"--set grains.count=0", {"grains.count"}},                                 // count
      {"--set grains.grit=F9999", {"grains.grit", "F9999", "F800"}},              // unknown grit
      {"--set removal.release_force_mN=5",
       {"release_force_mN", "critical_force_mN"}},        // out of order
      {"--preset nosuch", {"nosuch", "quick", "paper"}},  // unknown preset
      {"/no/such/file.toml", {"/no/such/file.toml"}},     // missing file
      {toml.string(), {"wire.speed_m_s", "fast"}},        // wrong type
  };
  for (const Case& c : cases) {
    const fs::path out = freshDir("bad-out");
    const CliResult r = runKerfCli("run " + c.args + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output();
    for (const std::string& word : c.mustMention)
      EXPECT_NE(r.output().find(word), std::string::npos) << c.args << ": " << r.output();
    EXPECT_FALSE(fs::exists(out)) << "bad input must not create outputs";
  }
}

TEST(RunCli, ExistingOutputDirectoryIsLeftUntouched) {
  const fs::path out = freshDir("existing");
  fs::create_directories(out);
  { std::ofstream(out / "precious.txt") << "keep me"; }
  const CliResult r = runKerfCli(std::string("run ") + kShortRun + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output();
  EXPECT_EQ(kerf::platform::readFile(out / "precious.txt"), "keep me");
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator{}), 1);
}

TEST(RunCliSlow, ShortRunWritesOutputsThatParse) {
  const fs::path out = freshDir("short");
  const CliResult r = runKerfCli(std::string("run ") + kShortRun + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output();
  // CSV with units in the headers, one row per step.
  const kerf::output::CsvReader steps(out / "steps.csv");
  EXPECT_EQ(steps.rowCount(), 4u);
  EXPECT_TRUE(steps.hasColumn("kerf_width_um"));
  for (double w : steps.numbers("kerf_width_um")) EXPECT_GT(w, 140.0);  // wider than the wire
  const kerf::output::CsvReader parts(out / "partitions.csv");
  EXPECT_EQ(parts.rowCount(), 4u * 41u);
  EXPECT_TRUE(kerf::output::CsvReader(out / "events.csv").hasColumn("max_force_mN"));
  // JSON summary with the contract's fields.
  const auto j = nlohmann::json::parse(kerf::platform::readFile(out / "summary.json"));
  for (const char* k :
       {"sawing_rate_um_s", "rate_per_wire_speed", "kerf_width_um", "crack_width_um", "converged",
        "steps", "grains_lost", "wall_time_s", "deviations"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["steps"].get<int>(), 4);
  EXPECT_FALSE(j["deviations"].empty());
  EXPECT_GE(j["crack_width_um"].get<double>(), j["kerf_width_um"].get<double>());
  // VTK through the real VTK reader.
  const std::string py = kerf::platform::findPython({"vtk"});
  const std::string script =
      "import vtk,sys\n"
      "for name in ['grains_00000.vtp','grains_00004.vtp','wire_00004.vtp','ingot_00004.vtp']:\n"
      "    r=vtk.vtkXMLPolyDataReader(); r.SetFileName(sys.argv[1]+'/vtk/'+name); r.Update()\n"
      "    o=r.GetOutput(); assert o.GetNumberOfPolys()>0, name\n"
      "    print(name, o.GetNumberOfPoints(), o.GetNumberOfPolys(), "
      "o.GetCellData().GetNumberOfArrays())\n"
      "r=vtk.vtkXMLPolyDataReader(); r.SetFileName(sys.argv[1]+'/vtk/grains_00004.vtp'); "
      "r.Update()\n"
      "cd=r.GetOutput().GetCellData(); assert cd.GetArray('velocity_m_s') is not None; assert "
      "cd.GetArray('id') is not None\n"
      "print('ok')\n";
  const auto res = kerf::platform::runProcess({py, "-c", script, out.string()});
  EXPECT_EQ(res.exitCode, 0) << res.out << res.err;
  EXPECT_NE(res.out.find("ok"), std::string::npos);
  // PNG figures: signature and a plausible size from the IHDR chunk.
  for (const char* png : {"fig05_cross_section.png", "fig06_kerf_width.png",
                          "fig07_partition_rates.png", "fig09_normal_forces.png"}) {
    const std::string bytes = kerf::platform::readFile(out / "figures" / png);
    ASSERT_GT(bytes.size(), 24u) << png;
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << png;
    auto be32 = [&](std::size_t o) {
      return (static_cast<unsigned char>(bytes[o]) << 24) |
             (static_cast<unsigned char>(bytes[o + 1]) << 16) |
             (static_cast<unsigned char>(bytes[o + 2]) << 8) |
             static_cast<unsigned char>(bytes[o + 3]);
    };
    EXPECT_GT(be32(16), 300u) << png;
    EXPECT_GT(be32(20), 200u) << png;
  }
}

TEST(RunCliSlow, ReportReproducesTheSummary) {
  // Two runs: the short one ends at max_steps; the second stops as stationary (a tolerance
  // of 100 % over a 2-step window: the first window in which a step removed material; the
  // front may lag the wire by up to 2x the feed, since a tiny run is still crossing its
  // initial gap, and its rates may disagree by up to 1000x), so the report must also rebuild
  // the stop rule's inputs (which steps moved, the feed, the apex distance, the wire on the
  // ingot, the partitions' rates).
  const std::string stationary =
      std::string("--preset tiny --set process.max_steps=12 ") +
      "--set process.window_steps=2 --set process.stationary_tolerance=1 " +
      "--set process.max_front_lag_fraction=2 --set process.max_rate_ratio=1000 " +
      "--set output.vtk_every=0 --threads 1 --quiet";
  for (const std::string& args : {std::string(kShortRun), stationary}) {
    SCOPED_TRACE(args);
    const fs::path out = freshDir("report");
    ASSERT_EQ(runKerfCli("run " + args + " --out " + out.string()).code, 0);
    const auto before = nlohmann::json::parse(kerf::platform::readFile(out / "summary.json"));
    fs::remove_all(out / "figures");
    const CliResult r = runKerfCli("report " + out.string());
    ASSERT_EQ(r.code, 0) << r.output();
    const auto after = nlohmann::json::parse(kerf::platform::readFile(out / "summary.json"));
    // The CSV files store um and mN: converting back to SI rounds in the last bit, hence 1e-12.
    for (const char* k : {"sawing_rate_um_s", "rate_per_wire_speed", "kerf_width_um",
                          "crack_width_um", "front_mean_rate_um_s", "max_event_force_mN"})
      EXPECT_NEAR(after[k].get<double>(), before[k].get<double>(),
                  1e-12 * (1.0 + std::abs(before[k].get<double>())))
          << k;
    EXPECT_EQ(after["converged"], before["converged"]);
    EXPECT_EQ(after["stop_reason"], before["stop_reason"]);
    for (const char* k :
         {"feed_rate_um_s", "time_weighted_sawing_rate_um_s", "window_wire_load_share",
          "sine_offset_um_s", "equivalent_feed_rate_um_s"})
      EXPECT_NEAR(after[k].get<double>(), before[k].get<double>(),
                  1e-9 * (1.0 + std::abs(before[k].get<double>())))
          << k;
    EXPECT_EQ(after["steps"], before["steps"]);
    EXPECT_EQ(after["window_events"], before["window_events"]);
    EXPECT_EQ(after["placement"], before["placement"]);
    EXPECT_EQ(after["window_wire_contact_steps"], before["window_wire_contact_steps"]);
    // The gap (~1 um) read back through the um <-> m conversion: last-bit round-off, far
    // below 1e-9 um.
    EXPECT_NEAR(after["wire_gap_um"].get<double>(), before["wire_gap_um"].get<double>(), 1e-9);
    // Removed volumes: the same V0 summed in another order (per step, per partition in the
    // run; per step from events.csv in the report): 1e-9 relative covers the round-off.
    for (const char* k :
         {"window_removal_rate_um3_s", "run_removal_rate_um3_s", "removed_volume_um3"})
      EXPECT_NEAR(after[k].get<double>(), before[k].get<double>(), 1e-9 * before[k].get<double>())
          << k;
    EXPECT_TRUE(fs::exists(out / "figures" / "fig07_partition_rates.png"));
    if (args == stationary) {
      EXPECT_GT(before["removed_volume_um3"].get<double>(), 0.0);
      EXPECT_TRUE(before["converged"].get<bool>());
      EXPECT_EQ(before["stop_reason"], "stationary_sawing");
      EXPECT_LT(before["steps"].get<int>(), 12);
    }
    // A run written before steps.csv had wire_gap_um and removed_volume_um3: the report rebuilds
    // the gap from profile.csv and wire_x_um, the volumes from events.csv. The CSVs round-trip
    // doubles in um, so 1e-9 um is far above the difference and far below any physical gap.
    {
      std::ifstream in(out / "steps.csv");
      std::ostringstream cut;
      std::string line;
      // Older kerf also lacked the last three columns (wire_load_share, grain_impulse_N_s,
      // wire_removed_volume_um3): cut five in all.
      while (std::getline(in, line)) {
        for (int c = 0; c < 4; ++c) line = line.substr(0, line.rfind(','));
        cut << line.substr(0, line.rfind(',')) << "\n";
      }
      in.close();
      std::ofstream(out / "steps.csv") << cut.str();
    }
    ASSERT_EQ(runKerfCli("report " + out.string()).code, 0);
    const auto old = nlohmann::json::parse(kerf::platform::readFile(out / "summary.json"));
    // Rebuilt from profile.csv's vertices (um, read back bit-exact, converted to m): the
    // same distance up to the conversions' round-off, far below 1e-9 um.
    EXPECT_NEAR(old["wire_gap_um"].get<double>(), before["wire_gap_um"].get<double>(), 1e-9);
    EXPECT_EQ(old["window_wire_contact_steps"], before["window_wire_contact_steps"]);
    EXPECT_EQ(old["converged"], before["converged"]);
    EXPECT_NEAR(old["run_removal_rate_um3_s"].get<double>(),
                before["run_removal_rate_um3_s"].get<double>(),
                1e-9 * before["run_removal_rate_um3_s"].get<double>());
  }
}

TEST(RunCliSlow, KilledRunResumesToTheSameResult) {
  const std::string args =
      "--preset tiny --set process.max_steps=6 --set process.window_steps=3 "
      "--set process.period_us=0.5 --set output.vtk_every=0 --threads 1 --quiet";
  const fs::path ref = freshDir("resume-ref");
  ASSERT_EQ(runKerfCli("run " + args + " --out " + ref.string()).code, 0);

  const fs::path out = freshDir("resume-cut");
  const pid_t pid =
      startKerf({"run", "--preset", "tiny", "--set", "process.max_steps=6", "--set",
                 "process.window_steps=3", "--set", "process.period_us=0.5", "--set",
                 "output.vtk_every=0", "--threads", "1", "--quiet", "--out", out.string()});
  // Interrupt once three steps are on disk.
  for (int i = 0; i < 6000; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (fs::exists(out / "steps.csv") && kerf::output::CsvReader(out / "steps.csv").rowCount() >= 3)
      break;
  }
  kill(pid, SIGINT);
  EXPECT_EQ(kerf::platform::waitProcess(pid), 130);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  const CliResult r = runKerfCli("run --resume --threads 1 --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output();
  // Same bytes except the wall-clock columns.
  auto strip = [](const fs::path& f) {
    const kerf::output::CsvReader c(f);
    std::string s;
    for (const auto& col : c.columns()) {
      if (col == "wall_s") continue;
      for (const auto& v : c.strings(col)) s += v + ",";
      s += "\n";
    }
    return s;
  };
  for (const char* f :
       {"steps.csv", "partitions.csv", "events.csv", "profile.csv", "grains_end.csv"})
    EXPECT_EQ(strip(out / f), strip(ref / f)) << f;
  auto a = nlohmann::json::parse(kerf::platform::readFile(out / "summary.json"));
  auto b = nlohmann::json::parse(kerf::platform::readFile(ref / "summary.json"));
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  EXPECT_EQ(a.dump(), b.dump());
}

TEST(RunCliSlow, BranchContinuesASavedStateUnderChangedModelKeys) {
  // A sensitivity check from one saved state (kerf run --resume --branch): the branch takes
  // the new model key (an event threshold here: cheap, where a stiffer contact would need
  // more DEM steps) and records it in config.toml; a plain --resume of a changed config
  // and a branch that changes the grains are refused, leaving the run untouched.
  const std::string args =
      "--preset tiny --set process.max_steps=2 --set process.window_steps=2 --set "
      "output.vtk_every=0 "
      "--threads 1 --quiet";
  const fs::path out = freshDir("branch");
  ASSERT_EQ(runKerfCli("run " + args + " --out " + out.string()).code, 0);
  const std::string stepsBefore = kerf::platform::readFile(out / "steps.csv");
  const CliResult plain = runKerfCli("run --resume --out " + out.string() +
                                     " --set removal.critical_force_mN=0.2 --quiet");
  EXPECT_NE(plain.code, 0);
  EXPECT_NE(plain.output().find("another configuration"), std::string::npos) << plain.output();
  const CliResult grains = runKerfCli("run --resume --branch --out " + out.string() +
                                      " --set grains.count=100 --set process.max_steps=3 --quiet");
  EXPECT_NE(grains.code, 0);
  EXPECT_NE(grains.output().find("--branch may change only"), std::string::npos) << grains.output();
  EXPECT_EQ(kerf::platform::readFile(out / "steps.csv"), stepsBefore);
  const CliResult branch =
      runKerfCli("run --resume --branch --out " + out.string() +
                 " --set removal.critical_force_mN=0.2 --set process.max_steps=3"
                 " --set integrator.long_step_ratio=4 --set wire.inertia_length_mm=0.5 --quiet");
  ASSERT_EQ(branch.code, 0) << branch.output();
  const std::string branched = kerf::platform::readFile(out / "config.toml");
  EXPECT_NE(branched.find("critical_force_mN = 0.2"), std::string::npos);
  EXPECT_NE(branched.find("long_step_ratio = 4"), std::string::npos);
  EXPECT_NE(branched.find("inertia_length_mm = 0.5"), std::string::npos);
  const auto summary = nlohmann::json::parse(kerf::platform::readFile(out / "summary.json"));
  EXPECT_EQ(summary["steps"], 3);
  // The first two steps are the saved run's, bit for bit.
  EXPECT_EQ(kerf::platform::readFile(out / "steps.csv").substr(0, stepsBefore.size()), stepsBefore);
}

TEST(RunCliSlow, ReportRefusesAProfileThatDoesNotFitTheConfigsLayout) {
  // profile.csv with more vertices in its last block than the config's partitions (issue
  // a regression: the report read past a buffer and wrote nonsense): a clear error, a
  // non-zero exit, and the run's summary.json left as it was.
  const fs::path out = freshDir("report-bad-profile");
  ASSERT_EQ(runKerfCli(std::string("run ") + kShortRun + " --out " + out.string()).code, 0);
  const std::string summary = kerf::platform::readFile(out / "summary.json");
  std::string profile = kerf::platform::readFile(out / "profile.csv");
  const std::string lastRow = profile.substr(profile.rfind('\n', profile.size() - 2) + 1);
  std::ofstream(out / "profile.csv", std::ios::app) << lastRow;  // one vertex too many
  const CliResult r = runKerfCli("report " + out.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output().find("do not belong together"), std::string::npos) << r.output();
  EXPECT_EQ(kerf::platform::readFile(out / "summary.json"), summary);
}

namespace {
/// A short finished run: six steps, ended by max_steps.
const std::string kFinishedRun =
    "--preset tiny --set process.max_steps=6 --set process.min_steps=6 "
    "--set process.window_steps=2 --set process.period_us=1 --set output.vtk_every=0 "
    "--threads 1 --quiet";

nlohmann::json withoutWallTime(const fs::path& summary) {
  auto j = nlohmann::json::parse(kerf::platform::readFile(summary));
  j.erase("wall_time_s");
  return j;
}
}  // namespace

TEST(RunCliSlow, ResumingAFinishedRunKeepsItsResults) {
  // Regression: --resume of a run whose last step is checkpointed emptied
  // forces.csv (the force samples were not in the checkpoint), redrew Fig. 9 from nothing
  // and reset wall_time_s. A finished run is left as it is; one killed in its end phase
  // (before summary.json) gets the same end files back.
  const fs::path out = freshDir("resume-finished");
  ASSERT_EQ(runKerfCli("run " + kFinishedRun + " --out " + out.string()).code, 0);
  const std::string forces = kerf::platform::readFile(out / "forces.csv");
  const std::string summary = kerf::platform::readFile(out / "summary.json");
  const std::string grainsEnd = kerf::platform::readFile(out / "grains_end.csv");
  ASSERT_GT(kerf::output::CsvReader(out / "forces.csv").rowCount(), 0u)
      << "no force samples to keep";

  for (int again = 0; again < 2; ++again) {  // resuming twice changes nothing either
    const CliResult r = runKerfCli("run --resume --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output();
    EXPECT_NE(r.output().find("already finished"), std::string::npos) << r.output();
    EXPECT_EQ(kerf::platform::readFile(out / "forces.csv"), forces);
    EXPECT_EQ(kerf::platform::readFile(out / "summary.json"), summary);  // wall_time_s included
  }

  // Killed in the end phase: forces.csv cut, grains_end.csv and summary.json not yet written.
  fs::remove(out / "summary.json");
  fs::remove(out / "grains_end.csv");
  std::ofstream(out / "forces.csv") << forces.substr(0, forces.size() / 2);
  const CliResult r = runKerfCli("run --resume --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output();
  EXPECT_EQ(kerf::platform::readFile(out / "forces.csv"), forces);
  EXPECT_EQ(kerf::platform::readFile(out / "grains_end.csv"), grainsEnd);
  auto before = nlohmann::json::parse(summary);
  before.erase("wall_time_s");
  EXPECT_EQ(withoutWallTime(out / "summary.json"), before);
  // Regression: wall_time_s counts the start and every resume, not only the last (which ran no
  // step here): at least the steps' own wall times, as steps.csv records them.
  double stepsWall = 0.0;
  for (double w : kerf::output::CsvReader(out / "steps.csv").numbers("wall_s")) stepsWall += w;
  EXPECT_GE(nlohmann::json::parse(kerf::platform::readFile(out / "summary.json"))["wall_time_s"]
                .get<double>(),
            stepsWall);
}

namespace {
/// Takes the run directory's lock as a second kerf would (flock on DIR/kerf.lock) and writes
/// this process's pid into it; -1 when the lock is held elsewhere.
int holdRunLock(const fs::path& dir) {
  const int fd = ::open((dir / "kerf.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return -1;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  EXPECT_EQ(::pwrite(fd, pid.data(), pid.size(), 0), static_cast<ssize_t>(pid.size()));
  return fd;
}
}  // namespace

TEST(RunCliSlow, ARunDirectoryTakesOneRunAtATime) {
  // Regression: two `kerf run` (or --resume) on one --out both went ahead and
  // wrote every row twice. The directory is locked (flock); the second is refused with
  // exit 2, naming the holder's pid, and nothing in the directory changes.
  const std::string self = std::to_string(::getpid());
  {  // A fresh run into a directory another process holds.
    const fs::path out = freshDir("lock-fresh");
    fs::create_directories(out);
    const int fd = holdRunLock(out);
    ASSERT_GE(fd, 0);
    const CliResult r = runKerfCli(std::string("run ") + kShortRun + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << r.output();
    EXPECT_NE(r.output().find("pid " + self), std::string::npos) << r.output();
    EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator{}), 1);
    ::close(fd);
  }
  {  // --resume and report of a run directory another process holds.
    const fs::path out = freshDir("lock-resume");
    ASSERT_EQ(runKerfCli(std::string("run ") + kShortRun + " --out " + out.string()).code, 0);
    const std::string steps = kerf::platform::readFile(out / "steps.csv"),
                      summary = kerf::platform::readFile(out / "summary.json");
    const int fd = holdRunLock(out);
    ASSERT_GE(fd, 0);
    for (const std::string& cmd :
         {"run --resume --out " + out.string(), "report " + out.string()}) {
      const CliResult r = runKerfCli(cmd);
      EXPECT_EQ(r.code, 2) << cmd << "\n" << r.output();
      EXPECT_NE(r.output().find("pid " + self), std::string::npos) << cmd << "\n" << r.output();
    }
    EXPECT_EQ(kerf::platform::readFile(out / "steps.csv"), steps);
    EXPECT_EQ(kerf::platform::readFile(out / "summary.json"), summary);
    ::close(fd);
  }
  {  // Two real runs: the second is refused while the first runs; a kill -9 leaves no lock.
    const fs::path out = freshDir("lock-two-runs");
    const std::string o = out.string();
    const pid_t pid =
        startKerf({"run", "--preset", "tiny", "--set", "process.period_us=0.5", "--set",
                   "output.vtk_every=0", "--threads", "1", "--quiet", "--out", o});
    // Wait (at most 2 minutes) until its first step is on disk: it is past its start-up.
    for (int i = 0; i < 6000; ++i) {
      if (fs::exists(out / "steps.csv") &&
          kerf::output::CsvReader(out / "steps.csv").rowCount() >= 1)
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const CliResult r = runKerfCli("run --resume --quiet --out " + o);
    EXPECT_EQ(r.code, 2) << r.output();
    EXPECT_NE(r.output().find("pid " + std::to_string(pid)), std::string::npos) << r.output();
    kill(pid, SIGKILL);
    (void)kerf::platform::waitProcess(pid);
    const int fd = holdRunLock(out);
    EXPECT_GE(fd, 0) << "the lock must go with the process that held it";
    if (fd >= 0) ::close(fd);
  }
}

namespace {
/// Offsets (in the payload) of a few of a run checkpoint's values, found by reading it as
/// loadRunCheckpoint does: the step, the first grain id, the first grain's x position.
struct CheckpointOffsets {
  std::size_t step = 0, firstId = 0, firstX = 0;
};
CheckpointOffsets findOffsets(const std::string& file) {
  kerf::output::ArchiveReader r = kerf::output::parseCheckpoint(file);
  const std::size_t payload = file.size() - kerf::output::kCheckpointHeaderBytes;
  auto at = [&] { return payload - r.remaining(); };
  constexpr std::size_t kHeader = 6, kCount = 8;  // item header; vector length
  CheckpointOffsets o;
  r.expectTag("kerf-run");
  r.get<std::string>();
  o.step = at() + kHeader;
  r.get<int>();
  o.firstId = at() + kHeader + kCount;
  r.get<std::vector<std::uint32_t>>();  // id, shape
  r.get<std::vector<std::uint32_t>>();
  r.get<std::vector<std::uint8_t>>();  // material, shapeClass
  r.get<std::vector<std::uint8_t>>();
  for (int k = 0; k < 6; ++k) r.get<std::vector<double>>();  // mass ... dragRot
  r.get<std::vector<kerf::Vec3>>();                          // inertia
  o.firstX = at() + kHeader + kCount;
  return o;
}
/// `file` with the header's payload length and CRC made valid again (header layout in
/// kerf/output/checkpoint.hpp: length at byte 16, CRC at byte 24).
std::string resealed(std::string file) {
  const std::size_t h = kerf::output::kCheckpointHeaderBytes;
  const std::uint64_t length = file.size() - h;
  const std::uint32_t crc = kerf::output::crc32(file.data() + h, length);
  std::memcpy(file.data() + 16, &length, sizeof length);
  std::memcpy(file.data() + 24, &crc, sizeof crc);
  return file;
}
/// `file` with `bytes` written at payload offset `at`, resealed.
std::string patched(std::string file, std::size_t at, const void* bytes, std::size_t n) {
  std::memcpy(file.data() + kerf::output::kCheckpointHeaderBytes + at, bytes, n);
  return resealed(std::move(file));
}
}  // namespace

TEST(RunCliSlow, ResumeRefusesACheckpointWithImpossibleContents) {
  // Regression: a checkpoint with a valid CRC but impossible contents was trusted
  // (a negative step cut every CSV and exited 0; a grain index out of range crashed).
  // Every field is checked on load; the run's files are left as they are.
  const fs::path out = freshDir("resume-impossible");
  const std::string args =
      "--preset tiny --set process.max_steps=3 --set process.window_steps=2 "
      "--set process.period_us=0.5 --set output.vtk_every=0 --threads 1 --quiet";
  ASSERT_EQ(runKerfCli("run " + args + " --out " + out.string()).code, 0);
  fs::remove(out / "summary.json");  // as if killed in the end phase: a resume has work to do
  const fs::path ck = out / "checkpoint.kerf";
  const std::string good = kerf::platform::readFile(ck);
  const CheckpointOffsets at = findOffsets(good);
  std::map<std::string, std::string> csv;
  for (const char* f : {"steps.csv", "partitions.csv", "events.csv", "profile.csv", "forces.csv"})
    csv[f] = kerf::platform::readFile(out / f);

  const int negative = -1, ahead = 7;
  const std::uint32_t badId = 0xFFFFFFF0u;
  const double nan = std::nan("");
  struct Case {
    const char* what;
    std::size_t at;
    const void* bytes;
    std::size_t n;
    const char* mention;
  };
  const std::vector<Case> cases{
      {"negative step", at.step, &negative, sizeof negative, "step"},
      {"step ahead of its records", at.step, &ahead, sizeof ahead, "step"},
      {"grain id out of range", at.firstId, &badId, sizeof badId, "id"},
      {"NaN position", at.firstX, &nan, sizeof nan, "finite"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    std::ofstream(ck, std::ios::binary) << patched(good, c.at, c.bytes, c.n);
    const CliResult r = runKerfCli("run --resume --quiet --out " + out.string());
    EXPECT_EQ(r.code, 2) << r.output();  // bad input (the exit-code rule), was 1
    EXPECT_NE(r.output().find("impossible state"), std::string::npos) << r.output();
    EXPECT_NE(r.output().find(c.mention), std::string::npos) << r.output();
    for (const auto& [f, text] : csv) EXPECT_EQ(kerf::platform::readFile(out / f), text) << f;
    EXPECT_FALSE(fs::exists(out / "summary.json"));
  }
  // Bytes after the last section (a reader that reads less than was written): refused.
  {
    // One more item: an empty section tag (kind 4, type char, size 1, length 0).
    const std::string tag("\x04\x0c\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00", 14);
    std::ofstream(ck, std::ios::binary) << resealed(good + tag);
    const CliResult r = runKerfCli("run --resume --quiet --out " + out.string());
    EXPECT_NE(r.code, 0) << r.output();
    for (const auto& [f, text] : csv) EXPECT_EQ(kerf::platform::readFile(out / f), text) << f;
  }
  // The checkpoint as written resumes (here: only the end phase is left).
  std::ofstream(ck, std::ios::binary) << good;
  const CliResult r = runKerfCli("run --resume --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output();
  EXPECT_EQ(kerf::platform::readFile(out / "steps.csv"), csv["steps.csv"]);
  EXPECT_EQ(kerf::platform::readFile(out / "forces.csv"), csv["forces.csv"]);
}

TEST(RunCli, ATimeStepThatCannotRunIsBadInput) {
  // Regression: the DEM steps per period overflowed an int ("-2147483648 DEM steps
  // per process step", nothing simulated, exit 0), and a dt of inf gave 0 DEM steps. Either
  // exit 2 naming the keys, with no outputs, or a run with a finite dt and >= 1 DEM step.
  struct Case {
    std::string sets;
    std::vector<std::string> mustMention;
  };
  const std::vector<Case> refused{
      {"--set contact.dt_s=1e-16 --set process.period_us=1e4",
       {"contact.dt_s", "1e-16", "period_us"}},
      // Beyond the key's range (every numeric key is bounded).
      {"--set contact.stiffness_scale=1e300", {"contact.stiffness_scale", "1e+300", "allowed"}},
  };
  for (const Case& c : refused) {
    const fs::path out = freshDir("dt-refused");
    const CliResult r =
        runKerfCli("run --preset tiny " + c.sets + " --quiet --out " + out.string());
    EXPECT_EQ(r.code, 2) << c.sets << "\n" << r.output();
    for (const std::string& word : c.mustMention)
      EXPECT_NE(r.output().find(word), std::string::npos) << c.sets << ": " << r.output();
    EXPECT_FALSE(fs::exists(out)) << "bad input must not create outputs";
  }
  // Contacts so soft that the stability limit is far above the period: refused, or run
  // with one DEM step per period of finite length.
  const fs::path out = freshDir("dt-soft");
  const CliResult r = runKerfCli(
      "run --preset tiny --set contact.stiffness_scale=1e-300 --set process.max_steps=2 "
      "--set process.window_steps=2 --set output.vtk_every=0 --threads 1 --quiet --out " +
      out.string());
  if (r.code == 2) {
    EXPECT_NE(r.output().find("contact.stiffness_scale"), std::string::npos) << r.output();
  } else {
    ASSERT_EQ(r.code, 0) << r.output();
    const auto j = nlohmann::json::parse(kerf::platform::readFile(out / "summary.json"));
    EXPECT_GE(j["dem_steps_per_period"].get<int>(), 1);
    EXPECT_TRUE(std::isfinite(j["time_step_s"].get<double>()));
  }
}

TEST(RunCli, SizesThatCannotFitInMemoryAreRefusedUpFront) {
  // Regression: sizes at 2^31 - 1 grew memory until std::bad_alloc or the OOM
  // killer. Each is refused with exit 2 naming the key, before anything is allocated; so
  // is a combination of allowed sizes whose estimate exceeds any machine (10^7 steps x
  // 20017 partitions x 40 bytes of partition records: 8 TB).
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--set grains.count=2147483647", "grains.count"},
      {"--set wire.sides=2147483647", "wire.sides"},
      {"--set ingot.front_partitions=2147483647", "ingot.front_partitions"},
      {"--set ingot.flank_partitions=2147483647", "ingot.flank_partitions"},
      {"--set ingot.elements_along_wire=2147483647", "ingot.elements_along_wire"},
      {"--set output.force_samples=2147483647", "output.force_samples"},
      {"--set process.max_steps=10000000 --set ingot.front_partitions=10000 "
       "--set ingot.flank_partitions=5000",
       "process.max_steps"},
  };
  for (const auto& [sets, key] : cases) {
    const fs::path out = freshDir("too-big");
    const CliResult r = runKerfCli("run --preset tiny " + sets + " --quiet --out " + out.string());
    EXPECT_EQ(r.code, 2) << sets << "\n" << r.output();
    EXPECT_NE(r.output().find(key), std::string::npos) << sets << ": " << r.output();
    EXPECT_FALSE(fs::exists(out)) << "bad input must not create outputs";
  }
}

TEST(RunCliSlow, ReportAndResumeRefuseTablesThatAreCutOrInconsistent) {
  // Regression: `kerf report` overwrote a good summary.json from truncated or
  // inconsistent CSV files (rows cut at a line boundary, header only, a `nan` cell), and
  // --resume accepted a steps.csv with rows missing before the checkpoint. The rows are
  // checked against the steps (and the summary they would replace); nothing is changed.
  const fs::path out = freshDir("report-cut");
  ASSERT_EQ(runKerfCli(std::string("run ") + kShortRun + " --out " + out.string()).code, 0);
  std::map<std::string, std::string> files;
  for (const char* f : {"steps.csv", "partitions.csv", "events.csv", "profile.csv", "summary.json"})
    files[f] = kerf::platform::readFile(out / f);
  auto lines = [](const std::string& text, std::size_t keep) {  // the first `keep` lines
    std::size_t at = 0;
    for (std::size_t k = 0; k < keep; ++k) at = text.find('\n', at) + 1;
    return text.substr(0, at);
  };
  const std::string steps = files["steps.csv"], parts = files["partitions.csv"];
  const std::string nanRow = [&] {  // the first partition row with its rate as `nan`
    std::string p = parts;
    const std::size_t row = p.find('\n') + 1;
    std::size_t c = row;
    for (int k = 0; k < 3; ++k) c = p.find(',', c) + 1;  // step,partition,angle_deg,rate
    p.replace(c, p.find(',', c) - c, "nan");
    return p;
  }();
  const std::vector<std::pair<std::string, std::string>> bad{
      {"steps.csv", lines(steps, 3)},                    // cut after two steps
      {"steps.csv", lines(steps, 1)},                    // header only
      {"partitions.csv", nanRow},                        // a nan cell
      {"partitions.csv", lines(parts, 1 + 41 * 4 - 1)},  // a row short
      {"events.csv", lines(files["events.csv"], 1)},     // events that steps.csv counts gone
  };
  for (const auto& [file, text] : bad) {
    if (file == "events.csv" && text == files["events.csv"]) continue;  // no events to lose
    SCOPED_TRACE(file + ":\n" + text.substr(0, 300));
    std::ofstream(out / file) << text;
    const CliResult r = runKerfCli("report " + out.string());
    EXPECT_NE(r.code, 0) << r.output();
    EXPECT_EQ(kerf::platform::readFile(out / "summary.json"), files["summary.json"]);
    std::ofstream(out / file) << files[file];
  }
  // --resume with a step's row missing before the checkpoint (as if killed in its end phase).
  fs::remove(out / "summary.json");
  std::string gap = lines(steps, 2) + steps.substr(lines(steps, 3).size());
  std::ofstream(out / "steps.csv") << gap;
  const CliResult r = runKerfCli("run --resume --quiet --out " + out.string());
  EXPECT_NE(r.code, 0) << r.output();
  EXPECT_NE(r.output().find("steps.csv"), std::string::npos) << r.output();
  EXPECT_EQ(kerf::platform::readFile(out / "steps.csv"), gap);
  EXPECT_EQ(kerf::platform::readFile(out / "partitions.csv"), parts);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}
