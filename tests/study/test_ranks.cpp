// The ranks of a sweep without MPI (src/kerf/study/ranks.hpp): the marker-file barrier
// waits for ranks that are alive and gives up, with a message, on one that died.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "kerf/config/config_toml.hpp"
#include "kerf/output/table.hpp"
#include "kerf/study/aggregate.hpp"
#include "kerf/study/python_scripts.hpp"
#include "kerf/study/ranks.hpp"

namespace kerf::study {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

fs::path freshDir(const char* name) {
  const fs::path d = fs::temp_directory_path() /
                     (std::string("kerf-ranks-") + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Ranks as a launcher without MPI describes them (r.mpi false: the marker files are used).
Ranks rank(int k, int size) {
  Ranks r;
  r.rank = k;
  r.size = size;
  return r;
}

TEST(RankBarrier, ADeadRankIsGivenUpAndNamed) {
  // Rank 1 of 2 never got going (killed, its node gone): no heartbeat, no done marker.
  // The old barrier polled forever; now rank 0 gives it up after the timeout.
  const fs::path dir = freshDir("dead");
  const std::vector<int> dead = barrier(rank(0, 2), dir, 300ms);
  ASSERT_EQ(dead, std::vector<int>{1});
  const std::string msg = deadRanksMessage(dead, rank(0, 2), dir, 300ms);
  EXPECT_NE(msg.find("rank 1 of 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0.3 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("KERF_SWEEP_RANK_TIMEOUT_S"), std::string::npos) << msg;
  fs::remove_all(dir);
}

TEST(RankBarrier, ARankThatBeatsIsWaitedForBeyondTheTimeout) {
  // Rank 1 runs its cases for 5 s, far longer than the 2 s timeout, but its heartbeat (every
  // 50 ms) says it is alive: rank 0 waits for its done marker and gives up no one. (The
  // test fails only if every beat stalls for 2 s, far beyond any scheduling delay.)
  const fs::path dir = freshDir("alive");
  std::thread other([&] {
    {
      const Heartbeat beat(rank(1, 2), dir, 50ms);
      std::this_thread::sleep_for(5s);  // "running its cases"
    }
    (void)barrier(rank(1, 2), dir, 2s);  // writes its done marker and returns at once
  });
  const std::vector<int> dead = barrier(rank(0, 2), dir, 2s);
  other.join();
  EXPECT_TRUE(dead.empty());
  // Rank 0 cleans up: a later sweep in DIR finds no marker of this one.
  EXPECT_FALSE(fs::exists(dir / ".rank1.done"));
  EXPECT_FALSE(fs::exists(dir / ".rank1.alive"));
  fs::remove_all(dir);
}

TEST(RankBarrier, OneRankNeedsNoMarkers) {
  const fs::path dir = freshDir("one");
  EXPECT_TRUE(barrier(rank(0, 1), dir, 1ms).empty());
  EXPECT_TRUE(fs::is_empty(dir));  // a single process writes no markers
  fs::remove_all(dir);
}

TEST(RankTimeout, TheEnvironmentSetsItAndABadValueIsNamed) {
  ::unsetenv("KERF_SWEEP_RANK_TIMEOUT_S");
  EXPECT_EQ(rankTimeout(), std::chrono::milliseconds(600000));
  ::setenv("KERF_SWEEP_RANK_TIMEOUT_S", "2.5", 1);
  EXPECT_EQ(rankTimeout(), std::chrono::milliseconds(2500));
  ::setenv("KERF_SWEEP_RANK_TIMEOUT_S", "-1", 1);
  try {
    (void)rankTimeout();
    ADD_FAILURE() << "no error for a negative timeout";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("KERF_SWEEP_RANK_TIMEOUT_S='-1'"), std::string::npos)
        << e.what();
  }
  ::unsetenv("KERF_SWEEP_RANK_TIMEOUT_S");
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
