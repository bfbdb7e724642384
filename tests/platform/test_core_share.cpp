// The free cores behind `kerf run`'s default thread count (src/kerf/platform/core_share.hpp).
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <limits>
#include <thread>
#include <vector>

#include "kerf/platform/core_share.hpp"

using namespace kerf;
using namespace kerf::platform;

namespace {

// The kernel's layout (proc(5)): the aggregate line, one line per CPU (user nice system idle
// iowait irq softirq steal guest guest_nice), then other counters.
constexpr const char* kStat =
    "cpu  900 90 300 5000 70 10 20 400 0 0\n"
    "cpu0 100 10 50 2000 30 1 2 100 0 0\n"
    "cpu1 200 20 60 1000 20 3 4 200 0 0\n"
    "cpu3 600 60 190 2000 20 6 14 100 0 0\n"
    "intr 123456 1 2 3\n"
    "ctxt 987654\n"
    "cpu_other 1 2 3\n";

}  // namespace

TEST(CoreShare, ProcStatSumsTheBusyTicksOfTheListedCpusOnly) {
  // busy = user + nice + system + irq + softirq: cpu0 100+10+50+1+2 = 163, cpu3
  // 600+60+190+6+14 = 870; idle, iowait and steal are not counted, nor the aggregate line.
  const std::vector<int> cpus{0, 3};
  EXPECT_EQ(parseProcStat(kStat, cpus), std::optional<std::uint64_t>(163u + 870u));
  const std::vector<int> one{1};
  EXPECT_EQ(parseProcStat(kStat, one), std::optional<std::uint64_t>(200u + 20u + 60u + 3u + 4u));
}

TEST(CoreShare, ProcStatWithoutALineForAListedCpuOrWithABrokenLineGivesNothing) {
  const std::vector<int> missing{0, 2};  // no cpu2 line
  EXPECT_FALSE(parseProcStat(kStat, missing).has_value());
  const std::vector<int> zero{0};
  EXPECT_FALSE(parseProcStat("cpu0 100 10 50\n", zero).has_value());  // too few fields
  EXPECT_FALSE(parseProcStat("cpu0 100 x 50 2000 30 1 2\n", zero).has_value());
  EXPECT_FALSE(parseProcStat("", zero).has_value());
}

TEST(CoreShare, TheTeamIsTheCoresOthersLeaveRoundedAndWithinOneToTheMost) {
  EXPECT_EQ(threadsForShare(0.0, 2, 2), 2);
  EXPECT_EQ(threadsForShare(0.4, 2, 2), 2);  // a little background work: both cores
  EXPECT_EQ(threadsForShare(0.6, 2, 2), 1);  // most of a core taken
  EXPECT_EQ(threadsForShare(1.0, 2, 2), 1);
  EXPECT_EQ(threadsForShare(2.0, 2, 2), 1);  // never below one
  EXPECT_EQ(threadsForShare(-1.0, 2, 2), 2);
  EXPECT_EQ(threadsForShare(30.0, 64, 8), 8);  // the most asked for caps it
  EXPECT_EQ(threadsForShare(60.2, 64, 8), 4);  // 3.8 cores left
  // Not a number (a clock that did not move): as if idle.
  EXPECT_EQ(threadsForShare(std::numeric_limits<double>::quiet_NaN(), 4, 4), 4);
}

TEST(CoreShare, FewerThreadsAtOnceMoreWhenSamplesAgreeAndMoreSlowlyAfterAnUndoneRise) {
  // 2 CPUs, 100 ticks a second. A sample: 1 s of wall time, this process's CPU seconds,
  // the two CPUs' busy ticks.
  CoreShare share(2, 2, 100.0);
  EXPECT_FALSE(share.measuring());
  EXPECT_EQ(share.threads(), 2);
  // Alone: this process used both cores (200 ticks, 2 CPU seconds): nobody else.
  EXPECT_EQ(share.decide(1.0, 2.0, 200), 2);
  EXPECT_NEAR(share.othersCores(), 0.0, 1e-12);
  // Another program took a core: 200 ticks busy, this process 1 CPU second.
  EXPECT_EQ(share.decide(1.0, 1.0, 200), 1);
  EXPECT_NEAR(share.othersCores(), 1.0, 1e-12);
  EXPECT_EQ(share.changes(), 1);
  // It ended: one sample alone is not enough to grow again, two are.
  EXPECT_EQ(share.decide(1.0, 1.0, 100), 1);
  EXPECT_EQ(share.decide(1.0, 1.0, 100), 2);
  EXPECT_EQ(share.changes(), 2);
  EXPECT_EQ(share.fewest(), 1);
  // A burst undoes that rise: the next rise waits for four samples in a row, and a burst
  // among them starts the count again.
  EXPECT_EQ(share.decide(1.0, 1.0, 200), 1);
  EXPECT_EQ(share.decide(1.0, 1.5, 180), 1);  // 0.3 cores of others: wants 2 (first)
  EXPECT_EQ(share.decide(1.0, 0.5, 150), 1);  // 1 core of others: stays, count reset
  for (int i = 0; i < 3; ++i) EXPECT_EQ(share.decide(1.0, 1.0, 100), 1) << i;
  EXPECT_EQ(share.decide(1.0, 1.0, 100), 2);
  // That rise held for four samples: the next needs two again.
  for (int i = 0; i < 4; ++i) EXPECT_EQ(share.decide(1.0, 2.0, 200), 2);
  EXPECT_EQ(share.decide(1.0, 1.0, 200), 1);  // a drop (its rise had held: no doubling)
  EXPECT_EQ(share.decide(1.0, 1.0, 100), 1);
  EXPECT_EQ(share.decide(1.0, 1.0, 100), 2);
  // No time passed: nothing to decide.
  EXPECT_EQ(share.decide(0.0, 0.0, 0), 2);
}

