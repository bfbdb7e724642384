#pragma once
// `kerf bench`: its options and the box scene (app/bench_box.cpp), shared by the command
// (app/cmd_bench.cpp) and the scene it builds.
#include <memory>
#include <string>
#include <vector>

#include "kerf/dem/world.hpp"
#include "kerf/saw/config.hpp"

namespace kerf::app {

struct BenchOptions {
  std::string scene = "channel";
  std::string preset;             // "" the embedded default (quick)
  std::vector<std::string> sets;  // --set KEY=VALUE on top of the preset
  int grains = 2000;              // channel and box
  int steps = 2000;
  int repeat = 1;   // timed rounds of `steps` after one warm-up; rates are their median
  int warmup = -1;  // -1: the scene's default (channel 20000, sawing 50000, box 40000)
  int threads = 0;
  std::vector<int> threadCurve;  // --thread-curve: every count timed from one prepared state
  double pressure_MPa = 5.0;     // channel
  double gravity = 1e7;          // box [m/s^2]
  double approachBoost = 10.0;   // sawing: lapping pressure factor while the wire closes the gap
  bool json = false;
  // Which options the user gave (a scene refuses those that do not apply to it).
  bool grainsGiven = false, pressureGiven = false, gravityGiven = false, boostGiven = false;
};

/// The box scene: the world and the facts the report gives (SI).
struct BoxScene {
  std::unique_ptr<dem::World> world;
  double width = 0.0, height = 0.0, fillHeight = 0.0, meanMass = 0.0, d50 = 0.0;
};

/// N grains of the preset poured into a closed box under gravity (see bench_box.cpp).
BoxScene makeBox(const BenchOptions& o, const Config& c);

}  // namespace kerf::app
