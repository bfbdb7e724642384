// `kerf run` and `kerf report` end to end through the real executable (issue 5).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "kerf/io/python.hpp"
#include "kerf/io/table.hpp"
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
    const CommandResult r = runKerf("run " + c.args + " --out " + out.string());
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.output;
    for (const std::string& word : c.mustMention)
      EXPECT_NE(r.output.find(word), std::string::npos) << c.args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << "bad input must not create outputs";
  }
}

TEST(RunCli, ExistingOutputDirectoryIsLeftUntouched) {
  const fs::path out = freshDir("existing");
  fs::create_directories(out);
  { std::ofstream(out / "precious.txt") << "keep me"; }
  const CommandResult r = runKerf(std::string("run ") + kShortRun + " --out " + out.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_EQ(slurp(out / "precious.txt"), "keep me");
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator{}), 1);
}

TEST(RunCli, ShortRunWritesOutputsThatParse) {
  const fs::path out = freshDir("short");
  const CommandResult r = runKerf(std::string("run ") + kShortRun + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // CSV with units in the headers, one row per step.
  const kerf::io::CsvReader steps(out / "steps.csv");
  EXPECT_EQ(steps.rowCount(), 4u);
  EXPECT_TRUE(steps.hasColumn("kerf_width_um"));
  for (double w : steps.numbers("kerf_width_um")) EXPECT_GT(w, 140.0);  // wider than the wire
  const kerf::io::CsvReader parts(out / "partitions.csv");
  EXPECT_EQ(parts.rowCount(), 4u * 41u);
  EXPECT_TRUE(kerf::io::CsvReader(out / "events.csv").hasColumn("max_force_mN"));
  // JSON summary with the contract's fields.
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  for (const char* k :
       {"sawing_rate_um_s", "rate_per_wire_speed", "kerf_width_um", "crack_width_um", "converged",
        "steps", "grains_lost", "wall_time_s", "deviations"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["steps"].get<int>(), 4);
  EXPECT_FALSE(j["deviations"].empty());
  EXPECT_GE(j["crack_width_um"].get<double>(), j["kerf_width_um"].get<double>());
  // VTK through the real VTK reader.
  const std::string py = kerf::io::findPython({"vtk"});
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
  const auto res = kerf::io::runProcess({py, "-c", script, out.string()});
  EXPECT_EQ(res.exitCode, 0) << res.out << res.err;
  EXPECT_NE(res.out.find("ok"), std::string::npos);
  // PNG figures: signature and a plausible size from the IHDR chunk.
  for (const char* png : {"fig05_cross_section.png", "fig06_kerf_width.png",
                          "fig07_partition_rates.png", "fig09_normal_forces.png"}) {
    const std::string bytes = slurp(out / "figures" / png);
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

TEST(RunCli, ReportReproducesTheSummary) {
  // Two runs: the short one ends at max_steps; the second stops as stationary (a tolerance
  // of 100 % over a 2-step window: the first window in which a step removed material; the
  // front may lag the wire by up to 2x the feed, since a tiny run is still crossing its
  // initial gap), so the report must also rebuild the stop rule's inputs (which steps
  // moved, the feed, the apex distance, the wire on the ingot).
  const std::string stationary =
      std::string("--preset tiny --set process.max_steps=12 ") +
      "--set process.window_steps=2 --set process.stationary_tolerance=1 " +
      "--set process.max_front_lag_fraction=2 " + "--set output.vtk_every=0 --threads 1 --quiet";
  for (const std::string& args : {std::string(kShortRun), stationary}) {
    SCOPED_TRACE(args);
    const fs::path out = freshDir("report");
    ASSERT_EQ(runKerf("run " + args + " --out " + out.string()).exitCode, 0);
    const auto before = nlohmann::json::parse(slurp(out / "summary.json"));
    fs::remove_all(out / "figures");
    const CommandResult r = runKerf("report " + out.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const auto after = nlohmann::json::parse(slurp(out / "summary.json"));
    // The CSV files store um and mN: converting back to SI rounds in the last bit, hence 1e-12.
    for (const char* k : {"sawing_rate_um_s", "rate_per_wire_speed", "kerf_width_um",
                          "crack_width_um", "front_mean_rate_um_s", "max_event_force_mN"})
      EXPECT_NEAR(after[k].get<double>(), before[k].get<double>(),
                  1e-12 * (1.0 + std::abs(before[k].get<double>())))
          << k;
    EXPECT_EQ(after["converged"], before["converged"]);
    EXPECT_EQ(after["stop_reason"], before["stop_reason"]);
    for (const char* k :
         {"feed_rate_um_s", "time_weighted_sawing_rate_um_s", "window_wire_load_share"})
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
    ASSERT_EQ(runKerf("report " + out.string()).exitCode, 0);
    const auto old = nlohmann::json::parse(slurp(out / "summary.json"));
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

TEST(RunCli, KilledRunResumesToTheSameResult) {
  const std::string args =
      "--preset tiny --set process.max_steps=6 --set process.window_steps=3 "
      "--set process.period_us=0.5 --set output.vtk_every=0 --threads 1 --quiet";
  const fs::path ref = freshDir("resume-ref");
  ASSERT_EQ(runKerf("run " + args + " --out " + ref.string()).exitCode, 0);

  const fs::path out = freshDir("resume-cut");
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string o = out.string();
    execl(KERF_EXE, KERF_EXE, "run", "--preset", "tiny", "--set", "process.max_steps=6", "--set",
          "process.window_steps=3", "--set", "process.period_us=0.5", "--set", "output.vtk_every=0",
          "--threads", "1", "--quiet", "--out", o.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Interrupt once three steps are on disk.
  for (int i = 0; i < 6000; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (fs::exists(out / "steps.csv") && kerf::io::CsvReader(out / "steps.csv").rowCount() >= 3)
      break;
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  const CommandResult r = runKerf("run --resume --threads 1 --quiet --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // Same bytes except the wall-clock columns.
  auto strip = [](const fs::path& f) {
    const kerf::io::CsvReader c(f);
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
  auto a = nlohmann::json::parse(slurp(out / "summary.json"));
  auto b = nlohmann::json::parse(slurp(ref / "summary.json"));
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  EXPECT_EQ(a.dump(), b.dump());
}

TEST(RunCli, BranchContinuesASavedStateUnderChangedModelKeys) {
  // A sensitivity check from one saved state (kerf run --resume --branch): the branch takes
  // the new model key (an event threshold here: cheap, where a stiffer contact would need
  // more DEM steps) and records it in config.toml; a plain --resume of a changed config
  // and a branch that changes the grains are refused, leaving the run untouched.
  const std::string args =
      "--preset tiny --set process.max_steps=2 --set process.window_steps=2 --set "
      "output.vtk_every=0 "
      "--threads 1 --quiet";
  const fs::path out = freshDir("branch");
  ASSERT_EQ(runKerf("run " + args + " --out " + out.string()).exitCode, 0);
  const std::string stepsBefore = slurp(out / "steps.csv");
  const CommandResult plain = runKerf("run --resume --out " + out.string() +
                                      " --set removal.critical_force_mN=0.2 --quiet");
  EXPECT_NE(plain.exitCode, 0);
  EXPECT_NE(plain.output.find("another configuration"), std::string::npos) << plain.output;
  const CommandResult grains = runKerf("run --resume --branch --out " + out.string() +
                                       " --set grains.count=100 --set process.max_steps=3 --quiet");
  EXPECT_NE(grains.exitCode, 0);
  EXPECT_NE(grains.output.find("--branch may change only"), std::string::npos) << grains.output;
  EXPECT_EQ(slurp(out / "steps.csv"), stepsBefore);
  const CommandResult branch =
      runKerf("run --resume --branch --out " + out.string() +
              " --set removal.critical_force_mN=0.2 --set process.max_steps=3 --quiet");
  ASSERT_EQ(branch.exitCode, 0) << branch.output;
  EXPECT_NE(slurp(out / "config.toml").find("critical_force_mN = 0.2"), std::string::npos);
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["steps"], 3);
  // The first two steps are the saved run's, bit for bit.
  EXPECT_EQ(slurp(out / "steps.csv").substr(0, stepsBefore.size()), stepsBefore);
}

TEST(RunCli, ReportRefusesAProfileThatDoesNotFitTheConfigsLayout) {
  // profile.csv with more vertices in its last block than the config's partitions (issue
  // 12, defect 5: the report read past a buffer and wrote nonsense): a clear error, a
  // non-zero exit, and the run's summary.json left as it was.
  const fs::path out = freshDir("report-bad-profile");
  ASSERT_EQ(runKerf(std::string("run ") + kShortRun + " --out " + out.string()).exitCode, 0);
  const std::string summary = slurp(out / "summary.json");
  std::string profile = slurp(out / "profile.csv");
  const std::string lastRow = profile.substr(profile.rfind('\n', profile.size() - 2) + 1);
  std::ofstream(out / "profile.csv", std::ios::app) << lastRow;  // one vertex too many
  const CommandResult r = runKerf("report " + out.string());
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("do not belong together"), std::string::npos) << r.output;
  EXPECT_EQ(slurp(out / "summary.json"), summary);
}
