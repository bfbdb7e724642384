// `kerf bench` run as a user runs it: each scene runs a few steps at a tiny size
// and reports grain-steps/s, contacts per grain and the split per phase in its JSON line;
// bad options exit with 2 and name the option and what is allowed. No speed is asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "common/kerf_cli.hpp"
#include "common/temp_dir.hpp"
#include "kerf/platform/files.hpp"

namespace {

using Result = ::kerf::testing::CliResult;
Result runKerf(const std::string& args) {
  return ::kerf::testing::runKerfCli(args);
}

// The fields every scene reports, with the relations that hold whatever the machine.
// Golden state_hash values of the scenes as the tests below run them: a value that changes
// means that the DEM's results changed (the sawing scene is the process's DEM period, the
// box a bare world of the preset's contact model). A change of them must be meant, and
// explained in its commit, with the new values copied from the failure's message. (The bytes
// hold for this compiler and libm, as in DeterminismGolden.)
constexpr const char* kSawingGolden = "c35d7fb1cdc56586";  // tiny, --warmup 50 --steps 5
// The box takes quick's contact model, carried geometry included (with the exact kernel,
// --set contact.geometry_refresh_steps=1, the box gives dc854a38e350e3b9 and 0930e5c8aee0451e).
constexpr const char* kBoxGolden = "8a59ea9798612401";          // 40 grains, --warmup 20000
constexpr const char* kSawingCurveGolden = "2970e2e3f3679694";  // tiny, --warmup 50, 2 x 5
constexpr const char* kBoxCurveGolden = "5c0333dc7db01d6e";     // 40 grains, --warmup 2000

nlohmann::json checkedJson(const Result& r, const std::string& scene, int steps) {
  EXPECT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // one JSON line on stdout
  EXPECT_EQ(j.at("scene"), scene);
  EXPECT_EQ(j.at("steps"), steps);
  EXPECT_GT(j.at("grains").get<double>(), 0.0);
  EXPECT_GT(j.at("grain_steps_per_s").get<double>(), 0.0);
  EXPECT_NEAR(j.at("grain_steps_per_s").get<double>(),
              j.at("steps_per_s").get<double>() * j.at("grains").get<double>(),
              1e-9 * j.at("grain_steps_per_s").get<double>());  // rounding only
  EXPECT_GE(j.at("contacts_per_grain").get<double>(), 0.0);
  EXPECT_NEAR(j.at("contacts_per_grain").get<double>() * j.at("grains").get<double>(),
              j.at("contacts_per_step").get<double>(),
              1e-9 * j.at("contacts_per_step").get<double>() + 1e-12);
  EXPECT_GE(j.at("coordination_number").get<double>(), 0.0);
  EXPECT_GT(j.at("time_step_s").get<double>(), 0.0);
  // The phases are intervals inside the timed steps: together no longer than the total.
  const auto& s = j.at("seconds");
  double phases = 0.0;
  for (const char* k : {"neighbour", "narrow", "forces", "integrate"}) {
    EXPECT_GE(s.at(k).get<double>(), 0.0) << k;
    phases += s.at(k).get<double>();
  }
  EXPECT_GT(s.at("total").get<double>(), 0.0);
  EXPECT_LE(phases, s.at("total").get<double>());
  // A share of the timed grain-steps (integrator.long_step_ratio; 0 when it is 1).
  EXPECT_GE(j.at("long_step_share").get<double>(), 0.0);
  EXPECT_LE(j.at("long_step_share").get<double>(), 1.0);
  // A share of the contact evaluations (contact.geometry_refresh_steps; 1 when it is 1).
  EXPECT_GT(j.at("exact_contact_share").get<double>(), 0.0);
  EXPECT_LE(j.at("exact_contact_share").get<double>(), 1.0);
  return j;
}

}  // namespace

TEST(BenchCommandSlow, ChannelSceneReportsRateContactsAndPhases) {
  const Result r = runKerf(
      "bench --scene channel --grains 120 --steps 5 --repeat 3 --warmup 300 --threads 1 --json");
  const nlohmann::json j = checkedJson(r, "channel", 5);
  EXPECT_EQ(j.at("grains"), 120);
  EXPECT_EQ(j.at("preset"), "quick");  // the embedded default's contact model
  // Three timed rounds after one warm-up: steps/s is their median.
  std::vector<double> rounds = j.at("round_steps_per_s").get<std::vector<double>>();
  ASSERT_EQ(rounds.size(), 3u);
  std::sort(rounds.begin(), rounds.end());
  EXPECT_EQ(j.at("steps_per_s").get<double>(), rounds[1]);
}

