// Study files for `kerf sweep`: grid order, explicit cases, seeds, errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/error_of.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/config/study_file.hpp"

namespace kerf::config {
namespace {

Study parse(const std::string& toml) {
  return parseStudy(toml, "/studies/s.toml");
}
std::string studyError(const std::string& toml) {
  return kerf::testing::errorOf<ConfigError>([&] { expand(parse(toml)); });
}

TEST(Study, GridIsTheProductFirstKeySlowestSeedsFastest) {
  // "wire.speed_m_s" comes first in the file but after "domain..." alphabetically, so the
  // order also checks that file order, not key order, decides which key is slowest.
  const Study s = parse(R"(
base = "tiny"
seeds = [1, 2]
[vary]
"wire.speed_m_s" = [5, 10, 15]
"domain.length_mm" = [0.05, 0.1]
)");
  EXPECT_EQ(s.points(), 6u);
  EXPECT_EQ(s.variedKeys(), (std::vector<std::string>{"wire.speed_m_s", "domain.length_mm"}));
  const auto cases = expand(s);
  ASSERT_EQ(cases.size(), 12u);  // 3 speeds x 2 lengths x 2 seeds
  const double speeds[] = {5, 10, 15};
  const double lengths[] = {0.05, 0.1};
  int i = 0;
  for (double v : speeds)
    for (double L : lengths)
      for (std::uint64_t seed : {1u, 2u}) {
        const StudyCase& c = cases[i];
        SCOPED_TRACE(c.id);
        EXPECT_EQ(c.index, i);
        EXPECT_EQ(c.point, i / 2);
        EXPECT_EQ(c.seed, seed);
        EXPECT_EQ(c.config.grains.seed, seed);
        EXPECT_EQ(c.config.wire.speed_m_s, v);
        EXPECT_EQ(c.config.domain.length_mm, L);
        EXPECT_EQ(c.config.grains.count, presetConfig("tiny").grains.count);  // the rest: tiny
        ++i;
      }
  EXPECT_EQ(cases[0].id, "c000-wire.speed_m_s=5-domain.length_mm=0.05-s1");
  EXPECT_EQ(cases[3].id, "c001-wire.speed_m_s=5-domain.length_mm=0.1-s2");
  EXPECT_EQ(cases[11].id, "c005-wire.speed_m_s=15-domain.length_mm=0.1-s2");
  EXPECT_EQ(cases[11].overrides,
            (std::vector<std::string>{"wire.speed_m_s=15", "domain.length_mm=0.1"}));
  EXPECT_EQ(cases[11].values, (std::vector<std::string>{"15", "0.1"}));
  EXPECT_EQ(cases[11].config.name, "s-c005-wire.speed_m_s=15-domain.length_mm=0.1-s2");
}

TEST(Study, IdsAreStableWhenSeedsAreAdded) {
  const auto one = expand(parse("seeds = [1]\n[vary]\n\"wire.pressure_MPa\" = [0.1, 0.3]\n"));
  const auto two = expand(parse("seeds = [1, 7]\n[vary]\n\"wire.pressure_MPa\" = [0.1, 0.3]\n"));
  ASSERT_EQ(one.size(), 2u);
  ASSERT_EQ(two.size(), 4u);
  EXPECT_EQ(one[1].id, two[2].id);  // resuming a study with one more seed finds its runs
  EXPECT_EQ(two[3].id, "c001-wire.pressure_MPa=0.3-s7");
}

TEST(Study, CasesCombineWithTheGrid) {
  // The grit study: grit and grain count go together (eq. 8), crossed with pressure.
  const Study s = parse(R"(
base = "quick"
[vary]
"wire.pressure_MPa" = [0.1, 0.5]
[[case]]
"grains.grit" = "F400"
"grains.count" = 68
[[case]]
grains.grit = "F800"
grains.count = 480
[plot]
x = "wire.pressure_MPa"
curves = "grains.grit"
)");
  EXPECT_EQ(s.variedKeys(),
            (std::vector<std::string>{"grains.grit", "grains.count", "wire.pressure_MPa"}));
  const auto cases = expand(s);
  ASSERT_EQ(cases.size(), 4u);  // 2 cases x 2 pressures x 1 seed (the base's)
  EXPECT_EQ(cases[0].id, "c000-grains.grit=F400-grains.count=68-wire.pressure_MPa=0.1-s1");
  EXPECT_EQ(cases[1].config.grains.grit, "F400");
  EXPECT_EQ(cases[1].config.wire.pressure_MPa, 0.5);
  EXPECT_EQ(cases[2].config.grains.grit, "F800");
  EXPECT_EQ(cases[2].config.grains.count, 480);
  EXPECT_EQ(cases[2].config.wire.pressure_MPa, 0.1);
  EXPECT_EQ(cases[3].values, (std::vector<std::string>{"F800", "480", "0.5"}));
  EXPECT_EQ(s.plot.curves, "grains.grit");
}

TEST(Study, CasesAloneNothingVariedSetAndDefaults) {
  const Study only = parse(R"(
seeds = [3]
[[case]]
"grains.shape" = "prolate"
[[case]]
"grains.shape" = "oblate"
[[case]]
)");
  const auto c = expand(only);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[1].config.grains.shape, "oblate");
  EXPECT_EQ(c[2].config.grains.shape, "normal");  // an empty case is the base itself
  EXPECT_EQ(c[2].id, "c002-s3");