TEST(CoreShare, ThisProcessesOwnThreadsAreNotCountedAsOthers) {
  // The ticks this process spent itself are taken off: a team that fills every core (as
  // spinning OpenMP threads do) does not shrink itself.
  CoreShare share(4, 4, 100.0);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(share.decide(0.5, 2.0, 200), 4);
  EXPECT_EQ(share.changes(), 0);
}

TEST(CoreShare, AnotherProcessSpinningOnACoreLeavesOneFewer) {
  // On this machine: a child process spins while this one sleeps, and the next sample sees
  // it. More load from elsewhere (other tests at once) can only lower the count further,
  // so the bound holds on a busy machine too.
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  const int cpus = CPU_COUNT(&set);
  if (cpus < 2) GTEST_SKIP() << "one CPU: the team cannot be smaller than 1";
  CoreShare share(cpus, 0.5);
  if (!share.measuring()) GTEST_SKIP() << "/proc/stat cannot be read here";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    volatile double x = 1.0;
    while (std::chrono::steady_clock::now() < end) x = x * 1.0000001 + 1e-9;
    _exit(0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const int n = share.poll();
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  EXPECT_LT(n, cpus) << "others measured: " << share.othersCores() << " cores";
  // The child spun for the whole 0.8 s: one core, or at least half of one where it shared
  // its core with other work (then that work counts as others too). Half a core is also
  // what rounding needs to take one thread off.
  EXPECT_GE(share.othersCores(), 0.5);
}

TEST(CoreShare, NoMoreThreadsThanTheCpusOfTheAffinityMask) {
  // OMP_NUM_THREADS=64 on a 2-CPU cpuset would make every barrier wait for threads without
  // a CPU: the most is the mask's CPU count, from the start.
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  const CoreShare share(CPU_COUNT(&set) + 7);
  if (!share.measuring()) GTEST_SKIP() << "/proc/stat cannot be read here";
  EXPECT_EQ(share.maxThreads(), CPU_COUNT(&set));
  EXPECT_EQ(share.threads(), CPU_COUNT(&set));
}

TEST(CoreShare, SeveralRunsOnOneMachineSettleInsteadOfSwinging) {
  // A model of three runs on 4 CPUs, each with its own CoreShare: a run's threads get their
  // share of the CPUs (all of them while the threads fit, else t / T of the 4), and each
  // sample sees all 4 CPUs busy as far as the threads fill them. All start on 4 threads.
  // Each sees 1-2 cores free at the same moments and would grow at once, then find the
  // machine oversubscribed and shrink; the back-off keeps the oversubscribed samples few.
  constexpr int kCpus = 4, kRuns = 3, kSamples = 300;
  std::vector<CoreShare> runs;
  for (int r = 0; r < kRuns; ++r) runs.emplace_back(kCpus, kCpus, 100.0);
  int over = 0;
  for (int k = 0; k < kSamples; ++k) {
    int total = 0;
    for (const auto& r : runs) total += r.threads();
    if (total > kCpus) ++over;
    const double busy = std::min(total, kCpus);
    std::vector<int> next;
    for (auto& r : runs) {
      const double own = total <= kCpus ? r.threads() : r.threads() * double(kCpus) / total;
      next.push_back(r.decide(1.0, own, static_cast<std::uint64_t>(100.0 * busy + 0.5)));
    }
    for (int r = 0; r < kRuns; ++r) EXPECT_GE(next[r], 1);
  }
  // Without the back-off (a rise after every two agreeing samples) this model is
  // oversubscribed in 100 of its 300 samples, with it in 9 (the first sample and one per
  // undone rise, whose waits double: 2, 4, 8, ... 64): the bound of 5 % lies between, with
  // room for a rule that backs off a little later.
  EXPECT_LT(over, kSamples / 20) << over << " of " << kSamples << " samples oversubscribed";
  int total = 0;
  for (const auto& r : runs) total += r.threads();
  EXPECT_GE(total, kRuns);
}