TEST(BenchCommandSlow, StateHashIsTheSameOnOneAndTwoThreadsAndFollowsTheState) {
  // state_hash: the grains' state after the timed steps, as 16 hex digits. The same on 1 and
  // 2 threads (results are bitwise independent of the thread count); one more timed step
  // moves the grains and changes it.
  auto hashOf = [](int threads, int steps) {
    const Result r =
        runKerf("bench --scene channel --grains 120 --steps " + std::to_string(steps) +
                " --repeat 1 --warmup 300 --threads " + std::to_string(threads) + " --json");
    const nlohmann::json j = checkedJson(r, "channel", steps);
    return j.at("state_hash").get<std::string>();
  };
  const std::string one = hashOf(1, 5), two = hashOf(2, 5);
  ASSERT_EQ(one.size(), 16u);
  EXPECT_EQ(one.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(one, two);
  EXPECT_NE(hashOf(1, 6), one);
}

TEST(BenchCommandSlow, SawingSceneClosesTheGapBeforeTiming) {
  // tiny's wire starts 12 um from the front; the approach ends when the wire has stalled
  // on the grains, which then carry its load: the gap is narrower than at the start (by
  // more than the 1 um of placement margins and chord sag) and grains touch.
  const Result r =
      runKerf("bench --scene sawing --preset tiny --steps 5 --warmup 50 --threads 1 --json");
  const nlohmann::json j = checkedJson(r, "sawing", 5);
  EXPECT_EQ(j.at("preset"), "tiny");
  EXPECT_EQ(j.at("grains"), 120);  // the preset's grains
  EXPECT_EQ(j.at("state_hash"), kSawingGolden);
  const auto& s = j.at("setup");
  EXPECT_GT(s.at("approach_steps").get<double>(), 0.0);
  EXPECT_LT(s.at("wire_gap_after_approach_um").get<double>(),
            s.at("initial_wire_gap_um").get<double>() - 1.0);
  EXPECT_GT(j.at("contacts_per_grain").get<double>(), 0.0);
}

TEST(BenchCommandSlow, BoxScenePoursAndSettlesTheGrains) {
  // 40 grains fall onto the floor and each other during the warm-up: afterwards they rest
  // in a bed, nearly every grain touching a neighbour or a wall, and what kinetic energy is
  // left is a small fraction of the work gravity does over one grain diameter.
  const Result r =
      runKerf("bench --scene box --grains 40 --steps 5 --warmup 20000 --threads 1 --json");
  const nlohmann::json j = checkedJson(r, "box", 5);
  EXPECT_EQ(j.at("grains"), 40);
  EXPECT_EQ(j.at("state_hash"), kBoxGolden);
  EXPECT_GT(j.at("coordination_number").get<double>(), 2.0);
  EXPECT_LT(j.at("setup").at("kinetic_energy_per_m_g_d50").get<double>(), 0.1);
}

TEST(BenchCommandSlow, ThreadCurveTimesEveryCountFromTheSameState) {
  // --thread-curve: the scene prepared once, its state kept, every count timed from it in a
  // fresh scene. So the counts see the same contacts and end in the same state; a count
  // that went on from where the one before it stopped would not (the third row, one thread
  // again, checks that). Both ways a scene is kept: a process (sawing) and a bare world (box).
  const std::pair<std::string, std::string> scenes[] = {
      {"sawing --preset tiny --warmup 50", kSawingCurveGolden},
      {"box --grains 40 --warmup 2000", kBoxCurveGolden}};
  for (const auto& [scene, golden] : scenes) {
    const Result r =
        runKerf("bench --scene " + scene + " --steps 5 --repeat 2 --thread-curve 1,2,1 --json");
    ASSERT_EQ(r.code, 0) << scene << "\n" << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("steps"), 5);
    EXPECT_TRUE(j.at("same_state_hash").get<bool>()) << scene;
    const auto& rows = j.at("thread_curve");
    ASSERT_EQ(rows.size(), 3u) << scene;
    const double grains = j.at("grains").get<double>();
    const double base = rows[0].at("steps_per_s").get<double>();
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto& row = rows[k];
      EXPECT_EQ(row.at("threads"), k == 1 ? 2 : 1);
      EXPECT_EQ(row.at("state_hash"), golden) << scene << " row " << k;
      EXPECT_EQ(row.at("contacts_per_step"), rows[0].at("contacts_per_step")) << scene;
      EXPECT_EQ(row.at("round_steps_per_s").size(), 2u);
      EXPECT_NEAR(row.at("grain_steps_per_s").get<double>(),
                  row.at("steps_per_s").get<double>() * grains,
                  1e-9 * row.at("grain_steps_per_s").get<double>());  // rounding only
      EXPECT_NEAR(row.at("speedup").get<double>(), row.at("steps_per_s").get<double>() / base,
                  1e-12);  // rounding only
    }
    EXPECT_GT(rows[0].at("contacts_per_step").get<double>(), 0.0) << scene;
  }
}

