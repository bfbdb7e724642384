#pragma once
// `kerf bench`'s settings: the scene, its size, the timed steps and the threads (the command
// line, app/cmd_bench.cpp, fills them; the config of the preset comes with them).
#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace kerf::bench {

/// The benchmark scenes: the wire pressed into a kerf full of grains, the preset's process
/// scene after the wire has closed the gap, grains poured into a box under gravity.
inline constexpr std::array<std::string_view, 3> kScenes = {"channel", "sawing", "box"};

struct Options {
  std::string scene = "channel";  // one of kScenes
  int grains = 2000;              // channel and box
  int steps = 2000;
  int repeat = 1;   // timed rounds of `steps` after one warm-up; rates are their median
  int warmup = -1;  // -1: the scene's default (channel 20000, sawing 50000 or 0 --from, box 40000)
  int threads = 0;  // OpenMP threads; 0: the team as it is
  std::vector<int> threadCurve;  // every count timed from one prepared state
  double pressure_MPa = 5.0;     // channel
  double gravity = 1e7;          // box [m/s^2]
  double approachBoost = 10.0;   // sawing: lapping pressure factor while the wire closes the gap
  std::string from;              // sawing: a `kerf run` directory whose checkpoint is the state
  bool json = false;             // the report as one JSON line
};

}  // namespace kerf::bench
