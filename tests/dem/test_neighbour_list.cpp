// Cell-list neighbour search (src/kerf/dem/neighbour_list.hpp) against an all-pairs
// reference, and the periodic helpers (src/kerf/dem/periodic.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kerf/dem/neighbour_list.hpp"
#include "kerf/dem/periodic.hpp"
#include "kerf/geom/random.hpp"

namespace {
using kerf::Vec3;
using kerf::dem::LargeBody;
using kerf::dem::minimumImage;
using kerf::dem::NeighbourList;
using kerf::dem::NeighbourPair;
using kerf::dem::wrapPeriodic;
using kerf::geom::Rng;

// ------------------------------------------------------------------ slow references

std::vector<NeighbourPair> bruteGrainPairs(const std::vector<Vec3>& pos,
                                           const std::vector<double>& r, double skin, double L) {
  std::vector<NeighbourPair> out;
  for (std::uint32_t a = 0; a < pos.size(); ++a) {
    for (std::uint32_t b = a + 1; b < pos.size(); ++b) {
      // Try the images explicitly instead of using minimumImage: an independent path.
      int bestShift = 0;
      double best = 1e300;
      for (int s = -1; s <= 1; ++s) {
        const double d = (pos[b] + Vec3(0, 0, s * L) - pos[a]).norm();
        if (d < best) {
          best = d;
          bestShift = s;
        }
      }
      if (best < r[a] + r[b] + skin) out.push_back({a, b, static_cast<std::int8_t>(bestShift)});
    }
  }
  return out;  // already sorted by (a, b)
}

std::vector<NeighbourPair> bruteLargePairs(const std::vector<Vec3>& pos,
                                           const std::vector<double>& r,
                                           const std::vector<LargeBody>& large, double skin,
                                           double L) {
  std::vector<NeighbourPair> out;
  for (std::uint32_t a = 0; a < pos.size(); ++a) {
    for (std::uint32_t b = 0; b < large.size(); ++b) {
      for (int s = -3; s <= 3; ++s) {
        if (large[b].spansZ && s != 0) continue;
        Vec3 lo = large[b].aabbMin, hi = large[b].aabbMax;
        lo.z() += s * L;
        hi.z() += s * L;
        Vec3 closest = pos[a].cwiseMax(lo).cwiseMin(hi);
        if (large[b].spansZ) closest.z() = pos[a].z();
        if ((closest - pos[a]).norm() < r[a] + skin)
          out.push_back({a, b, static_cast<std::int8_t>(s)});
      }
    }
  }
  return out;
}

// A packing with a wide size range: radii log-uniform over [rMin, rMax] (F400 grains of
// 32 um diameter next to 1 um debris), a quarter of them within 2 r_max of z = 0 or z = L.
struct Packing {
  std::vector<Vec3> pos;
  std::vector<double> r;
};
Packing makePacking(Rng& rng, int n, double rMin, double rMax, double L) {
  Packing p;
  for (int i = 0; i < n; ++i) {
    double z = rng.uniform(0.0, L);
    if (i % 4 == 0) z = wrapPeriodic(rng.uniform(-2.0 * rMax, 2.0 * rMax), L);
    p.pos.emplace_back(rng.uniform(-120e-6, 120e-6), rng.uniform(-90e-6, 110e-6), z);
    p.r.push_back(rMin * std::pow(rMax / rMin, rng.uniform()));
  }
  return p;
}

std::vector<LargeBody> makeLargeBodies(Rng& rng, double L) {
  std::vector<LargeBody> bodies;
  for (int i = 0; i < 30; ++i) {
    const Vec3 c(rng.uniform(-130e-6, 130e-6), rng.uniform(-100e-6, 120e-6), 0.0);
    const Vec3 half(rng.uniform(2e-6, 40e-6), rng.uniform(2e-6, 40e-6), 0.0);
    LargeBody b{c - half, c + half, i % 3 == 0};
    if (b.spansZ) {
      // z is to be ignored: give it a box that does not even cover the period.
      b.aabbMin.z() = 0.3 * L;
      b.aabbMax.z() = 0.4 * L;
    } else {
      // Pieces along z, many straddling z = 0 or z = L, some beyond it.
      const double z0 = rng.uniform(-0.3 * L, 1.1 * L);
      b.aabbMin.z() = z0;
      b.aabbMax.z() = z0 + rng.uniform(0.02, 0.35) * L;
    }
    bodies.push_back(b);
  }
  // The wire: one prism spanning the period, centred in the packing.
  bodies.push_back({Vec3(-70e-6, -70e-6, 0.0), Vec3(70e-6, 70e-6, L), true});
  return bodies;
}

// ------------------------------------------------------------------ periodic helpers

TEST(Periodic, WrapAndMinimumImage) {
  const double L = 1e-3;
  EXPECT_DOUBLE_EQ(wrapPeriodic(0.25e-3, L), 0.25e-3);
  EXPECT_NEAR(wrapPeriodic(1.25e-3, L), 0.25e-3, 1e-18);
  EXPECT_NEAR(wrapPeriodic(-0.25e-3, L), 0.75e-3, 1e-18);
  EXPECT_NEAR(wrapPeriodic(-3.25e-3, L), 0.75e-3, 1e-18);
  EXPECT_EQ(wrapPeriodic(L, L), 0.0);
  // Just below 0: z + L rounds to L, which must not be returned ([0, L) is half-open).
  const double w = wrapPeriodic(-1e-25, L);
  EXPECT_GE(w, 0.0);
  EXPECT_LT(w, L);
  EXPECT_NEAR(minimumImage(0.6e-3, L), -0.4e-3, 1e-18);
  EXPECT_NEAR(minimumImage(-0.6e-3, L), 0.4e-3, 1e-18);
  EXPECT_NEAR(minimumImage(0.2e-3, L), 0.2e-3, 1e-18);
  EXPECT_EQ(minimumImage(0.5e-3, L), -0.5e-3);  // [-L/2, L/2): +L/2 maps to -L/2
  EXPECT_EQ(minimumImage(-0.5e-3, L), -0.5e-3);
  Rng rng(3);
  for (int i = 0; i < 10000; ++i) {
    const double z = rng.uniform(-5.0, 5.0) * L;
    const double wz = wrapPeriodic(z, L);
    ASSERT_GE(wz, 0.0);
    ASSERT_LT(wz, L);
    ASSERT_NEAR(std::remainder(wz - z, L), 0.0, 1e-15);  // differs by a whole period
    const double m = minimumImage(z, L);
    ASSERT_GE(m, -0.5 * L);
    ASSERT_LT(m, 0.5 * L);
    ASSERT_NEAR(std::remainder(m - z, L), 0.0, 1e-15);
  }
}

// ------------------------------------------------------------------ cell list vs all pairs

TEST(NeighbourList, MatchesAllPairsOnWideSizeRangePackings) {
  Rng rng(42);
  for (int trial = 0; trial < 4; ++trial) {
    const double L = trial % 2 == 0 ? 1e-3 : 0.3e-3;
    const double skin = 1.5e-6;
    const Packing p = makePacking(rng, 3000, 0.5e-6, 16e-6, L);
    const std::vector<LargeBody> large = makeLargeBodies(rng, L);
    NeighbourList list;
    list.configure(skin, L);
    list.build(p.pos, p.r, large);
    const auto brute = bruteGrainPairs(p.pos, p.r, skin, L);
    const auto bruteLarge = bruteLargePairs(p.pos, p.r, large, skin, L);
    ASSERT_GT(brute.size(), 300u);  // the test has pairs to find, across z = 0 too
    ASSERT_GT(bruteLarge.size(), 300u);
    const std::vector<NeighbourPair> got(list.grainPairs().begin(), list.grainPairs().end());
    const std::vector<NeighbourPair> gotLarge(list.largePairs().begin(), list.largePairs().end());
    EXPECT_TRUE(got == brute) << "trial " << trial << ": " << got.size() << " vs " << brute.size();
    EXPECT_TRUE(gotLarge == bruteLarge)
        << "trial " << trial << ": " << gotLarge.size() << " vs " << bruteLarge.size();
    int across = 0;
    for (const auto& pr : brute) across += pr.shiftB != 0;
    EXPECT_GT(across, 20) << "pairs across the periodic boundary";
    int largeImages = 0;
    for (const auto& pr : bruteLarge) largeImages += pr.shiftB != 0;
    EXPECT_GT(largeImages, 20) << "grain-body pairs through a periodic image";
  }
}

TEST(NeighbourList, FewCellsAlongZGiveNoDuplicates) {
  // nz = 2: L = 2.5 cells; nz = 1: one big grain makes the cell wider than L/2, while the
  // many small grains still have unique minimum images.
  Rng rng(7);
  const double skin = 1e-6;
  for (int nzWanted : {2, 1}) {
    Packing p = makePacking(rng, 600, 0.5e-6, 3e-6, 1.0);
    double L = 0.0;
    if (nzWanted == 2) {
      L = 2.5 * (2.0 * 3e-6 + skin);
    } else {
      p.r[17] = 6e-6;  // cell = 13 um
      L = 20e-6;       // < 2 cells, > 2 (r_big + r_small + skin)
    }
    for (auto& x : p.pos) x.z() = wrapPeriodic(x.z() * 1e-3, L);
    // Squeeze x, y so there are many pairs per cell.
    for (auto& x : p.pos) x.head<2>() *= 0.3;
    NeighbourList list;
    list.configure(skin, L);
    list.build(p.pos, p.r, {});
    ASSERT_EQ(list.gridDims()[2], nzWanted);
    const auto brute = bruteGrainPairs(p.pos, p.r, skin, L);
    const std::vector<NeighbourPair> got(list.grainPairs().begin(), list.grainPairs().end());
    ASSERT_GT(brute.size(), 500u);
    EXPECT_TRUE(got == brute) << "nz " << nzWanted << ": " << got.size() << " vs " << brute.size();
  }
}

TEST(NeighbourList, StrayGrainDoesNotBlowUpTheGrid) {
  // One grain 1 m away: the cell count is capped (cells grow), results stay exact.
  Rng rng(11);
  Packing p = makePacking(rng, 200, 1e-6, 8e-6, 1e-3);
  p.pos[5] = Vec3(1.0, -1.0, 0.5e-3);
  NeighbourList list;
  list.configure(1e-6, 1e-3);
  list.build(p.pos, p.r, {});
  const auto dims = list.gridDims();
  EXPECT_LE(static_cast<double>(dims[0]) * dims[1] * dims[2], 4.0 * 200 + 64);
  const std::vector<NeighbourPair> got(list.grainPairs().begin(), list.grainPairs().end());
  EXPECT_TRUE(got == bruteGrainPairs(p.pos, p.r, 1e-6, 1e-3));
}

TEST(NeighbourList, PairAcrossThePeriodicBoundaryEqualsThePairInTheMiddle) {
  // Two grains 10 um apart in z, straddling z = 0, against the same two in the middle.
  const double L = 1e-3, skin = 1e-6;
  const std::vector<double> r = {6e-6, 5e-6};
  NeighbourList list;
  list.configure(skin, L);
  const std::vector<Vec3> middle = {Vec3(1e-6, 0, 0.5e-3 - 4e-6), Vec3(2e-6, 1e-6, 0.5e-3 + 6e-6)};
  list.build(middle, r, {});
  ASSERT_EQ(list.grainPairs().size(), 1u);
  EXPECT_EQ(list.grainPairs()[0].shiftB, 0);
  const std::vector<Vec3> across = {Vec3(1e-6, 0, L - 4e-6), Vec3(2e-6, 1e-6, 6e-6)};
  list.build(across, r, {});
  ASSERT_EQ(list.grainPairs().size(), 1u);
  // b's image z_b + L = L + 6 um is 10 um above a: the same geometry as in the middle.
  EXPECT_EQ(list.grainPairs()[0].shiftB, 1);
  const double dz = across[1].z() + list.grainPairs()[0].shiftB * L - across[0].z();
  EXPECT_NEAR(dz, middle[1].z() - middle[0].z(), 1e-18);
  // Swapped order: now b = 1 sits below the boundary and its image is shifted by -1.
  const std::vector<Vec3> swapped = {across[1], across[0]};
  list.build(swapped, r, {});
  ASSERT_EQ(list.grainPairs().size(), 1u);
  EXPECT_EQ(list.grainPairs()[0].shiftB, -1);
}

TEST(NeighbourList, DeterministicAndAllocationFreeOnRebuild) {
  Rng rng(5);
  const double L = 0.5e-3;
  const Packing p = makePacking(rng, 1000, 0.5e-6, 16e-6, L);
  const auto large = makeLargeBodies(rng, L);
  NeighbourList a, b;
  a.configure(1e-6, L);
  b.configure(1e-6, L);
  a.build(p.pos, p.r, large);
  b.build(p.pos, p.r, large);
  const std::vector<NeighbourPair> first(a.grainPairs().begin(), a.grainPairs().end());
  const std::vector<NeighbourPair> firstLarge(a.largePairs().begin(), a.largePairs().end());
  const auto* data = a.grainPairs().data();
  const auto* dataLarge = a.largePairs().data();
  a.build(p.pos, p.r, large);
  // Same input: same output, bit for bit, from the same or another object...
  EXPECT_TRUE(std::vector<NeighbourPair>(a.grainPairs().begin(), a.grainPairs().end()) == first);
  EXPECT_TRUE(std::vector<NeighbourPair>(b.grainPairs().begin(), b.grainPairs().end()) == first);
  EXPECT_TRUE(std::vector<NeighbourPair>(b.largePairs().begin(), b.largePairs().end()) ==
              firstLarge);
  // ...and the rebuild reused its buffers (no reallocation once warm).
  EXPECT_EQ(a.grainPairs().data(), data);
  EXPECT_EQ(a.largePairs().data(), dataLarge);
  EXPECT_EQ(a.rebuildCount(), 2u);
}

// ------------------------------------------------------------------ rebuild criterion

TEST(NeighbourList, RebuildCriterion) {
  const double L = 1e-3, skin = 2e-6;
  std::vector<Vec3> pos = {Vec3(0, 0, 0.5e-3), Vec3(20e-6, 0, L - 0.2e-6), Vec3(0, 30e-6, 1e-6)};
  const std::vector<double> r(3, 5e-6);
  NeighbourList list;
  list.configure(skin, L);
  EXPECT_TRUE(list.needsRebuild(pos, 0.0));  // never built
  list.build(pos, r, {});
  EXPECT_FALSE(list.needsRebuild(pos, 0.0));
  std::vector<Vec3> moved = pos;
  moved[0].x() += 0.49 * skin;
  EXPECT_FALSE(list.needsRebuild(moved, 0.0));
  moved[0].x() += 0.02 * skin;  // 0.51 skin
  EXPECT_TRUE(list.needsRebuild(moved, 0.0));
  // Crossing z = L wraps the coordinate by -L, but the grain moved only 0.4 skin.
  moved = pos;
  moved[1].z() = wrapPeriodic(moved[1].z() + 0.4 * skin, L);
  ASSERT_LT(moved[1].z(), 1e-6);
  EXPECT_FALSE(list.needsRebuild(moved, 0.0));
  // Large body and grain displacements add up: 0.2 + 0.25 < 0.5, 0.3 + 0.25 > 0.5 skin.
  moved = pos;
  moved[2].y() -= 0.25 * skin;
  EXPECT_FALSE(list.needsRebuild(moved, 0.2 * skin));
  EXPECT_TRUE(list.needsRebuild(moved, 0.3 * skin));
  EXPECT_TRUE(list.needsRebuild(pos, 0.51 * skin));
  // A grain removed: the list does not match the store any more.
  moved.pop_back();
  EXPECT_TRUE(list.needsRebuild(moved, 0.0));
}

TEST(NeighbourList, TheDriftPassDecisionIsTheRebuildTest) {
  // The step takes the largest displacement in its drift pass (displacementSq per grain) and
  // asks needsRebuildFrom: the same answer as needsRebuild over the positions, for random
  // moves around the half skin, wraps across z = L and large-body displacements.
  const double L = 0.2e-3, skin = 1e-6;
  Rng rng(7);
  std::vector<Vec3> pos(50);
  for (auto& p : pos) p = Vec3(rng.uniform(0, 100e-6), rng.uniform(0, 100e-6), rng.uniform(0, L));
  const std::vector<double> r(pos.size(), 3e-6);
  NeighbourList list;
  list.configure(skin, L);
  EXPECT_FALSE(list.canTrack(pos.size()));  // never built: the full test decides (true)
  list.build(pos, r, {});
  ASSERT_TRUE(list.canTrack(pos.size()));
  EXPECT_FALSE(list.canTrack(pos.size() - 1));
  int rebuilds = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Vec3> moved = pos;
    double maxSq = 0.0;
    for (std::size_t i = 0; i < moved.size(); ++i) {
      const double step = rng.uniform(0.0, 0.6 * skin) / std::sqrt(3.0);
      moved[i] +=
          Vec3(rng.uniform(-step, step), rng.uniform(-step, step), rng.uniform(-step, step));
      moved[i].z() = wrapPeriodic(moved[i].z(), L);
      maxSq = std::max(maxSq, list.displacementSq(i, moved[i]));
    }
    const double large = rng.uniform(0.0, 0.3 * skin);
    const bool full = list.needsRebuild(moved, large);
    rebuilds += full;
    ASSERT_EQ(list.needsRebuildFrom(maxSq, large), full) << "trial " << trial;
  }
  // Both answers occur, so the comparison is not of two constants.
  EXPECT_GT(rebuilds, 100);
  EXPECT_LT(rebuilds, 1900);
}

