// The sawing process in-process: set-up facts, determinism across thread counts, the
// checks of a restored state, and the behaviour of a small run.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/error_of.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/dem/state_hash.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/output/table.hpp"
#include "kerf/saw/process.hpp"
#include "process/grain_overlap.hpp"

using namespace kerf;

namespace {
Config tinyConfig() {
  Config c = config::presetConfig("tiny");
  c.process.period_us = 0.3;  // a few hundred DEM steps per process step
  return c;
}

// A sparse zone and a narrow gap under a high load: the grains' first events at step 5,
// the wire carrying load from step 15 (measured).
Config sparseLoadedTiny() {
  Config c = config::presetConfig("tiny");
  c.grains.count = 60;
  c.ingot.initial_gap_um = 8.0;
  c.wire.pressure_MPa = 1.0;
  c.process.period_us = 1.0;
  return c;
}

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
}  // namespace

TEST(ProcessSlow, PaperInitialVolumeFractionIsAsReported) {
  // Paper section 3: 4800 F800 grains at L = 1 mm fill 7.67 % of the initial gap. kerf's
  // default gap (22 um) was chosen from the mean grain volume of the truncated
  // log-normal; the sampled fraction varies with the seed by ~1 % relative (4800 grains,
  // sigma_ln ~ 0.4), and the shapes differ from the paper's: 5 % relative tolerance.
  Config c = config::presetConfig("paper");
  c.process.period_us = 0.001;
  const saw::SawingProcess p(c);
  EXPECT_EQ(p.setup().sicGrains, 4800);
  EXPECT_NEAR(p.setup().initialVolumeFraction, 0.0767, 0.05 * 0.0767);
  // F_L = p d_w L = 0.1 MPa * 140 um * 1 mm = 14 mN.
  EXPECT_NEAR(p.setup().lappingForce, 0.014, 1e-12);
}

TEST(Process, TheWiresInertiaLengthSetsItsMassAndDamperNotItsLappingForce) {
  // M = rho_steel pi r_w^2 L_m (docs/MODEL.md 6), L_m the cell's length unless
  // wire.inertia_length_mm is set, and c = M / tau_w; F_L = p d_w L stays the cell's.
  Config c = tinyConfig();
  c.process.period_us = 0.001;
  const saw::SawingProcess cell(c);
  c.wire.inertia_length_mm = 1.0;  // the paper's cell length
  const saw::SawingProcess longer(c);
  const double L = c.domain.length_mm * 1e-3, r = 0.5 * c.wire.diameter_um * 1e-6;
  const double rho = dem::kMaterials[dem::kSteel].density;
  // Relative 1e-15: one product of the same factors, in another order at most.
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-15 * std::abs(b); };
  EXPECT_TRUE(near(cell.setup().wireMass, rho * std::numbers::pi * r * r * L));
  EXPECT_TRUE(near(longer.setup().wireMass, rho * std::numbers::pi * r * r * 1e-3));
  EXPECT_TRUE(near(longer.world().wire().damping, longer.setup().wireMass / c.wire.damping_time_s));
  EXPECT_EQ(longer.setup().lappingForce, cell.setup().lappingForce);
}

TEST(ProcessSlow, DensePackingsArePlacedLargestFirstWithoutOverlap) {
  // tiny's 120 grains fill 7.6 % of its gap in random order; twice as many (the paper's 9600
  // against 4800) jam random sequential addition, and the placement starts again with the
  // largest grains first. Every grain must be placed, inside the gap, without any overlap.
  Config c = tinyConfig();
  {
    const saw::SawingProcess p(c);
    EXPECT_EQ(p.setup().placement, "random");
  }
  c.grains.count = 240;
  const saw::SawingProcess p(c);
  EXPECT_EQ(p.setup().placement, "largest first");
  EXPECT_EQ(p.setup().sicGrains, 240);
  const dem::GrainStore& g = p.world().grains();
  ASSERT_EQ(g.size(), 240u);
  const kerf::testing::GrainOverlaps o =
      kerf::testing::grainOverlaps(p.world(), c.domain.length_mm * 1e-3);
  EXPECT_EQ(o.overlapping, 0) << "first: grains " << o.firstI << " and " << o.firstJ;
  EXPECT_GT(o.close, 0);  // the packing is dense enough that bounding spheres do overlap
  // Far more grains than the gap holds: a clear error, not a hang or a partial set-up.
  c.grains.count = 2000;
  try {
    const saw::SawingProcess q(c);
    ADD_FAILURE() << "2000 grains fitted into tiny's gap";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("even largest first"), std::string::npos) << e.what();
  }
}

