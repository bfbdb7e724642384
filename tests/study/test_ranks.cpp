// The ranks of a sweep (src/kerf/study/ranks.hpp), the sweep figures' embedded script and
// the log tail a failed case reports.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "kerf/config/config_toml.hpp"
#include "kerf/output/table.hpp"
#include "kerf/study/aggregate.hpp"
#include "kerf/study/python_scripts.hpp"
#include "kerf/study/ranks.hpp"

namespace kerf::study {
namespace {
namespace fs = std::filesystem;

// The launcher variables detectRanks reads, cleared so that this test process is one rank
// whatever started it.
void clearLauncherEnvironment() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) ::unsetenv(name);
}

TEST(Ranks, AProcessWithoutALauncherIsRankZeroOfOne) {
  clearLauncherEnvironment();
  const Ranks r = detectRanks(nullptr, nullptr);
  EXPECT_EQ(r.rank, 0);
  EXPECT_EQ(r.size, 1);
  EXPECT_FALSE(r.mpi);
  barrier(r);  // one rank: returns at once
  finalize(r);
}

TEST(Ranks, SeveralRanksWithoutMpiAreRefusedWithTheWayWithoutIt) {
  if (builtWithMpi()) GTEST_SKIP() << "this kerf has MPI: mpirun's ranks are MPI's";
  clearLauncherEnvironment();
  ::setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  try {
    (void)detectRanks(nullptr, nullptr);
    ADD_FAILURE() << "two ranks without MPI were accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("without MPI"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--case K"), std::string::npos) << e.what();
  }
  clearLauncherEnvironment();
}

TEST(SweepFigureScript, IsTheSourceFileEmbeddedAtBuildTime) {
  EXPECT_EQ(std::string(scripts::kSweepFigures),
            platform::readFile(fs::path(KERF_SOURCE_DIR) / "src" / "kerf" / "study" / "python" /
                               "sweep_figures.py"));
}

TEST(LastLines, TheEndOfALog) {
  EXPECT_EQ(lastLines("a\nb\nc\n\n", 2), "b\nc");
  EXPECT_EQ(lastLines("only", 5), "only");
  EXPECT_EQ(lastLines("", 3), "");
}

}  // namespace
}  // namespace kerf::study
