// A sweep's aggregation (study::aggregate) from case directories written here: which cases
// count as done, and what sweep_mean.csv says about a point's spread.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/temp_dir.hpp"
#include "kerf/config/study_file.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/output/table.hpp"
#include "kerf/study/aggregate.hpp"

namespace kerf::study {
namespace {
namespace fs = std::filesystem;

class Aggregate : public ::kerf::testing::TempDirTest {
 protected:
  Aggregate() : TempDirTest("aggregate") {}
  /// A case directory with a summary of rate `rate` after `steps` steps, finished or not.
  void writeCase(const SweepCase& c, double rate, bool finished) {
    const fs::path d = caseDir(dir_, c.study);
    fs::create_directories(d);
    std::ofstream(d / "summary.json")
        << "{\"steps\": 4, \"sawing_rate_um_s\": " << rate << ", \"converged\": true}\n";
    if (finished) output::writeFinished(d, 4);
  }
};

TEST_F(Aggregate, OneSeedHasAnEmptyStandardDeviationSeveralAGivenOne) {
  // sweep_mean.csv wrote `nan` for a point of one seed; the user guide says the field is
  // empty there (there is no spread to give).
  const config::Study one = config::parseStudy(
      "base = \"tiny\"\nseeds = [1]\n[vary]\n\"wire.pressure_MPa\" = [0.1, 0.2]\n",
      dir_ / "one.toml");
  const auto cases = expandTolerant(one);
  ASSERT_EQ(cases.size(), 2u);
  writeCase(cases[0], 0.02, true);
  writeCase(cases[1], 0.03, true);
  EXPECT_EQ(aggregate(one, cases, dir_), 2);
  const output::CsvReader mean(dir_ / "sweep_mean.csv");
  ASSERT_EQ(mean.rowCount(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(mean.text(i, "n_seeds"), "1");
    EXPECT_EQ(mean.text(i, "sawing_rate_um_s_std"), "");
    EXPECT_EQ(mean.text(i, "steps_std"), "");
  }
  EXPECT_EQ(mean.number(1, "sawing_rate_um_s_mean"), 0.03);

  const config::Study two =
      config::parseStudy("base = \"tiny\"\nseeds = [1, 2]\n", dir_ / "two.toml");
  const auto pair = expandTolerant(two);
  ASSERT_EQ(pair.size(), 2u);
  writeCase(pair[0], 0.02, true);
  writeCase(pair[1], 0.04, true);
  EXPECT_EQ(aggregate(two, pair, dir_), 2);
  const output::CsvReader spread(dir_ / "sweep_mean.csv");
  ASSERT_EQ(spread.rowCount(), 1u);
  // The sample standard deviation of 0.02 and 0.04: 0.02 / sqrt(2), up to round-off.
  EXPECT_NEAR(spread.number(0, "sawing_rate_um_s_std"), 0.02 / std::sqrt(2.0), 1e-15);
}

TEST_F(Aggregate, OnlyAFinishedCaseCountsWhateverItsSummary) {
  // A summary.json alone (a report of an unfinished run, a run killed in its end phase)
  // made a case count as done and its partial result went into sweep.csv.
  const config::Study study =
      config::parseStudy("base = \"tiny\"\nseeds = [1, 2]\n", dir_ / "s.toml");
  const auto cases = expandTolerant(study);
  writeCase(cases[0], 0.0267, true);
  writeCase(cases[1], 0.0136, false);
  EXPECT_TRUE(caseDone(dir_, cases[0]));
  EXPECT_FALSE(caseDone(dir_, cases[1]));
  EXPECT_EQ(aggregate(study, cases, dir_), 1);
  const output::CsvReader all(dir_ / "sweep.csv");
  ASSERT_EQ(all.rowCount(), 1u);
  EXPECT_EQ(all.number(0, "sawing_rate_um_s"), 0.0267);
}

}  // namespace
}  // namespace kerf::study