TEST(NeighbourList, NoContactIsMissedWhileNoRebuildIsNeeded) {
  // The guarantee the DEM relies on: as long as needsRebuild is false, every pair that
  // actually overlaps (distance < r_a + r_b, or a grain inside r of a box) is in the list.
  Rng rng(9);
  const double L = 0.4e-3, skin = 2e-6;
  Packing p = makePacking(rng, 1500, 0.5e-6, 10e-6, L);
  auto large = makeLargeBodies(rng, L);
  NeighbourList list;
  list.configure(skin, L);
  list.build(p.pos, p.r, large);
  const std::vector<NeighbourPair> listed(list.grainPairs().begin(), list.grainPairs().end());
  const std::vector<NeighbourPair> listedLarge(list.largePairs().begin(), list.largePairs().end());
  int checked = 0;
  for (int move = 0; move < 20; ++move) {
    // Random moves up to just below the half skin, the large bodies move by 0.
    std::vector<Vec3> moved = p.pos;
    for (auto& x : moved) {
      x += rng.unitVector() * 0.499 * skin * rng.uniform();
      x.z() = wrapPeriodic(x.z(), L);
    }
    ASSERT_FALSE(list.needsRebuild(moved, 0.0));
    const auto touching = bruteGrainPairs(moved, p.r, 0.0, L);
    const auto touchingLarge = bruteLargePairs(moved, p.r, large, 0.0, L);
    for (const auto& t : touching) {
      ASSERT_TRUE(std::binary_search(listed.begin(), listed.end(), t,
                                     [](const NeighbourPair& x, const NeighbourPair& y) {
                                       return x.a != y.a ? x.a < y.a : x.b < y.b;
                                     }));
      ++checked;
    }
    for (const auto& t : touchingLarge) {
      ASSERT_TRUE(std::find(listedLarge.begin(), listedLarge.end(), t) != listedLarge.end());
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000);
}

}  // namespace