TEST(Process, DebrisLowerSizeBoundDropsOnlyTheFinestDebris) {
  // grains.debris_min_diameter_um truncates the debris distribution (d50 = 3.25 um for F800,
  // ds94 1 um): with 2 um no debris grain is finer, without it some are; the debris volume
  // still reaches its fraction of the SiC volume (it is filled by volume, one grain over).
  Config c = tinyConfig();
  c.grains.debris_volume_fraction = 0.1137;
  auto finest = [](const saw::SawingProcess& p) {
    double d = 1.0;
    const dem::GrainStore& g = p.world().grains();
    for (std::size_t i = 0; i < g.size(); ++i)
      if (g.material[i] == dem::kSilicon) d = std::min(d, 2.0 * g.lc[i]);
    return d;
  };
  const saw::SawingProcess plain(c);
  c.grains.debris_min_diameter_um = 2.0;
  const saw::SawingProcess cut(c);
  ASSERT_GT(plain.setup().debrisGrains, 10);
  EXPECT_LT(finest(plain), 2e-6);
  EXPECT_GE(finest(cut), 2e-6 * (1.0 - 1e-12));  // d_eq is recomputed from the scaled volume
  EXPECT_LT(cut.setup().debrisGrains, plain.setup().debrisGrains);
  for (const auto* p : {&plain, &cut})
    EXPECT_GE(p->setup().debrisVolume, 0.1137 * p->setup().sicVolume);
}

TEST(ProcessSlow, SameInputSameBytesAndThreadCountDoesNotMatter) {
  auto run = [](int threads) {
    omp_set_num_threads(threads);  // the caller's choice (kerf run --threads)
    saw::SawingProcess p(tinyConfig());
    p.runStep();
    p.runStep();
    return std::pair{p.world().grains().pos, p.world().grains().angMom};
  };
  const auto a = run(1), b = run(1), c = run(2);
  EXPECT_TRUE(sameBytes(a.first, b.first));
  EXPECT_TRUE(sameBytes(a.second, b.second));
  // Pair forces are computed independently and summed in a fixed order, so even the
  // thread count leaves the bytes unchanged.
  EXPECT_TRUE(sameBytes(a.first, c.first));
  EXPECT_TRUE(sameBytes(a.second, c.second));
}

TEST(Process, TheCoreLeavesTheThreadCountToTheCaller) {
  // No process-wide side effect in the core: building and stepping a process
  // leaves OpenMP's thread count as the caller (kerf run --threads) set it.
  omp_set_num_threads(3);
  saw::SawingProcess p(tinyConfig());
  p.runStep();
  EXPECT_EQ(omp_get_max_threads(), 3);
  omp_set_num_threads(1);
}

