// GrainStore's one list of arrays: reserve, add, compact, the length check and
// the checkpoint all walk it, so every array is in step with the others.
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "grain_arrays.hpp"
#include "kerf/dem/world.hpp"

using namespace kerf;
using dem::GrainArray;
using dem::GrainStore;

namespace {
std::vector<std::string> listed(GrainArray only) {
  GrainStore g;
  std::vector<std::string> names;
  GrainStore::forEachArray(g, [&](const char* name, auto&, GrainArray kind) {
    if (kind == only) names.emplace_back(name);
  });
  return names;
}

void addAt(GrainStore& g, double x) {
  g.add(static_cast<std::uint32_t>(g.size()), 0, dem::kSiliconCarbide, 0, 2.0, 1e-6, 0.5e-6,
        Vec3(1, 2, 3), Vec3(x, 0, 0), Quat::Identity());
}

// Records the address of every object a serialize() hands to its archive.
struct AddressArchive {
  std::set<const void*> seen;
  template <class T>
  void operator()(const T& v) {
    seen.insert(&v);
  }
};
}  // namespace

TEST(GrainStore, TheListNamesEveryArrayOnce) {
  // kGrainArrays is checked against the members (sizeof) and the list (consteval count)
  // at compile time; here the names: one each, the applied loads the only Applied array.
  const std::vector<std::string> state = listed(GrainArray::State);
  const std::vector<std::string> applied = listed(GrainArray::Applied);
  EXPECT_EQ(state.size() + applied.size(), dem::kGrainArrays);
  EXPECT_EQ(std::set<std::string>(state.begin(), state.end()).size(), state.size());
  EXPECT_EQ(applied, std::vector<std::string>{"externalForce"});
}

TEST(GrainStore, AddFillsEveryStateArrayAndAnAppliedOneOnlyInUse) {
  GrainStore g;
  addAt(g, 1.0);
  addAt(g, 2.0);
  GrainStore::forEachArray(g, [](const char* name, const auto& v, GrainArray kind) {
    EXPECT_EQ(v.size(), kind == GrainArray::State ? 2u : 0u) << name;
  });
  EXPECT_NO_THROW(g.checkArrays());
  EXPECT_EQ(g.invMass[1], 0.5);
  EXPECT_EQ(g.pos[1], Vec3(2, 0, 0));
  EXPECT_EQ(g.vel[1], Vec3::Zero());
  EXPECT_EQ(g.dragLin[1], 0.0);
  // Applied loads in use: a new grain gets a zero load, so the array stays in step.
  g.externalForce.assign(2, Vec3(0, -1, 0));
  addAt(g, 3.0);
  ASSERT_EQ(g.externalForce.size(), 3u);
  EXPECT_EQ(g.externalForce[2], Vec3::Zero());
  EXPECT_NO_THROW(g.checkArrays());
}

TEST(GrainStore, CompactMovesEveryArrayAlike) {
  // Every array filled with values that differ per array and grain: after dropping the
  // middle grain, entry 1 of every array (State or Applied) holds what entry 2 held.
  GrainStore g;
  kerf::testing::fillDistinct(g, 3);
  const auto third = kerf::testing::arrayBytes(g, 2), first = kerf::testing::arrayBytes(g, 0);
  const std::vector<std::uint8_t> keep{1, 0, 1};
  const std::vector<int> map = g.compact(keep);
  EXPECT_EQ(map, (std::vector<int>{0, -1, 1}));
  EXPECT_EQ(kerf::testing::arrayBytes(g, 1), third);
  EXPECT_EQ(kerf::testing::arrayBytes(g, 0), first);
  EXPECT_NO_THROW(g.checkArrays());
  g.reserve(50);
  GrainStore::forEachArray(g, [](const char* name, const auto& v, GrainArray kind) {
    if (kind == GrainArray::State) {
      EXPECT_GE(v.capacity(), 50u) << name;
    }
  });
}

TEST(GrainStore, AnArrayOutOfStepIsNamedAndStopsPrepare) {
  dem::World w(dem::WorldParams{});
  w.addShape(geom::ConvexPolyhedron::box(Vec3(1e-6, 1e-6, 1e-6)));
  addAt(w.grains(), 1.0);
  w.grains().vel.emplace_back(Vec3::Zero());  // grown by hand
  try {
    w.grains().checkArrays();
    ADD_FAILURE() << "two velocities for one grain passed the check";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("'vel' holds 2 entries for 1 grains"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(w.prepare(), std::logic_error);
  // An Applied array is none or one per grain.
  w.grains().vel.pop_back();
  w.grains().externalForce.assign(3, Vec3::Zero());
  EXPECT_THROW(w.grains().checkArrays(), std::logic_error);
}

TEST(GrainStore, EveryStateArrayReachesTheCheckpoint) {
  // World::serialize hands every State array of the list to the archive (and no Applied
  // one: loads belong to the scene that applies them). A new array added to the list is
  // covered here without a change to this test; tests/output's round trip checks the bytes.
  dem::World w(dem::WorldParams{});
  kerf::testing::fillDistinct(w.grains(), 2);
  w.grains().externalForce.clear();
  AddressArchive ar;
  w.serialize(ar);
  const GrainStore& g = w.grains();
  GrainStore::forEachArray(g, [&](const char* name, const auto& v, GrainArray kind) {
    EXPECT_EQ(ar.seen.count(&v), kind == GrainArray::State ? 1u : 0u) << name;
  });
}