  // No base: the quick preset; no seeds: the base's seed; [set] applies to all cases;
  // plot defaults to the first varied key, the second as curves, the default results.
  const Study s = parse(R"(
[set]
"process.max_steps" = 60
wire.sides = 32
[vary]
"wire.pressure_MPa" = [0.1]
"wire.speed_m_s" = [5.0, 10.0]
)");
  EXPECT_EQ(s.base, "quick");
  EXPECT_EQ(s.seeds, (std::vector<std::uint64_t>{1}));
  EXPECT_EQ(s.plot.x, "wire.pressure_MPa");
  EXPECT_EQ(s.plot.curves, "wire.speed_m_s");
  EXPECT_EQ(s.plot.results, defaultPlotResults());
  const auto runs = expand(s);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[1].config.process.max_steps, 60);
  EXPECT_EQ(runs[1].config.wire.sides, 32);
  EXPECT_EQ(runs[1].config.domain.length_mm, presetConfig("quick").domain.length_mm);
  EXPECT_EQ(runs[1].id, "c001-wire.pressure_MPa=0.1-wire.speed_m_s=10-s1");

  const auto plain = expand(parse("seeds = [4, 5]\n"));
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[1].id, "c000-s5");
}

TEST(Study, BaseFileRelativeToTheStudyFile) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("kerf_test_study_base_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "cfg");
  std::ofstream(dir / "cfg" / "mine.toml")
      << "[wire]\npressure_MPa = 0.4\n[process]\nmax_steps = 50\n";
  std::ofstream(dir / "st.toml") << "base = \"cfg/mine.toml\"\nseeds = [2]\n"
                                    "[plot]\nresults = [\"kerf_width_um\"]\n";
  const Study s = loadStudy(dir / "st.toml");
  EXPECT_EQ(s.name, "st");
  EXPECT_EQ(s.baseConfig.wire.pressure_MPa, 0.4);
  // A base file is read as `kerf run FILE` reads it: on top of the
  // embedded default, or of the preset its own `base` names.
  EXPECT_EQ(s.baseConfig.domain.length_mm, presetConfig("quick").domain.length_mm);
  std::ofstream(dir / "cfg" / "paper.toml") << "base = \"paper\"\n[wire]\npressure_MPa = 0.4\n";
  std::ofstream(dir / "st2.toml") << "base = \"cfg/paper.toml\"\n";
  EXPECT_EQ(loadStudy(dir / "st2.toml").baseConfig.domain.length_mm, 1.0);
  EXPECT_EQ(s.plot.results, (std::vector<std::string>{"kerf_width_um"}));
  const auto runs = expand(s);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].config.process.max_steps, 50);

  const std::string missing =
      kerf::testing::errorOf<ConfigError>([&] { loadStudy(dir / "none.toml"); });
  EXPECT_NE(missing.find("none.toml: file not found"), std::string::npos) << missing;
  std::filesystem::remove_all(dir);
}