TEST(BenchCommand, ThreadCurveRefusesCountsBelowOneAndTakesNoThreads) {
  const Result zero = runKerf("bench --thread-curve 1,0 --steps 1 --warmup 0");
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.err.find("--thread-curve: 0 is out of range; allowed: an integer from 1"),
            std::string::npos)
      << zero.err;
  const Result both = runKerf("bench --thread-curve 1,2 --threads 2 --steps 1 --warmup 0");
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("excludes"), std::string::npos) << both.err;
  EXPECT_TRUE(zero.out.empty() && both.out.empty());
}

TEST(BenchCommand, BadOptionsExitWithTwoAndSayWhatIsAllowed) {
  struct Case {
    std::string args, mustContain;
  };
  const Case cases[] = {
      {"--scene bogus", "--scene 'bogus': unknown scene; allowed: channel, sawing, box"},
      {"--scene sawing --preset bogus", "--preset 'bogus': unknown preset; allowed: paper, quick"},
      {"--scene sawing --grains 100", "--grains applies to --scene channel and box"},
      {"--scene box --pressure 1", "--pressure applies to --scene channel only"},
      {"--scene channel --gravity 10", "--gravity applies to --scene box only"},
      {"--scene box --set contact.bogus=1", "contact.bogus"},
      // NaN passed the range check and ended as a "blow-up" (exit 1).
      {"--scene sawing --preset tiny --approach-boost nan",
       "--approach-boost: nan is out of range"},
  };
  for (const Case& c : cases) {
    const Result r = runKerf("bench " + c.args + " --steps 1 --warmup 0 --threads 1");
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.mustContain), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
}

TEST(BenchCommand, TooManyGrainsForTheMemoryAreRefusedUpFrontNamingGrains) {
  // --grains had no memory check: under a 250 MB address-space cap 60000 grains set up for
  // seconds, then failed with std::bad_alloc naming `kerf run`'s keys. Refused at once,
  // naming --grains; a scene that fits says what it sets up before it starts.
  const Result big = ::kerf::testing::runKerfCli(
      "bench --scene channel --grains 60000 --steps 1 --warmup 0 --threads 1", "ulimit -v 250000;");
  EXPECT_EQ(big.code, 2) << big.err;
  EXPECT_NE(big.err.find("--grains 60000:"), std::string::npos) << big.err;
  EXPECT_NE(big.err.find("lower --grains"), std::string::npos) << big.err;
  EXPECT_TRUE(big.out.empty()) << big.out;
  const Result small =
      runKerf("bench --scene channel --grains 20 --steps 1 --warmup 0 --threads 1");
  EXPECT_EQ(small.code, 0) << small.err;
  EXPECT_NE(small.err.find("kerf bench: setting up the channel scene (20 grains)"),
            std::string::npos)
      << small.err;
}

// With long steps (integrator.long_step_ratio = 50: the warm-up's 300 steps end a block, so
// the timed steps lie in one) the channel's grains out of reach take them: the share is
// reported, above zero, and the state is still the same on one and two threads. Without them
// the share is zero.
TEST(BenchCommandSlow, LongStepShareIsReportedAndTheStateStaysThreadIndependent) {
  auto run = [](int threads, int ratio) {
    const Result r = runKerf(
        "bench --scene channel --grains 120 --steps 20 --repeat 1 --warmup "
        "300 --threads " +
        std::to_string(threads) +
        " --json --set integrator.long_step_ratio=" + std::to_string(ratio));
    return checkedJson(r, "channel", 20);
  };
  const nlohmann::json one = run(1, 50), two = run(2, 50), off = run(1, 1);
  EXPECT_GT(one.at("long_step_share").get<double>(), 0.0);
  EXPECT_EQ(one.at("long_step_share"), two.at("long_step_share"));
  EXPECT_EQ(one.at("state_hash"), two.at("state_hash"));
  EXPECT_EQ(off.at("long_step_share").get<double>(), 0.0);
  EXPECT_NE(off.at("state_hash"), one.at("state_hash"));
}