TEST(ProcessSlow, DenseSceneOnTwoThreadsOrAChangingTeamIsTheSameBytesAsOnOne) {
  // Above dem::kParallelMin grains the step runs in parallel (one region: kick and drift,
  // narrow phase, slurry, kick shared among the threads; accumulation in pair order): the
  // channel scene of `kerf bench` at a small size, grains pressed between the wire
  // (5 MPa) and the front, so that the narrow phase and the accumulation see touching
  // pairs. Two threads must give the bytes of one: positions, velocities, angular momenta,
  // forces and the wire. (On a one-core machine the two threads still run as a team.)
  Config c = tinyConfig();
  c.grains.count = 360;
  c.domain.length_mm = 0.15;  // 2400 grains per mm, as the channel scene
  c.wire.pressure_MPa = 5.0;
  struct State {
    std::vector<Vec3> pos, vel, angMom, force;
    Vec3 wire;
    std::size_t contacts, pairs;
  };
  // threads 0: the team changes between DEM steps (1, 2, 3, 1, ...), as `kerf run` changes
  // it when the free cores change (platform::CoreShare).
  auto run = [&c](int threads) {
    omp_set_num_threads(threads > 0 ? threads : 1);  // the caller's choice (kerf run --threads)
    saw::SawingProcess p(c);
    if (threads > 0) {
      p.advanceDem(6000);
    } else {
      for (int k = 0; k < 12; ++k) {
        omp_set_num_threads(1 + k % 3);
        p.advanceDem(500);
      }
    }
    const dem::World& w = p.world();
    const dem::GrainStore& g = w.grains();
    return State{g.pos,
                 g.vel,
                 g.angMom,
                 g.force,
                 w.wire().position,
                 w.stats().contacts,
                 w.grainPairs().size() + w.largePairs().size()};
  };
  const State one = run(1), two = run(2), changing = run(0);
  omp_set_num_threads(1);
  ASSERT_GT(static_cast<std::ptrdiff_t>(one.pos.size()), dem::kParallelMin);
  ASSERT_GT(one.contacts, 20u) << "too few touching pairs to test the accumulation";
  EXPECT_GT(static_cast<std::ptrdiff_t>(one.pairs), dem::kParallelMin);
  for (const State* other : {&two, &changing}) {
    SCOPED_TRACE(other == &two ? "two threads" : "a changing team");
    EXPECT_TRUE(sameBytes(one.pos, other->pos));
    EXPECT_TRUE(sameBytes(one.vel, other->vel));
    EXPECT_TRUE(sameBytes(one.angMom, other->angMom));
    EXPECT_TRUE(sameBytes(one.force, other->force));
    EXPECT_EQ(std::memcmp(&one.wire, &other->wire, sizeof(Vec3)), 0);
    EXPECT_EQ(one.contacts, other->contacts);
  }
}

TEST(ProcessSlow, DemObserverSeesIncreasingCountsAndChangesNothing) {
  // The progress hook of `kerf run`: inside each process step it is called
  // every K DEM steps with the steps done so far (K, 2K, ... below the period's total),
  // starting again in the next step; it only observes, so the state after two steps is
  // the same bytes as without it.
  const Config c = tinyConfig();
  saw::SawingProcess p(c);
  const int n = p.setup().demStepsPerPeriod;
  constexpr int kEvery = 50;
  ASSERT_GT(n, 3 * kEvery);  // several calls per step
  std::vector<std::pair<int, int>> calls;
  p.setDemObserver([&](int done, int total) { calls.emplace_back(done, total); }, kEvery);
  p.runStep();
  const std::size_t perStep = calls.size();
  EXPECT_EQ(perStep, static_cast<std::size_t>((n - 1) / kEvery));
  p.runStep();
  ASSERT_EQ(calls.size(), 2 * perStep);
  for (std::size_t i = 0; i < calls.size(); ++i) {
    const std::size_t k = i % perStep;  // index within its process step
    EXPECT_EQ(calls[i].first, static_cast<int>(k + 1) * kEvery) << "call " << i;
    EXPECT_EQ(calls[i].second, n) << "call " << i;
    if (k > 0) {
      EXPECT_GT(calls[i].first, calls[i - 1].first);
    }
    EXPECT_LT(calls[i].first, n);
  }
  saw::SawingProcess q(c);
  q.runStep();
  q.runStep();
  EXPECT_TRUE(sameBytes(p.world().grains().pos, q.world().grains().pos));
  EXPECT_TRUE(sameBytes(p.world().grains().angMom, q.world().grains().angMom));
  // An empty observer switches it off.
  p.setDemObserver({});
  p.runStep();
  EXPECT_EQ(calls.size(), 2 * perStep);
}

TEST(ProcessSlow, CheckpointOfTheSameStateIsTheSameFile) {
  // A run's checkpoint, restored into a fresh process and written again, gives the same
  // bytes: restoring loses nothing that saving stores. (Padding bytes in the file would
  // come back from it unchanged; CheckpointTest.PaddingBytesNeverReachTheFile is the
  // test that keeps them out.)
  const Config c = tinyConfig();
  const auto dir = std::filesystem::path(KERF_BINARY_DIR) / "test-runs" / "ckpt-same-file";
  std::filesystem::remove_all(dir);
  saw::SawingProcess p(c);
  p.runStep();
  p.runStep();
  {
    output::RunOutput out(dir / "a", c, -1);
    out.writeCheckpoint(p, 12.5);  // the run's wall time so far travels with it
  }
  saw::SawingProcess q(c);
  double wall = 0.0;
  ASSERT_EQ(output::loadRunCheckpoint(dir / "a", q, false, &wall), 2);
  EXPECT_EQ(wall, 12.5);
  EXPECT_EQ(q.lastForceSamples().size(), p.lastForceSamples().size());
  {
    output::RunOutput out(dir / "b", c, -1);
    out.writeCheckpoint(q, wall);
  }
  const std::string a = platform::readFile(dir / "a" / output::kCheckpointFile);
  const std::string b = platform::readFile(dir / "b" / output::kCheckpointFile);
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "checkpoints differ (" << a.size() << " and " << b.size() << " bytes)";
  // And the restored process steps on exactly as the original does.
  p.runStep();
  q.runStep();
  EXPECT_TRUE(sameBytes(p.world().grains().pos, q.world().grains().pos));
  EXPECT_EQ(p.steps().back().kerfWidth, q.steps().back().kerfWidth);
  std::filesystem::remove_all(dir);
}