TEST(StudyErrors, EveryClassNamesTheFileKeyAndValue) {
  struct Case {
    const char* toml;
    const char* expected;
  };
  const Case cases[] = {
      {"[vary]\n\"wire.presure_MPa\" = [0.1]\n",
       "/studies/s.toml:2: [vary] unknown key 'wire.presure_MPa' (did you mean "
       "'wire.pressure_MPa'?)"},
      {"[vary]\n\"wire.pressure_MPa\" = [0.1, -0.3]\n",
       "/studies/s.toml:2: wire.pressure_MPa = -0.3 is out of range; allowed: in [0.001, 10] MPa"},
      {"[vary]\n\"wire.speed_m_s\" = [5, \"fast\"]\n",
       "wire.speed_m_s: expected a number, got string \"fast\""},
      {"[vary]\n\"wire.speed_m_s\" = 5\n",
       "[vary] wire.speed_m_s: expected a non-empty list of values"},
      {"[vary]\n\"wire.speed_m_s\" = []\n",
       "[vary] wire.speed_m_s: expected a non-empty list of values"},
      {"[vary]\n\"wire.speed_m_s\" = [5, 5]\n", "the value 5 appears twice"},
      {"[vary]\n\"grains.seed\" = [1, 2]\n", "the seeds come from the study's `seeds` list"},
      {"[set]\n\"wire.speed_m_s\" = 5\n[vary]\n\"wire.speed_m_s\" = [10]\n",
       "[vary] wire.speed_m_s is also fixed in [set]"},
      {"[vary]\n\"wire.speed_m_s\" = [10]\n[[case]]\n\"wire.speed_m_s\" = 5\n",
       "[[case]] wire.speed_m_s is also in [vary]"},
      {"[[case]]\n\"grains.grit\" = \"F9999\"\n", "grains.grit = \"F9999\" is not allowed"},
      {"[set]\n\"grains.count\" = 0\n", "grains.count = 0 is out of range"},
      {"seeds = [1, 1]\n", "seeds: 1 appears twice"},
      {"seeds = [-1]\n", "seeds: expected integers in [0, 9007199254740992], got -1"},
      {"seeds = []\n", "seeds: the list is empty"},
      {"seed = [1]\n", "unknown study key 'seed' (did you mean 'seeds'?)"},
      {"base = \"fast\"\n",
       "base = \"fast\" is neither a preset (paper, quick, reduced, tiny) nor an existing config "
       "file "
       "(/studies/fast)"},
      {"vary = 3\n", "'vary' must be a table ([vary])"},
      {"case = 3\n", "'case' must be an array of tables"},
      {"[vary]\n\"wire.speed_m_s\" = [5]\n[plot]\nx = \"wire.pressure_MPa\"\n",
       "[plot] x = \"wire.pressure_MPa\" is not a varied key; varied: wire.speed_m_s"},
      {"[vary]\n\"wire.speed_m_s\" = [5]\n[plot]\nresults = [\"kerf_with_um\"]\n",
       "unknown result 'kerf_with_um' (did you mean 'kerf_width_um'?)"},
      {"[plot]\ncurve = \"x\"\n", "unknown [plot] key 'curve' (did you mean 'curves'?)"},
      {"[vary]\n\"wire.speed_m_s\" = [5]\n[plot]\nx = \"wire.speed_m_s\"\ncurves = "
       "\"wire.speed_m_s\"\n",
       "[plot] curves must differ from x"},
      {"[set]\nname = \"x\"\n", "[set] name: cannot be set in a study"},
      {"[vary]\n\"wire.speed_m_s\" = [5\n", "/studies/s.toml:2:"},  // TOML syntax
  };
  for (const auto& c : cases) {
    const std::string msg = studyError(c.toml);
    EXPECT_NE(msg.find(c.expected), std::string::npos) << "study:\n" << c.toml << "got: " << msg;
    EXPECT_NE(msg.find("/studies/s.toml"), std::string::npos) << msg;
  }
}

TEST(StudyErrors, IdenticalCaseTablesAreRefusedAsRepeatedValuesAre) {
  // Two identical [[case]] tables ran the same simulation twice and gave two rows of one
  // point in sweep_mean.csv; the order of the keys in a table does not make it another case.
  const std::string msg = studyError(
      "[[case]]\n\"wire.speed_m_s\" = 5\n\"wire.pressure_MPa\" = 0.2\n"
      "[[case]]\n\"wire.speed_m_s\" = 6\n"
      "[[case]]\n\"wire.pressure_MPa\" = 0.2\n\"wire.speed_m_s\" = 5\n");
  EXPECT_NE(msg.find("[[case]] 3 is the same as [[case]] 1 (wire.pressure_MPa=0.2, "
                     "wire.speed_m_s=5); each case must differ"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("/studies/s.toml"), std::string::npos) << msg;
  // Different values are different cases.
  EXPECT_EQ(
      parse("[[case]]\n\"wire.speed_m_s\" = 5\n[[case]]\n\"wire.speed_m_s\" = 6\n").cases.size(),
      2u);
}

TEST(StudyErrors, InvalidCombinationNamesTheCase) {
  // Each value is fine alone; release 5 mN above the critical 3 mN is not.
  const std::string msg =
      studyError("base = \"paper\"\nseeds = [1]\n[vary]\n\"removal.release_force_mN\" = [1, 5]\n");
  EXPECT_NE(msg.find("/studies/s.toml: case c001-removal.release_force_mN=5-s1"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("removal.release_force_mN = 5 must be below removal.critical_force_mN = 3"),
            std::string::npos)
      << msg;
}

TEST(StudyErrors, ExpandAllKeepsTheGoodCases) {
  const Study s =
      parse("base = \"paper\"\nseeds = [1, 2]\n[vary]\n\"removal.release_force_mN\" = [1, 5, 2]\n");
  const auto all = expandAll(s);
  ASSERT_EQ(all.size(), 6u);  // the same list as expand() would give
  for (const auto& c : all) {
    SCOPED_TRACE(c.id);
    const bool bad = c.point == 1;  // release 5 mN >= critical 3 mN
    EXPECT_EQ(c.error.empty(), !bad);
    if (bad) {
      EXPECT_NE(c.error.find("case " + c.id + ": "), std::string::npos) << c.error;
    }
  }
  EXPECT_EQ(all[5].id, "c002-removal.release_force_mN=2-s2");
  EXPECT_EQ(all[5].config.removal.release_force_mN, 2.0);
  EXPECT_EQ(all[2].values, (std::vector<std::string>{"5"}));
}

TEST(Study, ValueText) {
  EXPECT_EQ(studyValueText(StudyValue{0.3}), "0.3");
  EXPECT_EQ(studyValueText(StudyValue{10.0}), "10");
  EXPECT_EQ(studyValueText(StudyValue{std::int64_t{4800}}), "4800");
  EXPECT_EQ(studyValueText(StudyValue{true}), "true");
  EXPECT_EQ(studyValueText(StudyValue{std::string("F400")}), "F400");
}

}  // namespace
}  // namespace kerf::config
