#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <new>
#include <tuple>
#include <utility>
#include <vector>

#include "kerf/geom/random.hpp"
#include "kerf/saw/events.hpp"

// Allocation counter for NoAllocationWhenWarm (the only replacement of operator new in
// test_saw; replaceable per [replacement.functions]).
namespace {
std::atomic<long> gAllocations{0};
}  // namespace
// noinline: GCC 12 otherwise inlines the pair and warns about malloc/free vs new/delete.
[[gnu::noinline]] void* operator new(std::size_t n) {
  ++gAllocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace kerf::saw {
namespace {

constexpr double kStart = 3e-3, kRelease = 1e-3;  // MODEL.md 2
constexpr double kDt = 1e-8;                      // sample spacing of the synthetic histories

// Feeds one pair's force history (mN), sample i at time i * dt.
void feed(EventDetector& d, std::uint32_t grain, int partition, const std::vector<double>& mN,
          int firstSample = 0) {
  for (std::size_t i = 0; i < mN.size(); ++i) {
    d.beginSample((firstSample + static_cast<double>(i)) * kDt);
    if (mN[i] != 0.0) d.addForce(grain, partition, mN[i] * 1e-3);
    d.endSample();
  }
}

TEST(EventDetector, BelowStartNeverOpens) {
  EventDetector d(kStart, kRelease);
  feed(d, 1, 10, {1.0, 2.9, 2.9, 2.0, 0.0});
  EXPECT_EQ(d.openCount(), 0u);
  d.closeAll(1.0);
  EXPECT_TRUE(d.events().empty());
}

TEST(EventDetector, AboveStartOpensAndRecordsTheMaximum) {
  EventDetector d(kStart, kRelease);
  d.setStep(7);
  feed(d, 4, 12, {2.0, 3.1, 5.0, 8.0, 6.0, 0.5});
  ASSERT_EQ(d.events().size(), 1u);
  const RemovalEvent& e = d.events()[0];
  EXPECT_EQ(e.step, 7);
  EXPECT_EQ(e.grain, 4u);
  EXPECT_EQ(e.partition, 12);
  EXPECT_DOUBLE_EQ(e.maxForce, 8e-3);
  EXPECT_DOUBLE_EQ(e.startTime, 1 * kDt);  // 3.1 mN at sample 1
  EXPECT_DOUBLE_EQ(e.peakTime, 3 * kDt);
  EXPECT_DOUBLE_EQ(e.endTime, 5 * kDt);  // 0.5 mN < 1 mN at sample 5
  EXPECT_EQ(d.openCount(), 0u);
}

TEST(EventDetector, HysteresisKeepsItOpen) {
  // Dropping to 1.5 mN (between release and start) and rising again is one excursion.
  EventDetector d(kStart, kRelease);
  feed(d, 0, 9, {3.5, 1.5, 1.2, 4.0, 1.5});
  EXPECT_TRUE(d.events().empty());
  EXPECT_EQ(d.openCount(), 1u);
  feed(d, 0, 9, {0.9}, 5);
  ASSERT_EQ(d.events().size(), 1u);
  EXPECT_DOUBLE_EQ(d.events()[0].maxForce, 4e-3);
  EXPECT_DOUBLE_EQ(d.events()[0].endTime, 5 * kDt);
}

TEST(EventDetector, ThresholdsAreStrict) {
  // Opens when F > start, closes when F < release: exactly 3 mN does not open, exactly
  // 1 mN does not close.
  EventDetector d(kStart, kRelease);
  feed(d, 0, 0, {3.0});
  EXPECT_EQ(d.openCount(), 0u);
  feed(d, 0, 0, {3.2, 1.0, 1.0}, 1);
  EXPECT_EQ(d.openCount(), 1u);
  EXPECT_TRUE(d.events().empty());
}

TEST(EventDetector, TwoExcursionsGiveTwoEvents) {
  EventDetector d(kStart, kRelease);
  feed(d, 2, 20, {4.0, 6.0, 0.8, 0.0, 2.0, 9.0, 3.0, 0.2});
  ASSERT_EQ(d.events().size(), 2u);
  EXPECT_DOUBLE_EQ(d.events()[0].maxForce, 6e-3);
  EXPECT_DOUBLE_EQ(d.events()[1].maxForce, 9e-3);
  EXPECT_DOUBLE_EQ(d.events()[1].startTime, 5 * kDt);  // the 2 mN sample does not open
}

TEST(EventDetector, VanishingContactCloses) {
  // A contact that is simply not reported any more has force 0 and closes the event.
  EventDetector d(kStart, kRelease);
  feed(d, 3, 15, {5.0, 7.0});
  EXPECT_EQ(d.openCount(), 1u);
  d.beginSample(2 * kDt);
  d.endSample();  // nothing reported
  ASSERT_EQ(d.events().size(), 1u);
  EXPECT_DOUBLE_EQ(d.events()[0].endTime, 2 * kDt);
  EXPECT_EQ(d.openCount(), 0u);
}

TEST(EventDetector, CloseAllCountsOpenEventsOnce) {
  EventDetector d(kStart, kRelease);
  const double g5[] = {4.0, 8.0, 7.0}, g6[] = {0.0, 2.0, 5.0};  // mN, both still pressing
  for (int i = 0; i < 3; ++i) {
    d.beginSample(i * kDt);
    d.addForce(6, 11, g6[i] * 1e-3);  // the higher grain first: the output is sorted anyway
    d.addForce(5, 10, g5[i] * 1e-3);
    d.endSample();
  }
  EXPECT_EQ(d.openCount(), 2u);
  EXPECT_TRUE(d.events().empty());
  d.closeAll(25e-6);
  ASSERT_EQ(d.events().size(), 2u);
  EXPECT_EQ(d.openCount(), 0u);
  EXPECT_DOUBLE_EQ(d.events()[0].endTime, 25e-6);
  EXPECT_EQ(d.events()[0].grain, 5u);
  EXPECT_DOUBLE_EQ(d.events()[0].maxForce, 8e-3);
  EXPECT_DOUBLE_EQ(d.events()[0].peakTime, 1 * kDt);
  EXPECT_EQ(d.events()[1].grain, 6u);
  EXPECT_DOUBLE_EQ(d.events()[1].maxForce, 5e-3);
  EXPECT_DOUBLE_EQ(d.events()[1].startTime, 2 * kDt);
  // Not again: a second closeAll and a falling force after it add nothing.
  d.closeAll(26e-6);
  feed(d, 5, 10, {0.5}, 10);
  EXPECT_EQ(d.events().size(), 2u);
  // The next period starts clean: still pressing, it opens a new event.
  d.clearEvents();
  feed(d, 6, 11, {5.0, 0.0}, 20);
  EXPECT_EQ(d.events().size(), 1u);
}

TEST(EventDetector, SumsOverThePartitionsElements) {
  // Two elements of one partition with 2 mN each: 4 mN > start, one event (MODEL.md 2).
  EventDetector d(kStart, kRelease);
  d.beginSample(0.0);
  d.addForce(1, 9, 2e-3);
  d.addForce(1, 9, 2e-3);
  d.addForce(1, 10, 2e-3);  // a different partition: 2 mN, stays below
  d.endSample();
  EXPECT_EQ(d.openCount(), 1u);
  d.closeAll(1.0);
  ASSERT_EQ(d.events().size(), 1u);
  EXPECT_EQ(d.events()[0].partition, 9);
  EXPECT_DOUBLE_EQ(d.events()[0].maxForce, 4e-3);
}

// Reference: a plain std::map state machine, the slow path the detector must agree with.
struct Reference {
  struct State {
    bool open = false;
    double start = 0, peak = 0, max = 0;
  };
  std::map<std::pair<std::uint32_t, int>, State> states;
  std::vector<RemovalEvent> events;
  void sample(double t, const std::map<std::pair<std::uint32_t, int>, double>& forces) {
    for (auto& [key, s] : states) {
      if (!s.open) continue;
      const auto it = forces.find(key);
      const double f = it == forces.end() ? 0.0 : it->second;
      if (f < kRelease) {
        events.push_back({0, s.start, s.peak, t, key.second, key.first, s.max});
        s.open = false;
      } else if (f > s.max) {
        s.max = f;
        s.peak = t;
      }
    }
    for (const auto& [key, f] : forces) {
      State& s = states[key];
      // A pair that closed in this sample had f < release, so f > start cannot reopen it.
      if (!s.open && f > kStart) s = State{true, t, t, f};
    }
  }
};

TEST(EventDetector, InterleavedPairsMatchReference) {
  // 40 grains x 6 partitions, random sparse force histories with excursions through both
  // thresholds; the detector must give exactly the reference's events in (grain, partition)
  // order within each sample, regardless of the addForce order.
  geom::Rng rng(2024);
  EventDetector d(kStart, kRelease);
  d.reserve(8, 16);  // small on purpose: exercises table growth mid-run
  Reference ref;
  for (int i = 0; i < 3000; ++i) {
    const double t = i * kDt;
    std::map<std::pair<std::uint32_t, int>, double> forces;
    std::vector<std::tuple<std::uint32_t, int, double>> adds;
    const int n = static_cast<int>(rng.uniform() * 30);
    for (int j = 0; j < n; ++j) {
      const auto g = static_cast<std::uint32_t>(rng.uniform() * 40) * 1000003u;  // big ids
      const int p = static_cast<int>(rng.uniform() * 6) + 8;
      const double f = rng.uniform(0.0, 6e-3);
      adds.emplace_back(g, p, f);
    }
    // Shuffle the order of the calls (the per-pair sum order is what the reference uses:
    // sums of the same values in the same order, so they are bit-identical).
    d.beginSample(t);
    for (auto it = adds.rbegin(); it != adds.rend(); ++it) {
      d.addForce(std::get<0>(*it), std::get<1>(*it), std::get<2>(*it));
      forces[{std::get<0>(*it), std::get<1>(*it)}] += std::get<2>(*it);
    }
    d.endSample();
    ref.sample(t, forces);
  }
  d.closeAll(1.0);
  for (auto& [key, s] : ref.states)  // map order = (grain, partition) order
    if (s.open) ref.events.push_back({0, s.start, s.peak, 1.0, key.second, key.first, s.max});
  ASSERT_GT(ref.events.size(), 100u);  // the histories really exercise the machine
  ASSERT_EQ(d.events().size(), ref.events.size());
  for (std::size_t i = 0; i < ref.events.size(); ++i) {
    const RemovalEvent &a = d.events()[i], &b = ref.events[i];
    ASSERT_EQ(a.grain, b.grain) << i;
    ASSERT_EQ(a.partition, b.partition) << i;
    EXPECT_EQ(a.startTime, b.startTime) << i;
    EXPECT_EQ(a.peakTime, b.peakTime) << i;
    EXPECT_EQ(a.endTime, b.endTime) << i;
    EXPECT_EQ(a.maxForce, b.maxForce) << i;
  }
}

TEST(EventDetector, NoAllocationWhenWarm) {
  // After a warm-up period, further periods of the same size allocate nothing (counted by
  // the replaced global operator new below).
  EventDetector d(kStart, kRelease);
  d.reserve(256, 4096);
  geom::Rng rng(5);
  auto period = [&](int base) {
    for (int i = 0; i < 200; ++i) {
      d.beginSample((base + i) * kDt);
      for (std::uint32_t g = 0; g < 100; ++g)
        d.addForce(g * 7919u, 9 + static_cast<int>(g % 3), rng.uniform(0.0, 5e-3));
      d.endSample();
    }
    d.closeAll((base + 200) * kDt);
  };
  period(0);
  ASSERT_GT(d.events().size(), 1000u);  // ~27 excursions per pair and period
  const long before = gAllocations.load();
  for (int p = 1; p < 5; ++p) {
    d.clearEvents();
    period(p * 1000);
  }
  EXPECT_EQ(gAllocations.load(), before);
}

TEST(EventDetector, AnEventRunsAcrossAPeriodEndAndCountsOnceWhereItCloses) {
  // MODEL.md 2: no closeAll at the period end; clearEvents() between periods keeps the
  // open event, which then closes in the next period with the maximum over both.
  EventDetector d(kStart, kRelease);
  feed(d, 3, 4, {4.0, 9.0}, 0);  // period 1: opens, peaks at 9 mN
  EXPECT_TRUE(d.events().empty());
  EXPECT_EQ(d.openCount(), 1u);
  d.clearEvents();                     // period boundary
  feed(d, 3, 4, {12.0, 6.0, 0.5}, 2);  // period 2: a higher peak, then release
  ASSERT_EQ(d.events().size(), 1u);
  EXPECT_DOUBLE_EQ(d.events()[0].maxForce, 12e-3);
  EXPECT_DOUBLE_EQ(d.events()[0].startTime, 0.0);
  EXPECT_DOUBLE_EQ(d.events()[0].peakTime, 2 * kDt);
}

TEST(EventDetector, OpenEventsRestoredGiveTheSameEventsAsAnUninterruptedRun) {
  const std::vector<double> history{0.0, 5.0, 7.0, 6.0, 11.0, 2.0, 0.5, 4.0, 3.5, 0.2};
  EventDetector whole(kStart, kRelease);
  feed(whole, 1, 2, history, 0);
  EventDetector first(kStart, kRelease), second(kStart, kRelease);
  const std::vector<double> h1(history.begin(), history.begin() + 4),
      h2(history.begin() + 4, history.end());
  feed(first, 1, 2, h1, 0);
  const std::vector<OpenEvent> open = first.openEvents();  // what a checkpoint keeps
  ASSERT_EQ(open.size(), 1u);
  second.restoreOpen(open);
  feed(second, 1, 2, h2, 4);
  std::vector<RemovalEvent> joined(first.events().begin(), first.events().end());
  joined.insert(joined.end(), second.events().begin(), second.events().end());
  ASSERT_EQ(joined.size(), whole.events().size());
  for (std::size_t i = 0; i < joined.size(); ++i) {
    EXPECT_EQ(joined[i].maxForce, whole.events()[i].maxForce);
    EXPECT_EQ(joined[i].startTime, whole.events()[i].startTime);
    EXPECT_EQ(joined[i].peakTime, whole.events()[i].peakTime);
    EXPECT_EQ(joined[i].endTime, whole.events()[i].endTime);
  }
}

TEST(EventDetector, RecordsWhereAlongThePartitionTheForceActedAtThePeak) {
  EventDetector d(kStart, kRelease);
  // Sample 0: one element at 0.2 (4 mN) -> opens at 0.2. Sample 1: two elements, 6 mN at
  // 0.5 and 2 mN at 0.9 -> 8 mN peak at the force-weighted 0.6. Sample 2: lower, elsewhere.
  d.beginSample(0.0);
  d.addForce(1, 0, 4e-3, 0.2);
  d.endSample();
  d.beginSample(kDt);
  d.addForce(1, 0, 6e-3, 0.5);
  d.addForce(1, 0, 2e-3, 0.9);
  d.endSample();
  d.beginSample(2 * kDt);
  d.addForce(1, 0, 5e-3, 0.1);
  d.endSample();
  d.beginSample(3 * kDt);
  d.endSample();
  ASSERT_EQ(d.events().size(), 1u);
  EXPECT_DOUBLE_EQ(d.events()[0].maxForce, 8e-3);
  EXPECT_NEAR(d.events()[0].along, 0.6, 1e-15);
}

}  // namespace
}  // namespace kerf::saw
