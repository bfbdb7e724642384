// The dem state through the checkpoint archive (World::serialize): every State
// array of GrainStore's list, the wire, the clock, the counters and the pair histories
// come back bit for bit; a restored state that no run could have written is refused by
// World::checkState with the field named.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/grain_arrays.hpp"
#include "kerf/dem/world.hpp"
#include "kerf/output/checkpoint.hpp"

using namespace kerf;

namespace {
dem::World sampleWorld() {
  dem::World w(dem::WorldParams{});
  kerf::testing::fillDistinct(w.grains(), 3);
  w.grains().externalForce.clear();  // Applied: not part of the state
  w.wire().position = Vec3(1e-6, -2e-6, 5e-4);
  w.wire().velocity = Vec3(0.1, 0.2, 5.0);
  w.wire().contactForce = Vec3(-1e-3, 2e-3, 0.0);
  w.setTime(1.25e-6);
  w.stats().steps = 1234;
  w.stats().neighbourRebuilds = 17;
  w.stats().overlapWarnings = 3;
  std::vector<dem::PairState> grainPairs(2), largePairs(1);
  grainPairs[0].a = 0;
  grainPairs[0].b = 1;
  grainPairs[0].shift = -1;
  grainPairs[0].cache.valid = true;
  grainPairs[0].cache.axisWorld = Vec3(0.6, 0.8, 0.0);
  grainPairs[0].spring = Vec3(1e-9, -2e-9, 3e-9);
  grainPairs[0].touching = true;
  grainPairs[1].a = 1;
  grainPairs[1].b = 2;
  largePairs[0].a = 2;
  largePairs[0].b = 0;
  largePairs[0].spring = Vec3(4e-9, 0.0, 0.0);
  w.setPairHistory(grainPairs, largePairs);
  return w;
}

std::vector<std::byte> save(dem::World& w) {
  output::ArchiveWriter writer;
  output::ArchiveSaver saver{writer};
  w.serialize(saver);
  return writer.bytes();
}

std::string bytes(const void* p, std::size_t n) {
  return std::string(static_cast<const char*>(p), n);
}
std::string pairBytes(std::span<const dem::PairState> pairs) {
  std::string out;
  for (const dem::PairRecord& r : dem::toRecords(pairs)) {
    // Field by field (PairRecord has padding).
    dem::PairRecord::fields(r, [&out](const auto& f) { out += bytes(&f, sizeof f); });
  }
  return out;
}
}  // namespace

TEST(WorldCheckpoint, EveryStateArrayAndTheWorldStateRoundTripBitExact) {
  dem::World a = sampleWorld();
  const std::vector<std::byte> payload = save(a);
  dem::World b(dem::WorldParams{});
  output::ArchiveReader reader(payload, "world");
  output::ArchiveLoader loader{reader};
  b.serialize(loader);
  reader.expectEnd();
  // Every State array of the list, by name: a new one in the list is checked here too.
  auto stateOnly = [](const dem::GrainStore& g) {
    auto all = kerf::testing::arrayBytes(g);
    dem::GrainStore::forEachArray(g, [&all](const char* name, const auto&, dem::GrainArray kind) {
      if (kind != dem::GrainArray::State) all.erase(name);
    });
    return all;
  };
  const auto before = stateOnly(a.grains()), after = stateOnly(b.grains());
  ASSERT_EQ(before.size(), dem::kGrainArrays - 1);
  for (const auto& [name, data] : before) {
    EXPECT_FALSE(data.empty()) << name;
    EXPECT_EQ(after.at(name), data) << name;
  }
  EXPECT_TRUE(b.grains().externalForce.empty());
  EXPECT_NO_THROW(b.grains().checkArrays());
  EXPECT_EQ(bytes(&b.wire().position, sizeof(Vec3)), bytes(&a.wire().position, sizeof(Vec3)));
  EXPECT_EQ(bytes(&b.wire().velocity, sizeof(Vec3)), bytes(&a.wire().velocity, sizeof(Vec3)));
  EXPECT_EQ(bytes(&b.wire().contactForce, sizeof(Vec3)),
            bytes(&a.wire().contactForce, sizeof(Vec3)));
  EXPECT_EQ(b.time(), a.time());
  EXPECT_EQ(b.stats().steps, 1234u);
  EXPECT_EQ(b.stats().neighbourRebuilds, 17u);
  EXPECT_EQ(b.stats().overlapWarnings, 3u);
  EXPECT_EQ(pairBytes(b.grainPairs()), pairBytes(a.grainPairs()));
  EXPECT_EQ(pairBytes(b.largePairs()), pairBytes(a.largePairs()));
  // Saving again gives the same bytes (saving passes the histories through their records).
  EXPECT_EQ(save(b), payload);
}

TEST(WorldCheckpoint, ImpossibleRestoredStatesAreNamed) {
  // A state that passes as a file but no run wrote: each is refused with the field named.
  auto expectRefused = [](dem::World& w, const std::string& mention) {
    try {
      w.checkState();
      ADD_FAILURE() << "accepted; expected a message naming " << mention;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  };
  auto valid = [] {
    dem::World w = sampleWorld();
    dem::GrainStore& g = w.grains();
    for (std::size_t i = 0; i < g.size(); ++i) g.rot[i] = Quat::Identity();
    w.pieces().push_back(dem::Piece{});  // the grain-piece pair's piece
    return w;
  };
  {
    dem::World w = valid();
    EXPECT_NO_THROW(w.checkState());
  }
  {
    dem::World w = valid();
    w.grains().pos[1].x() = std::nan("");
    expectRefused(w, "grain 1 vector");
  }
  {
    dem::World w = valid();
    w.grains().mass[2] = -1.0;
    expectRefused(w, "positive and finite");
  }
  {
    dem::World w = valid();
    w.grains().rot[0] = Quat(2, 0, 0, 0);
    expectRefused(w, "unit quaternion");
  }
  {
    dem::World w = valid();
    w.grains().lc.pop_back();
    expectRefused(w, "'lc' holds 2 entries for 3 grains");
  }
  {
    dem::World w = valid();
    std::vector<dem::PairState> pairs(1);
    pairs[0].a = 2;
    pairs[0].b = 1;  // a < b expected
    w.setPairHistory(pairs, {});
    expectRefused(w, "grain pair: second grain");
  }
  {
    dem::World w = valid();
    w.wire().velocity.y() = INFINITY;
    expectRefused(w, "wire velocity");
  }
}
