// The bench library (src/kerf/bench/): a prepared scene's kept state, restored into fresh
// scenes, continues the same way in each of them (what --thread-curve relies on), and the
// measurement counts what the steps did. No speed is asserted.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "kerf/bench/measure.hpp"
#include "kerf/bench/scenes.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/platform/team_size.hpp"

namespace {

using namespace kerf;

bench::Options tinyScene(const std::string& scene, int grains, int warmup) {
  bench::Options o;
  o.scene = scene;
  o.grains = grains;
  o.warmup = warmup;
  o.steps = 5;
  o.repeat = 2;
  return o;
}

std::string hashOf(const bench::PreparedScene& ps) {
  return bench::stateHash(ps.scene.world->currentGrains());
}

// The measurement of `o.repeat` rounds of `o.steps` steps: every step counted, and the
// steps moved the grains away from the state they started in.
void expectMeasuredSteps(const bench::Measured& m, const bench::Options& o,
                         const std::string& start) {
  EXPECT_EQ(m.roundRates.size(), static_cast<std::size_t>(o.repeat));
  EXPECT_EQ(m.t.after.steps - m.t.before.steps, static_cast<std::uint64_t>(o.steps) * o.repeat);
  EXPECT_EQ(m.grains, o.grains);
  EXPECT_NE(m.hash, start);
}

/// Both scenes start from the bits of `prepared` and step (one thread) to the same bits and
/// contacts.
void expectSameContinuation(const bench::PreparedScene& prepared, const bench::PreparedScene& a,
                            const bench::PreparedScene& b, const bench::Options& o) {
  const std::string start = hashOf(prepared);
  EXPECT_EQ(hashOf(a), start);
  EXPECT_EQ(hashOf(b), start);
  const bench::Measured ma = bench::measure(a.scene, o, 1);
  const bench::Measured mb = bench::measure(b.scene, o, 1);
  expectMeasuredSteps(ma, o, start);
  EXPECT_EQ(mb.hash, ma.hash);
  EXPECT_EQ(mb.t.contactsPerStep, ma.t.contactsPerStep);
}

}  // namespace

TEST(BenchScenes, ABoxRestoredFromItsStateContinuesAsTheOriginal) {
  // A bare world: its checkpoint holds all of its state, so a fresh box loaded with it steps
  // to the same bits as the box it was taken from.
  platform::setTeamSize(1);
  const bench::Options o = tinyScene("box", 20, 500);
  const Config c = config::presetConfig("quick");
  const bench::PreparedScene prepared = bench::prepareScene(o, c);
  const bench::PreparedScene restored =
      bench::restoredScene(prepared, bench::sceneState(prepared), o, c);
  expectSameContinuation(prepared, prepared, restored, o);
}

TEST(BenchScenes, ProcessScenesRestoredFromOneStateContinueAlike) {
  // The channel scene is a sawing process: two fresh processes loaded with its kept state
  // start from the same grains and step to the same bits.
  const bench::Options o = tinyScene("channel", 60, 100);
  const Config c = config::presetConfig("quick");
  platform::setTeamSize(1);
  const bench::PreparedScene prepared = bench::prepareScene(o, c);
  const std::vector<std::byte> state = bench::sceneState(prepared);
  const bench::PreparedScene first = bench::restoredScene(prepared, state, o, c);
  const bench::PreparedScene second = bench::restoredScene(prepared, state, o, c);
  expectSameContinuation(prepared, first, second, o);
}

TEST(BenchScenes, AnUnknownSceneIsRefusedNamingTheScenes) {
  bench::Options o;
  o.scene = "pile";
  try {
    bench::prepareScene(o, config::presetConfig("quick"));
    FAIL() << "an unknown scene was prepared";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("allowed: channel, sawing, box"), std::string::npos)
        << e.what();
  }
}