namespace {
/// An archive for SawingProcess::serialize that rewrites the count of lost grains in
/// place, as a checkpoint of a longer run would hold it: every step record's
/// `grains_lost` (the records are the only vector of StepRecord) and the process's own
/// count (the first int after the feed, the first double after the partition records).
/// Had it found only one of them, checkRestored() would refuse the state for the count
/// and the last record disagreeing, and the replenishing case below would fail.
struct SetGrainsLost {
  int lost;
  int first = -1;  // the first record's count instead, where >= 0
  bool records = false, feed = false, count = false;
  template <class T>
  void operator()(T&) {}
  void operator()(std::vector<saw::StepRecord>& steps) {
    for (saw::StepRecord& r : steps) r.grainsLost = lost;
    if (first >= 0 && !steps.empty()) steps.front().grainsLost = first;
    records = true;
  }
  void operator()(double&) { feed = feed || records; }
  void operator()(int& v) {
    if (feed && !count) {
      v = lost;
      count = true;
    }
  }
};
}  // namespace

TEST(ProcessSlow, ARestoredCountOfLostGrainsIsBoundedOnlyWhereGrainsCannotComeBack) {
  // grains_lost counts departures since the start. Without replenish or the inflow's
  // moves, a grain leaves once, so the count is at most the grains there are; with them
  // the same grains leave again and again (the default run had lost 481 of its 480 by
  // step 269), and a checkpoint of such a run must resume. A count that falls from one
  // record to the next is refused in both cases.
  for (const bool comesBack : {false, true}) {
    SCOPED_TRACE(comesBack ? "replenish" : "no replenish");
    Config c = tinyConfig();
    c.grains.replenish = comesBack;
    saw::SawingProcess p(c);
    p.runStep();
    p.runStep();
    ASSERT_NO_THROW(p.checkRestored(2));
    const int all = c.grains.count;
    SetGrainsLost more{all + 1};
    p.serialize(more);
    ASSERT_TRUE(more.count) << "the test archive did not find the count of lost grains";
    EXPECT_EQ(p.steps().back().grainsLost, all + 1);
    if (comesBack) {
      EXPECT_NO_THROW(p.checkRestored(2));
    } else {
      const std::string what =
          kerf::testing::errorOf<std::runtime_error>([&] { p.checkRestored(2); });
      EXPECT_NE(what.find("grains_lost = " + std::to_string(all + 1)), std::string::npos) << what;
    }
    // The first record above the second: a count that fell.
    SetGrainsLost fallen{3, 4};
    p.serialize(fallen);
    const std::string fell =
        kerf::testing::errorOf<std::runtime_error>([&] { p.checkRestored(2); });
    EXPECT_NE(fell.find("step record 2 grains_lost = 3 is impossible; allowed: 4 to"),
              std::string::npos)
        << fell;
  }
}

