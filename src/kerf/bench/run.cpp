#include "kerf/bench/run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kerf/bench/measure.hpp"
#include "kerf/bench/scenes.hpp"
#include "kerf/platform/exit_codes.hpp"
#include "kerf/platform/team_size.hpp"

namespace kerf::bench {
namespace {

using platform::kFailed;
using platform::kOk;

// --thread-curve: the scene prepared once (on the most threads asked for), its state kept,
// and every count timed from that state in a fresh scene, so that the counts differ in
// nothing but the threads and must end in the same state_hash. Exit 1 where they do not.
int threadCurve(const Options& o, const Config& c) {
  const int most = *std::max_element(o.threadCurve.begin(), o.threadCurve.end());
  platform::setTeamSize(most);
  const PreparedScene prepared = prepareScene(o, c);
  const std::vector<std::byte> state = sceneState(prepared);
  std::vector<Measured> curve;
  for (const int asked : o.threadCurve) {
    // The team the steps get (1 in a build without OpenMP), as the single-count path reports.
    const int threads = platform::setTeamSize(asked);
    const PreparedScene ps = restoredScene(prepared, state, o, c);
    curve.push_back(measure(ps.scene, o, threads));
  }
  bool same = true;
  for (const auto& m : curve) same &= m.hash == curve.front().hash;
  const double base = curve.front().stepsPerSecond;
  if (o.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& m : curve) {
      nlohmann::json r = measuredJson(m);
      r["speedup"] = m.stepsPerSecond / base;
      rows.push_back(r);
    }
    nlohmann::json j{{"scene", o.scene},
                     {"preset", c.name},
                     {"grains", curve.front().grains},
                     {"steps", o.steps},
                     {"repeat", o.repeat},
                     {"warmup", prepared.warmup},
                     {"time_step_s", prepared.timeStep},
                     {"thread_curve", rows},
                     {"same_state_hash", same}};
    if (!prepared.scene.setup.is_null()) j["setup"] = prepared.scene.setup;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("scene %s (%s): %d grains, %d steps x %d rounds from one state\n", o.scene.c_str(),
                c.name.c_str(), static_cast<int>(curve.front().grains), o.steps, o.repeat);
    for (const auto& m : curve)
      std::printf("  speedup %.2f: %s\n", m.stepsPerSecond / base, measuredLine(m).c_str());
  }
  if (!same) {
    std::fprintf(stderr,
                 "kerf bench: the thread counts ended in different states (state_hash): the "
                 "results depend on the thread count\n");
    return kFailed;
  }
  return kOk;
}

}  // namespace

int run(const Options& o, const Config& c) {
  // The set-up grows faster than the grain count (placing them, the warm-up): say so first.
  const std::string what = o.scene != "sawing" ? fmt::format("{} grains", o.grains)
                           : o.from.empty()    ? "preset " + c.name
                                               : "from " + o.from;
  std::fprintf(stderr,
               "kerf bench: setting up the %s scene (%s) and its warm-up; then %d timed "
               "steps x %d round%s\n",
               o.scene.c_str(), what.c_str(), o.steps, o.repeat, o.repeat == 1 ? "" : "s");
  if (!o.threadCurve.empty()) return threadCurve(o, c);
  const int threads = platform::setTeamSize(o.threads);
  const PreparedScene prepared = prepareScene(o, c);
  const Measured m = measure(prepared.scene, o, threads);
  if (o.json) {
    nlohmann::json j = measuredJson(m);
    j.update({{"scene", o.scene},
              {"preset", c.name},
              {"grains", m.grains},
              {"steps", o.steps},
              {"repeat", o.repeat},
              {"warmup", prepared.warmup},
              {"time_step_s", prepared.timeStep}});
    if (!prepared.scene.setup.is_null()) j["setup"] = prepared.scene.setup;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("scene %s (%s): %d grains, %s\n", o.scene.c_str(), c.name.c_str(),
                static_cast<int>(m.grains), measuredLine(m).c_str());
  }
  return kOk;
}

}  // namespace kerf::bench
