// `kerf bench`'s channel and sawing scenes, the preparation of every scene (box: box.cpp)
// and the kept and restored state of a prepared one.
#include "kerf/bench/scenes.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "kerf/output/checkpoint.hpp"
#include "kerf/output/run_files.hpp"

namespace kerf::bench {

// ---------------------------------------------------------------------------------------
// channel: F800 grains in a narrow kerf (gap 12 um, the quick preset's) at 2400 grains per
// mm of wire, about as dense as random placement allows there; the contact model of the
// preset (default quick: stiffness x 0.04; the cost per contact does not depend on it) and
// a 5 MPa lapping pressure, so that the wire crosses the gap and packs the grains against
// the front during the warm-up.
Config channelConfig(const Options& o, Config c) {
  c.grains.count = o.grains;
  c.domain.length_mm = std::max(0.05, o.grains / 2400.0);
  c.wire.pressure_MPa = o.pressure_MPa;
  c.process.period_us = 1.0;
  return c;
}

namespace {

// The state of anything with serialize() (a process, a world) through the checkpoint
// serializer, and that state loaded into a fresh one (`source` names it in a loader's
// error), as a checkpoint is saved and resumed.
template <class T>
std::vector<std::byte> stateOf(T& x) {  // saving only reads x
  output::ArchiveWriter w;
  output::ArchiveSaver saver{w};
  x.serialize(saver);
  return w.bytes();
}

template <class T>
void loadState(T& x, const std::vector<std::byte>& bytes, const char* source) {
  output::ArchiveReader r(bytes, source);
  output::ArchiveLoader loader{r};
  x.serialize(loader);
  r.expectEnd();
}

// A fresh process of config `c` in the state `bytes`, as a resumed run continues.
std::unique_ptr<saw::SawingProcess> processInState(const Config& c,
                                                   const std::vector<std::byte>& bytes,
                                                   const char* source) {
  auto p = std::make_unique<saw::SawingProcess>(c);
  loadState(*p, bytes, source);
  p->restored();
  return p;
}

// ---------------------------------------------------------------------------------------
// sawing: the preset's own process scene once the wire has closed the initial gap. Crossing
// the gap under the preset's lapping force takes tens of microseconds of DEM time (about
// 10^6 DEM steps at the paper's scale), so the approach runs the same set-up under
// --approach-boost (default 10) times the lapping pressure until the wire has stalled on the grains
// (its velocity towards the front below kStallFraction of its peak); that state (grains, wire,
// contact histories, through the checkpoint serializer) then continues under the preset's
// own pressure and settles for the warm-up steps before the timed steps. The ingot stays
// fixed (SawingProcess::advanceDem: no removal), as within one process step.
constexpr double kStallFraction = 0.1;
constexpr int kApproachChunk = 200;          // DEM steps between looks at the wire
constexpr long kApproachMaxSteps = 4000000;  // a bound: a set-up whose wire never stalls

double wireGap(const saw::SawingProcess& p) {
  const Vec3& w = p.world().wire().position;
  return p.profile().distanceTo(Vec2(w.x(), w.y())) - p.params().wireRadius;
}

std::unique_ptr<saw::SawingProcess> sawingProcess(const Options& o, const Config& c,
                                                  nlohmann::json& setup) {
  Config fast = c;
  fast.wire.pressure_MPa *= o.approachBoost;
  saw::SawingProcess approach(fast);
  const double gap0 = wireGap(approach);
  double peak = 0.0;
  long steps = 0;
  for (;;) {
    approach.advanceDem(kApproachChunk);
    steps += kApproachChunk;
    const double vy = approach.world().wire().velocity.y();
    peak = std::max(peak, vy);
    if (peak > 0.0 && vy < kStallFraction * peak) break;
    if (steps >= kApproachMaxSteps)
      throw std::runtime_error(fmt::format(
          "sawing scene: the wire did not stall on the grains within {} DEM steps of the approach "
          "(wire gap {:.2f} um of {:.2f} um at the start)",
          steps, wireGap(approach) * 1e6, gap0 * 1e6));
  }
  auto p = processInState(c, stateOf(approach), "sawing scene approach");
  setup = {{"approach_pressure_MPa", fast.wire.pressure_MPa},
           {"approach_steps", steps},
           {"approach_peak_wire_speed_m_s", peak},
           {"initial_wire_gap_um", gap0 * 1e6},
           {"wire_gap_after_approach_um", wireGap(*p) * 1e6},
           {"pressure_MPa", c.wire.pressure_MPa},
           {"length_mm", c.domain.length_mm},
           {"dem_steps_per_period", p->setup().demStepsPerPeriod}};
  return p;
}

// sawing --from DIR: the run's own state at its last checkpoint, the process as the next
// process step starts it (the ingot fixed, as within that step). Its contacts are the real
// process's, where the approach above gives a lower bound of them at the paper's scale.
std::unique_ptr<saw::SawingProcess> sawingProcessFromRun(const Options& o, const Config& c,
                                                         nlohmann::json& setup) {
  auto p = std::make_unique<saw::SawingProcess>(c);
  const int step = output::loadRunCheckpoint(o.from, *p, /*branch=*/true);
  setup = {{"from_run", o.from},
           {"from_step", step},
           {"grains_in_zone", p->world().grains().size()},
           {"wire_gap_at_checkpoint_um", wireGap(*p) * 1e6},
           {"pressure_MPa", c.wire.pressure_MPa},
           {"length_mm", c.domain.length_mm},
           {"dem_steps_per_period", p->setup().demStepsPerPeriod}};
  return p;
}

}  // namespace

std::vector<std::byte> sceneState(const PreparedScene& ps) {
  return ps.process ? stateOf(*ps.process) : stateOf(*ps.box.world);
}

PreparedScene restoredScene(const PreparedScene& from, const std::vector<std::byte>& bytes,
                            const Options& o, const Config& c) {
  PreparedScene ps;
  ps.scene.setup = from.scene.setup;
  ps.warmup = from.warmup;
  ps.timeStep = from.timeStep;
  if (from.process) {
    ps.process = processInState(from.process->config(), bytes, "bench scene state");
    saw::SawingProcess* p = ps.process.get();
    ps.scene.world = &p->world();
    ps.scene.step = [p] { p->advanceDem(1); };
  } else {
    ps.box = makeBox(o, c);
    dem::World* w = ps.box.world.get();
    loadState(*w, bytes, "bench scene state");
    w->prepare();
    ps.scene.world = w;
    ps.scene.step = [w] { w->step(); };
  }
  return ps;
}

PreparedScene prepareScene(const Options& o, const Config& c) {
  if (std::find(kScenes.begin(), kScenes.end(), o.scene) == kScenes.end())
    throw std::invalid_argument("bench scene '" + o.scene +
                                "': unknown; allowed: channel, sawing, box");
  PreparedScene ps;
  Scene& scene = ps.scene;
  int& warmup = ps.warmup;
  warmup = o.warmup;
  if (o.scene == "box") {
    if (warmup < 0) warmup = 40000;
    ps.box = makeBox(o, c);
    const BoxScene& box = ps.box;
    dem::World* w = box.world.get();
    scene.world = w;
    scene.step = [w] { w->step(); };
    ps.timeStep = w->params().dt;
    for (int s = 0; s < warmup; ++s) w->step();
    // Settled: the kinetic energy per grain against the work of gravity over one median
    // grain diameter (m g d50); a falling grain is at ~1 and more.
    scene.setup = {{"box_width_um", box.width * 1e6},
                   {"period_length_um", w->params().periodLength * 1e6},
                   {"fill_height_um", box.fillHeight * 1e6},
                   {"gravity_m_s2", o.gravity},
                   {"kinetic_energy_per_m_g_d50", w->kineticEnergy() /
                                                      static_cast<double>(w->grains().size()) /
                                                      (box.meanMass * o.gravity * box.d50)}};
  } else {
    if (o.scene == "channel") {
      if (warmup < 0) warmup = 20000;
      ps.process = std::make_unique<saw::SawingProcess>(channelConfig(o, c));
    } else if (!o.from.empty()) {
      if (warmup < 0) warmup = 0;
      ps.process = sawingProcessFromRun(o, c, scene.setup);
    } else {
      if (warmup < 0) warmup = 50000;
      ps.process = sawingProcess(o, c, scene.setup);
    }
    saw::SawingProcess* p = ps.process.get();
    scene.world = &p->world();
    scene.step = [p] { p->advanceDem(1); };
    ps.timeStep = p->setup().timeStep;
    p->advanceDem(warmup);
    if (o.scene == "sawing") scene.setup["wire_gap_after_warmup_um"] = wireGap(*p) * 1e6;
  }
  return ps;
}

}  // namespace kerf::bench