TEST(ProcessSlow, ZoneBehindTheWireFollowsTheWire) {
  // grains.zone_behind_wire_um: the zone ends that far behind the wire centre and moves
  // with it. Grains are placed only ahead of that line; grains found behind it after a
  // step have left, and with replenish they are put back into the gap.
  Config c = tinyConfig();
  const double behind = 60.0;  // um; the initial flank ends are R0 = 82 um behind
  auto below = [&](const saw::SawingProcess& p) {  // grains wholly behind the line
    int n = 0;
    const auto& g = p.world().grains();
    for (std::size_t i = 0; i < g.size(); ++i) n += (g.pos[i].y() + g.radius[i]) * 1e6 < -behind;
    return n;
  };
  c.grains.zone_behind_wire_um = 0.0;
  saw::SawingProcess off(c);
  ASSERT_GT(below(off), 3) << "without the key grains fill the flanks to their ends";
  c.grains.zone_behind_wire_um = behind;
  {
    const saw::SawingProcess on(c);
    EXPECT_EQ(static_cast<int>(on.world().grains().size()), c.grains.count);
    for (const Vec3& q : on.world().grains().pos) EXPECT_GT(q.y() * 1e6, -behind);
  }
  // The same state in processes with the key: one step later exactly the grains that
  // the keyless process then holds behind the line are gone (the DEM period is the same).
  output::ArchiveWriter w;
  output::ArchiveSaver save{w};
  off.serialize(save);
  auto withKey = [&](bool replenish) {
    Config k = c;
    k.grains.replenish = replenish;
    auto p = std::make_unique<saw::SawingProcess>(k);
    output::ArchiveReader r(w.bytes());
    output::ArchiveLoader load{r};
    p->serialize(load);
    p->restored();
    p->runStep();
    return p;
  };
  const auto gone = withKey(false), refilled = withKey(true);
  off.runStep();
  const int expected = below(off);
  EXPECT_GT(expected, 3);
  EXPECT_EQ(off.steps().back().grainsLost, 0);
  EXPECT_EQ(gone->steps().back().grainsLost, expected);
  EXPECT_EQ(gone->steps().back().grainsInZone, c.grains.count - expected);
  EXPECT_EQ(below(*gone), 0);
  // Replenished: every lost grain is back in the zone or waits for a free spot (the
  // advanced wire has narrowed the gap, so a coarse grain may not fit at once); at least
  // half re-enter at once (43 of 44 here), and all are placed ahead of the line.
  const auto& last = refilled->steps().back();
  EXPECT_EQ(last.grainsLost, expected);
  EXPECT_EQ(last.grainsInZone + static_cast<int>(refilled->grainsWaiting()), c.grains.count);
  EXPECT_GE(last.grainsInZone - (c.grains.count - expected), expected / 2);
  EXPECT_EQ(below(*refilled), 0);
}

TEST(ProcessSlow, WireAdvancesUnderItsLoadAndGrainsStayInTheGap) {
  saw::SawingProcess p(tinyConfig());
  for (int s = 0; s < 3; ++s) p.runStep();
  const auto& st = p.steps();
  // The lapping force pushes the wire towards the front (+y): the feed grows.
  EXPECT_GT(st.back().feed, 0.0);
  // 3 x 0.3 us: grains move < 1 um in that time, so only grains placed at the open ends
  // can leave; a tenth would mean grains escape through the walls.
  EXPECT_LT(st.back().grainsLost, p.setup().sicGrains / 10);
  // Kerf wider than the wire (140 um) and finite (the initial kerf is 164 um wide and
  // moves by at most du* = 2 um per step).
  EXPECT_GT(st.back().kerfWidth, 140e-6);
  EXPECT_LT(st.back().kerfWidth, 1e-3);
}

namespace {
struct RunTotals {
  double removed = 0.0;  // sum of V0 over all events [m^3]
  int events = 0, frontEvents = 0;
  double feed = 0.0, kerfWidth = 0.0;
};

// A small end-to-end run: the tiny preset (L = 0.05 mm, 120 grains, softened contacts and
// thresholds scaled with L, see its deviations) for 20 process steps of 2 us.
RunTotals smallRun(double pressure_MPa, std::uint64_t seed) {
  Config c = config::presetConfig("tiny");
  c.wire.pressure_MPa = pressure_MPa;
  c.grains.seed = seed;
  saw::SawingProcess p(c);  // 120 grains: below dem::kParallelMin, one thread
  RunTotals t;
  for (int s = 0; s < 20; ++s) {
    p.runStep();
    for (const saw::RemovalEvent& e : p.lastEvents()) {
      t.removed += p.removal().removedVolume(e.maxForce);
      ++t.events;
      if (p.profile().isFront(e.partition)) ++t.frontEvents;
    }
  }
  t.feed = p.steps().back().feed;
  t.kerfWidth = p.steps().back().kerfWidth;
  return t;
}
}  // namespace