// Carried contact geometry (contact.geometry_refresh_steps = 10) in the channel, packed by
// the default warm-up (31 contacts a step at 120 grains): part of the contacts carried, the state
// the same on one and two threads, and the force check (contact.geometry_check) reports their
// errors without changing the state. Without it every contact is exact.
TEST(BenchCommandSlow, CarriedGeometryIsReportedAndTheStateStaysThreadIndependent) {
  auto run = [](int threads, int refresh, bool check) {
    const Result r = runKerf(
        "bench --scene channel --grains 120 --steps 20 --repeat 1 --warmup 20000 --threads " +
        std::to_string(threads) + " --json --set contact.geometry_refresh_steps=" +
        std::to_string(refresh) + " --set contact.geometry_check=" + (check ? "true" : "false"));
    return checkedJson(r, "channel", 20);
  };
  const nlohmann::json one = run(1, 10, true), two = run(2, 10, false), off = run(1, 1, false);
  EXPECT_LT(one.at("exact_contact_share").get<double>(), 1.0);
  EXPECT_EQ(one.at("exact_contact_share"), two.at("exact_contact_share"));
  EXPECT_EQ(one.at("state_hash"), two.at("state_hash"));
  const auto& err = one.at("carried_force_error");
  EXPECT_GT(err.at("contacts").get<double>(), 0.0);
  // The channel's largest error at these settings is 1.6e-2 over 500 grains
  // (bench/README.md): a tenth bounds it with room.
  EXPECT_LE(err.at("largest").get<double>(), 0.1);
  EXPECT_LE(err.at("median").get<double>(), err.at("largest").get<double>());
  EXPECT_EQ(two.at("carried_force_error").at("contacts").get<double>(), 0.0);
  EXPECT_EQ(off.at("exact_contact_share").get<double>(), 1.0);
  EXPECT_NE(off.at("state_hash"), one.at("state_hash"));
}

namespace {
class BenchFromRunSlow : public ::kerf::testing::TempDirTest {
 protected:
  BenchFromRunSlow() : TempDirTest("bench-from") {}
};

// The last row of a run's steps.csv as column -> text.
std::map<std::string, std::string> lastStepRow(const std::filesystem::path& dir) {
  std::istringstream in(::kerf::platform::readFile(dir / "steps.csv"));
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::map<std::string, std::string> row;
  std::istringstream h(header), v(last);
  std::string name, value;
  while (std::getline(h, name, ',') && std::getline(v, value, ',')) row[name] = value;
  return row;
}
}  // namespace

TEST_F(BenchFromRunSlow, TimesTheRunsSavedStateUnderItsConfigAndRefusesWhatDoesNotFit) {
  // --from DIR: the scene is the run's own state at its checkpoint (its grains in the zone
  // and the wire where steps.csv's last row has them), under the run's config; --set on
  // top as a branch allows, and keys that shape the state are refused as a branch
  // refuses them.
  const std::filesystem::path run = dir_ / "run";
  const Result made = runKerf(
      "run --preset tiny --set process.max_steps=3 --set process.window_steps=2 "
      "--set output.vtk_every=0 --threads 1 --quiet --out " +
      run.string());
  ASSERT_EQ(made.code, 0) << made.err;
  const auto last = lastStepRow(run);
  const std::string from = " --from " + run.string() + " --steps 5 --threads 1 --json";
  const Result r = runKerf("bench --scene sawing" + from);
  const nlohmann::json j = checkedJson(r, "sawing", 5);
  const nlohmann::json& setup = j.at("setup");
  EXPECT_EQ(setup.at("from_step"), 3);
  EXPECT_EQ(j.at("warmup"), 0);  // the next process step as it starts
  EXPECT_EQ(setup.at("grains_in_zone").get<int>(), std::stoi(last.at("grains_in_zone")));
  EXPECT_EQ(j.at("grains").get<double>(), std::stod(last.at("grains_in_zone")));
  // The distance the process recorded at that step, from the same state (the profile
  // recentred on the wire); steps.csv and the JSON keep a double's round-trip digits.
  EXPECT_EQ(setup.at("wire_gap_at_checkpoint_um").get<double>(), std::stod(last.at("wire_gap_um")));
  // The same state twice, and on two threads: the same bytes.
  EXPECT_EQ(checkedJson(runKerf("bench --scene sawing --from " + run.string() +
                                " --steps 5 --threads 2 --json"),
                        "sawing", 5)
                .at("state_hash"),
            j.at("state_hash"));
  // A numerical key on top, as a branch may change it.
  const Result longSteps =
      runKerf("bench --scene sawing" + from + " --set integrator.long_step_ratio=4");
  EXPECT_EQ(checkedJson(longSteps, "sawing", 5).at("setup").at("from_step"), 3);
  struct Case {
    std::string args, mustContain;
  };
  const Case refused[] = {
      {"--scene sawing --set grains.count=100", "--branch may change only"},
      {"--scene sawing --preset quick", "--from takes the run's own config"},
      {"--scene sawing --approach-boost 5", "there is no approach to boost"},
      {"--scene channel", "--from applies to --scene sawing only"},
  };
  for (const Case& c : refused) {
    const Result bad = runKerf("bench " + c.args + from);
    EXPECT_EQ(bad.code, 2) << c.args << "\n" << bad.err;
    EXPECT_NE(bad.err.find(c.mustContain), std::string::npos) << c.args << "\n" << bad.err;
    EXPECT_TRUE(bad.out.empty()) << c.args;
  }
  const Result none =
      runKerf("bench --scene sawing --from " + (dir_ / "none").string() + " --steps 1 --threads 1");
  EXPECT_EQ(none.code, 2) << none.err;
}
