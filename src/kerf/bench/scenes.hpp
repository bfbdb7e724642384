#pragma once
// `kerf bench`'s scenes, built and warmed up (channel and sawing: scenes.cpp; box: box.cpp),
// and their state kept and restored, so that every count of a thread curve is timed from the
// very same state.
#include <cstddef>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "kerf/bench/options.hpp"
#include "kerf/dem/world.hpp"
#include "kerf/saw/config.hpp"
#include "kerf/saw/process.hpp"

namespace kerf::bench {

/// What a scene hands to the timing: how to advance one DEM step and the world it runs.
struct Scene {
  std::function<void()> step;
  const dem::World* world = nullptr;
  nlohmann::json setup;  // scene facts for the report (untimed preparation)
};

/// The box scene: the world and the facts the report gives (SI).
struct BoxScene {
  std::unique_ptr<dem::World> world;
  double width = 0.0, height = 0.0, fillHeight = 0.0, meanMass = 0.0, d50 = 0.0;
};

/// `o.grains` grains of the preset poured into a closed box under gravity (see box.cpp).
BoxScene makeBox(const Options& o, const Config& c);

/// The channel scene's config: the preset's contact model and grains, `o.grains` of them in a
/// domain long enough for 2400 grains per mm of wire, under `o.pressure_MPa`.
Config channelConfig(const Options& o, Config c);

/// A scene built and warmed up: what is timed, and what keeps it alive.
struct PreparedScene {
  Scene scene;
  std::unique_ptr<saw::SawingProcess> process;  // channel and sawing
  BoxScene box;
  int warmup = 0;  // the warm-up steps it ran (the scene's default for o.warmup < 0)
  double timeStep = 0.0;
};

/// Builds the scene `o.scene` of config `c` and runs its untimed warm-up.
PreparedScene prepareScene(const Options& o, const Config& c);

/// The scene's state (a process's checkpoint, or the box world's), through the checkpoint
/// serializer.
std::vector<std::byte> sceneState(const PreparedScene& ps);

/// A fresh scene of the same set-up as `from` in the state `bytes` (sceneState), as a resumed
/// run continues a checkpoint.
PreparedScene restoredScene(const PreparedScene& from, const std::vector<std::byte>& bytes,
                            const Options& o, const Config& c);

}  // namespace kerf::bench