TEST(ProcessSlow, SmallRunRemovesAtTheFrontAndPrestonsTrendHolds) {
  // Two seeds per pressure: at 0.1 MPa a 20-step run has a handful of events, at 0.5 MPa
  // tens (measured 3 vs 30 for seed 1), so a factor 2 in removed volume is far outside
  // seed-to-seed noise while still a clear Preston trend (removal grows with pressure).
  RunTotals low, high;
  for (std::uint64_t seed : {1u, 2u}) {
    const RunTotals l = smallRun(0.1, seed), h = smallRun(0.5, seed);
    low.removed += l.removed;
    high.removed += h.removed;
    low.events += l.events;
    high.events += h.events;
    high.frontEvents += h.frontEvents;
    // The wire advances under its load; the kerf is wider than the wire and finite. (Not
    // "faster at the higher load": over 40 us the wire has mostly crossed the gap onto the
    // grain layer, and where it lands first is seed noise; measured 2.3 vs 4.2 um for one
    // seed with the Nassauer-Kuna law. Preston is the removed volume, asserted below.)
    EXPECT_GT(l.feed, 0.0);
    EXPECT_GT(h.feed, 0.0);
    EXPECT_GT(h.kerfWidth, 140e-6);
    EXPECT_LT(h.kerfWidth, 400e-6);
  }
  EXPECT_GT(high.events, 0);
  EXPECT_GT(high.removed, 0.0);
  // Events happen mostly at the front partitions (9-33), where the wire presses.
  EXPECT_GT(high.frontEvents, 0.8 * high.events);
  EXPECT_GT(high.removed, 2.0 * low.removed);
}

TEST(Process, WireAndIngotCoverTheWholePeriod) {
  // Regression: the wire prism was once placed at z = L instead of L/2, so grains in the
  // lower half of the period passed through the wire unseen.
  const Config c = tinyConfig();
  const saw::SawingProcess p(c);
  const double L = c.domain.length_mm * 1e-3;
  const auto& w = p.world();
  for (std::size_t k = 0; k < w.pieces().size(); ++k) {
    const Pose pose = w.piecePose(k);
    double zmin = 1e9, zmax = -1e9;
    for (const Vec3& v : w.shapes()[w.pieces()[k].shape].vertices()) {
      zmin = std::min(zmin, pose.toWorld(v).z());
      zmax = std::max(zmax, pose.toWorld(v).z());
    }
    EXPECT_LT(zmin, 0.0) << "piece " << k;
    EXPECT_GT(zmax, L) << "piece " << k;
  }
}

TEST(ProcessSlow, PrestonWireContactRemovesWhatTheGrainsRemovePerImpulse) {
  // A sparse zone and a narrow gap under a high load: the wire lands on the ingot within a
  // few steps. With wire.ingot_removal = "preston" its contact then removes, per unit of
  // normal impulse, the run's grain removal per unit of grain impulse (docs/MODEL.md 2);
  // with "none" it removes nothing. Both runs are identical until the first contact.
  Config c = sparseLoadedTiny();
  c.wire.ingot_removal = "preston";
  Config none = c;
  none.wire.ingot_removal = "none";
  saw::SawingProcess p(c), q(none);
  bool checked = false;
  for (int s = 0; s < 30 && !checked; ++s) {
    const saw::StepRecord& r = p.runStep();
    const saw::StepRecord& rn = q.runStep();
    EXPECT_EQ(rn.wireRemovedVolume, 0.0);
    double v = 0.0, impulse = 0.0;
    for (const auto& st : p.steps()) {
      v += st.removedVolume;
      impulse += st.grainImpulse;
    }
    if (r.wireLoadShare > 0.05 && v > 0.0) {
      ASSERT_GT(r.wireRemovedVolume, 0.0);
      // The wire's normal impulse is about share x F_L x dT: the share is |F_xy| of the
      // summed contact force (elastic and dashpot, the elements' normals a few degrees
      // apart), the impulse the elastic normal sum, so a factor 2 either way bounds the
      // difference between the two measures, not the closure.
      const double expected = v / impulse * r.wireLoadShare * p.setup().lappingForce * 1e-6;
      EXPECT_GT(r.wireRemovedVolume, 0.5 * expected);
      EXPECT_LT(r.wireRemovedVolume, 2.0 * expected);
      checked = true;
    }
  }
  EXPECT_TRUE(checked) << "the wire never carried load after a grain event in 30 steps";
}

TEST(ProcessSlow, TheWindowAndTheRateMemoryKeepTheProfileOnTheWiresMeshAndResume) {
  // ingot.remesh = "window" with a rate memory of 4 steps, under a load that makes the wire
  // advance: after every step the flanks end about R0 below the wire's centre and the
  // front's vertices lie on the layout's rays from it, no partition grows beyond twice its
  // initial length, and a process restored from a checkpoint steps on to the same bytes
  // (the memory is read from the partition records the checkpoint holds).
  Config c = sparseLoadedTiny();
  c.ingot.remesh = "window";
  c.removal.rate_memory_steps = 4;
  const double r0 = 0.5e-6 * c.wire.diameter_um + 1e-6 * c.ingot.initial_gap_um;
  saw::SawingProcess p(c);
  std::vector<double> l0;
  for (int k = 0; k < p.profile().partitionCount(); ++k) l0.push_back(p.profile().length(k));
  const auto dir = std::filesystem::path(KERF_BINARY_DIR) / "test-runs" / "window-memory";
  std::filesystem::remove_all(dir);
  int moved = 0;
  for (int s = 0; s < 12; ++s) {
    moved += p.runStep().moved ? 1 : 0;
    const auto v = p.profile().vertices();
    const Vec2 centre(p.world().wire().position.x(), 0.0);
    // The flanks end between R0 and R0 + one spacing (R0 / flank partitions) behind the
    // centre (heights set from R0 by one multiply-add: round-off far below 1e-15 m).
    const double spacing = r0 / c.ingot.flank_partitions;
    for (const Vec2& end : {v.front(), v.back()}) {
      EXPECT_LE(end.y(), -r0 + 1e-15) << s;
      EXPECT_GE(end.y(), -r0 - spacing - 1e-15) << s;
    }
    const int first = p.profile().frontFirst(), front = p.profile().frontLast() - first + 1;
    EXPECT_EQ(v[first].y(), 0.0) << s;  // the junctions level with the centre
    EXPECT_EQ(v[first + front].y(), 0.0) << s;
    for (int j = 1; j < front; ++j) {
      const double theta = std::numbers::pi * (1.0 - static_cast<double>(j) / front);
      const Vec2 d = v[first + j] - centre;
      // On the ray: the cross product with its direction vanishes to round-off of ~1e-4 m
      // coordinates times 1e-16.
      EXPECT_NEAR(d.x() * std::sin(theta) - d.y() * std::cos(theta), 0.0, 1e-18) << s << " " << j;
    }
    for (int k = 0; k < p.profile().partitionCount(); ++k)
      EXPECT_LE(p.profile().length(k), 2.0 * l0[k]) << s << " " << k;
    if (s == 8) {
      output::RunOutput out(dir, c, -1);
      out.writeCheckpoint(p, 0.0);
    }
  }
  EXPECT_GT(moved, 2);  // the test is about a profile that moves
  EXPECT_GT(p.steps().back().feed, 0.0);
  saw::SawingProcess q(c);
  ASSERT_EQ(output::loadRunCheckpoint(dir, q, false, nullptr), 9);
  for (int s = 9; s < 12; ++s) q.runStep();
  EXPECT_TRUE(sameBytes(p.world().grains().pos, q.world().grains().pos));
  const auto a = p.profile().vertices(), b = q.profile().vertices();
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end()));
  EXPECT_EQ(p.steps().back().scale, q.steps().back().scale);
  std::filesystem::remove_all(dir);
}

namespace {
// The hash (dem::StateHash) of everything a run's next steps depend on, as its checkpoint
// stores it (SawingProcess::serialize: the DEM state, the profile, the random state, the
// records, the feed, the waiting grains, the open events), then of the run's evaluation
// (Results) after `steps` process steps of `c` on `threads` threads.
struct ProcessHashes {
  std::uint64_t state = 0, results = 0;
  int events = 0;      // removal events over the run
  bool moved = false;  // the profile moved in a step
};
// A checkpoint's archive (output::ArchiveSaver), with each step's wall-clock time
// (StepRecord::wallSeconds, the one field that is not a result) set to 0.
struct WithoutWallClock {
  output::ArchiveSaver saver;
  template <class T>
  void operator()(const T& v) {
    if constexpr (std::is_same_v<T, std::vector<saw::StepRecord>>) {
      std::vector<saw::StepRecord> records = v;
      for (saw::StepRecord& r : records) r.wallSeconds = 0.0;
      saver(records);
    } else {
      saver(v);
    }
  }
};
ProcessHashes processHashes(const Config& c, int steps, int threads) {
  omp_set_num_threads(threads);  // the caller's choice (kerf run --threads)
  saw::SawingProcess p(c);
  ProcessHashes h;
  for (int s = 0; s < steps; ++s) {
    const saw::StepRecord& rec = p.runStep();
    h.events += rec.events;
    h.moved = h.moved || rec.moved;
  }
  output::ArchiveWriter w;
  WithoutWallClock archive{output::ArchiveSaver{w}};
  p.serialize(archive);
  const std::vector<std::byte> bytes = w.bytes();
  dem::StateHash state;
  state.add(std::span<const std::byte>(bytes));
  h.state = state.h;
  const saw::Results r = p.results();
  const double numbers[] = {r.sawingRate,
                            r.ratePerWireSpeed,
                            r.kerfWidth,
                            r.crackWidth,
                            r.meanKerfWidth,
                            r.initialKerfWidth,
                            r.frontMeanRate,
                            r.maxEventForce,
                            r.windowRemovalRate,
                            r.runRemovalRate,
                            r.removedVolume,
                            r.feedRate,
                            r.timeWeightedSawingRate,
                            r.equivalentFeedRate,
                            r.windowProcessTime,
                            r.windowWireLoadShare,
                            r.frontLagFraction,
                            r.windowWireRemovalShare};
  const int counts[] = {r.steps,
                        r.windowSteps,
                        r.windowEvents,
                        r.windowWireContactSteps,
                        r.windowWireBearingSteps,
                        r.grainsLost,
                        r.converged ? 1 : 0};
  dem::StateHash results;
  results.add(std::span<const double>(numbers));
  results.add(std::span<const int>(counts));
  results.add(std::span<const double>(r.meanRate));
  results.add(std::span<const double>(r.windowMaxForce));
  results.add(std::span<const double>(r.crackDepth));
  results.add(std::span<const char>(r.stopReason.data(), r.stopReason.size()));
  h.results = results.h;
  omp_set_num_threads(1);
  return h;
}

std::string hex(std::uint64_t h) {
  return fmt::format("0x{:016x}", h);
}
}  // namespace

// Golden bytes of the sawing process: the tiny preset as `kerf run --preset tiny` runs it,
// and the same with every other choice of the profile update, the remeshing, the event
// force and the wire's removal (ingot.update, ingot.remesh, removal.event_force,
// wire.ingot_removal), for three process steps on one and two threads (120 grains: the DEM
// step's loops run serially, DenseSceneOnTwoThreads... is their parallel test). A value that
// changes means that the results of kerf run changed: a change of them must be meant, and explained
// in its commit, with the new values copied from the failure's message. (The bytes hold for
// this compiler and libm, as in DeterminismGolden.)
TEST(ProcessSlow, TinyRunsGiveTheGoldenBytesOnOneAndTwoThreads) {
  Config other = config::presetConfig("tiny");
  other.ingot.update = "normal";
  other.ingot.remesh = other.ingot.remesh == "window" ? "material" : "window";
  other.removal.event_force = "total";
  other.wire.ingot_removal = other.wire.ingot_removal == "preston" ? "none" : "preston";
  struct Golden {
    const char* name;
    Config config;
    std::uint64_t state, results;
  };
  const Golden golden[] = {
      {"tiny", config::presetConfig("tiny"), 0x70fe97de47951bd1ULL, 0xbaa837e889a407bbULL},
      {"tiny, the other choices", other, 0x5c4248e3d76b181bULL, 0xa0426aca583a5203ULL},
  };
  for (const Golden& g : golden)
    for (int threads : {1, 2}) {
      SCOPED_TRACE(std::string(g.name) + ", " + std::to_string(threads) + " threads");
      const ProcessHashes h = processHashes(g.config, 3, threads);
      EXPECT_GT(h.events, 0);  // the removal ran: an event, and the profile moved
      EXPECT_TRUE(h.moved);
      EXPECT_EQ(h.state, g.state) << "state hash " << hex(h.state);
      EXPECT_EQ(h.results, g.results) << "results hash " << hex(h.results);
    }
}
