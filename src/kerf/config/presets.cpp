// The embedded presets. To change a preset, edit its TOML below (keys as in `kerf config`);
// every value that differs from the paper's baseline must be listed in its `deviations`
// with the reason (the test of presets checks that the list covers every model key that
// differs). The defaults in saw/config.hpp are the paper's baseline.
#include "kerf/config/presets.hpp"

#include <fmt/format.h>

#include <array>

namespace kerf::config {
namespace {

struct PresetSource {
  std::string_view name;
  std::string_view description;
  std::string_view toml;
  // A preset built on another: the base's keys and deviations, this TOML's keys on top.
  std::string_view base = {};
};

// clang-format off
constexpr std::array kPresets = {
PresetSource{"paper",
"the paper's baseline model: L = 1 mm, 4800 F800 grains, 5 m/s, 0.1 MPa, dT = 25 us, du* = 2 um, full stiffness, every event into the partition hit, no wire-ingot removal, no slurry renewal; kerf's numerics measured against the exact ones (dt_safety 0.2, carried contact geometry, long steps out of contact); minutes a process step on 2 cores",
R"toml(
# The paper's baseline model (MODEL.md). Nothing that kerf adds to the paper's model is on:
# no footprint spreading, no wire-ingot removal, no rate memory, no inflow or renewal, one
# friction coefficient, the profile's vertices moving with the material. The wire's damper
# is the paper's (a force proportional to the velocity), its time constant kerf's choice.
# What differs is numerical only, each measured against the reference numerics
# (`--set contact.dt_safety=0.1 --set contact.geometry_refresh_steps=1
# --set integrator.long_step_ratio=1` gives them back).
deviations = [
  "contact.dt_safety = 0.2 (kerf default: 0.1): twice the time step; at full stiffness the same impacts from one saved state reach peak forces within 0.14 % (median) and 5.1 % (largest) of dt_safety 0.05's, where 0.3 triples one (docs/VALIDATION.md, how far the numbers carry)",
  "contact.geometry_refresh_steps = 50 (paper: the exact overlap at every DEM step): a touching pair's overlap is carried from its relative motion between exact evaluations at most 50 steps apart; at full stiffness the carried forces are within 0.04 % of the exact kernel's for 99 % of the contacts, 0.2 % at most (bench/README.md, carried contact geometry)",
  "contact.geometry_tolerance = 0.1 (kerf default: 0.05): a carried overlap is computed exactly again once the relative displacement at its centroid exceeds a tenth of its depth",
  "integrator.long_step_ratio = 200 (paper: every grain takes every DEM step): a grain that provably touches nothing for 200 DEM steps takes them as one step of the exact solution under the Stokes drag (docs/MODEL.md 9)",
]

[contact]
dt_safety = 0.2
geometry_refresh_steps = 50
geometry_tolerance = 0.1

[integrator]
long_step_ratio = 200
)toml"},

PresetSource{"quick",
"the embedded default: the paper's dimensionless groups at L = 0.1 mm (480 grains, gap 22 um, fines to 2 um, F_L/F_crit, the front's advance per DEM time), slurry renewal, soft contacts, dt_safety 0.2, carried contact geometry, a 30-step rate memory, the profile's window; minutes on 2 cores",
R"toml(
deviations = [
  "domain.length_mm = 0.1 (paper: 1): a 10x shorter periodic zone; the grain count, the lapping force and the event thresholds scale with L, so the area coverage and F_L/F_crit are the paper's",
  "grains.count = 480 (paper: 4800 at L = 1 mm): the paper's grains per length of wire (area coverage, eq. 8)",
  "grains.zone_behind_wire_um = 70 (kerf default: 0): the process zone ends one wire radius behind the wire centre; grains beyond it have left with the slurry (docs/VALIDATION.md, the sawing state)",
  "grains.replenish = true (paper: no inflow): grains that leave are put back into the gap, standing in for the slurry the wire drags in; one process step stands for 0.1-10 s of sawing, in which the real kerf's slurry is renewed many times",
  "contact.stiffness_scale = 0.04 (paper: 1): softer contacts allow a 5x longer DEM time step; at a given force the overlap volume is larger and impact forces smaller",
  "contact.overlap_abort_fraction = 0.9 (kerf default: 0.25): softened contacts overlap more under the same load",
  "contact.dt_safety = 0.2 (kerf default: 0.1): twice the time step; measured converged (events within 1 % and removal within 3 % of 0.1 over 24 steps from three saved states, docs/VALIDATION.md)",
  "contact.wire_friction = 1 (paper: not stated; kerf default: contact.friction = 0.3): the grains hold to the steel wire with mu = 1 and slide on the silicon and on each other with 0.3, so a grain the wire carries keeps a hold across it; with equal coefficients the sides of the front starve and the wire lands (docs/VALIDATION.md, how far the numbers carry)",
  "contact.geometry_refresh_steps = 50 (paper: the exact overlap at every DEM step): a touching pair's overlap is carried from its relative motion between exact evaluations at most 50 steps apart; about 1.5 times the DEM steps per CPU second, the sawing-state measures of three runs within the exact kernel's 2-SE intervals (bench/README.md, carried contact geometry)",
  "contact.geometry_tolerance = 0.1 (kerf default: 0.05): a carried overlap is computed exactly again once the relative displacement at its centroid exceeds a tenth of its depth; about a fifth of the contact evaluations stay exact, the carried forces within 0.4 % of the exact kernel's for 99 % of the contacts",
  "removal.critical_force_mN = 0.3 (paper: 3): scaled with L like the lapping force p d_w L (1.4 mN at 0.1 MPa here, 14 mN in the paper), so F_L/F_crit is the paper's; single events remove far less (V0 ~ F^2.2), so compare trends, not absolute rates",
  "removal.release_force_mN = 0.1 (paper: 1): scaled like the critical force",
  "removal.footprint_diameters = 6 (paper: 0, all into the partition hit): each event's volume is spread over six grain diameters of the front (about 40 um of arc for F800), as the z-average of grains that tumble along the wire; with three the grains dig grooves whose ridges the wire comes to rest on in about half the runs, with one in all (docs/VALIDATION.md, the footprint of an event)",
  "wire.ingot_removal = preston (paper: none, the wire-ingot contact is not in its removal): where the wire touches the ingot it removes per unit of normal impulse what the run's grains remove per unit of theirs, standing in for the fines between wire and ingot",
  "removal.rate_memory_steps = 30 (paper: 1): each partition's rate averaged over 30 steps before the profile update; a period of this preset samples under one event per front partition, and without it the window's sine maximum and feed rate disagree 2-9 times (docs/VALIDATION.md, rates that agree)",
  "ingot.remesh = window (paper: material, as its vertices move): the profile resampled each step on a mesh attached to the wire, so material about R0 behind the wire leaves it and the widths are those of the slot being cut",
  "ingot.side_gap_ratio = 0.4 (paper: 1, the gap all round): the kerf starts 26 um narrower than the semicircle, below the width it saws, so the width rises to its stationary value as in the paper's Fig. 6; from the full gap the wire of one of three seeds at 0.1 MPa landed on the front before the initial kerf had left the window (docs/VALIDATION.md, widths as results)",
  "process.period_us = 5 (paper: 25): 5x less DEM time per process step",
  "process.max_depth_um = 1 (paper: 2): with the 5x shorter period the front advances about 0.45 um a step, per DEM time (0.09 m/s) about the paper's 2 um per 25 us",
  "process.min_steps = 40 (kerf default: 0): the stop rule is not tested while the wire crosses the initial gap",
]

[domain]
length_mm = 0.1

[grains]
count = 480
zone_behind_wire_um = 70
replenish = true

[wire]
ingot_removal = "preston"

[contact]
stiffness_scale = 0.04
overlap_abort_fraction = 0.9
dt_safety = 0.2
wire_friction = 1.0
geometry_refresh_steps = 50
geometry_tolerance = 0.1

[ingot]
remesh = "window"
side_gap_ratio = 0.4

[removal]
critical_force_mN = 0.3
release_force_mN = 0.1
footprint_diameters = 6
rate_memory_steps = 30

[process]
period_us = 5.0
max_depth_um = 1.0
min_steps = 40

[output]
vtk_every = 20   # output only, not a model deviation
)toml"},

PresetSource{"reduced",
"quick at the reference time step (dt_safety 0.1) and with the exact contact geometry at every DEM step: the check of quick's time step and carried overlaps; hours on 2 cores",
R"toml(
# quick (its keys and deviations) with the reference numerics: the deviations of the keys
# given back their defaults here drop out.
[contact]
dt_safety = 0.1
geometry_refresh_steps = 1
geometry_tolerance = 0.05

[output]
vtk_every = 50   # output only, not a model deviation
)toml",
"quick"},

PresetSource{"tiny",
"for tests: L = 0.05 mm, 120 grains, gap 12 um, d >= 4 um, stiffness x 0.04, dT = 2 us, at most 40 steps",
R"toml(
deviations = [
  "domain.length_mm = 0.05 (paper: 1): a 20x shorter periodic zone, for tests",
  "grains.count = 120 (paper: 4800, i.e. 240 at this L): half the paper's grain density, for speed",
  "ingot.initial_gap_um = 12 (kerf default: 22): a narrower initial kerf, so the wire reaches the grains early",
  "grains.min_diameter_um = 4 (paper: 2 um for F800): the finest grains set the time step and get pressed into the wire under soft contacts",
  "contact.stiffness_scale = 0.04 (paper: 1): softer contacts allow a 5x longer DEM time step; at a given force the overlap volume is 25x larger",
  "contact.overlap_abort_fraction = 0.9 (kerf default: 0.25): softened contacts overlap more under the same load",
  "removal.critical_force_mN = 0.15 (paper: 3): scaled with L like the lapping force",
  "removal.release_force_mN = 0.05 (paper: 1): scaled like the critical force",
  "process.period_us = 2 (paper: 25): 12.5x less DEM time per process step, so few removal events per step",
  "process.max_steps = 40 (kerf default: 400): a test run of a few steps, not expected to become stationary",
  "removal.footprint_diameters = 1 (paper: 0, all into the partition hit): each event's volume is spread over one grain diameter of the front",
  "wire.ingot_removal = preston (paper: none): where the wire touches the ingot it removes per unit of normal impulse what the run's grains remove per unit of theirs",
]

[domain]
length_mm = 0.05

[grains]
count = 120
min_diameter_um = 4.0

[wire]
ingot_removal = "preston"

[ingot]
initial_gap_um = 12

[contact]
stiffness_scale = 0.04
overlap_abort_fraction = 0.9

[removal]
critical_force_mN = 0.15
release_force_mN = 0.05
footprint_diameters = 1

[process]
period_us = 2.0
max_steps = 40

[output]
vtk_every = 10
)toml"},
};
// clang-format on

const PresetSource* find(std::string_view name) {
  for (const auto& p : kPresets)
    if (p.name == name) return &p;
  return nullptr;
}

std::string knownNames() {
  std::string out;
  for (const auto& p : kPresets) out += (out.empty() ? "" : ", ") + std::string(p.name);
  return out;
}

const PresetSource& preset(std::string_view name) {
  const PresetSource* p = find(name);
  if (!p)
    throw ConfigError(fmt::format("unknown preset '{}'; known presets: {}", name, knownNames()));
  return *p;
}

}  // namespace

std::vector<PresetInfo> presets() {
  std::vector<PresetInfo> out;
  for (const auto& p : kPresets) out.push_back({std::string(p.name), std::string(p.description)});
  return out;
}

bool isPreset(std::string_view name) {
  return find(name) != nullptr;
}

Config presetConfig(std::string_view name) {
  const PresetSource& p = preset(name);
  const std::string_view text = p.toml;
  const std::string source = fmt::format("preset '{}'", name);
  Config config;
  if (p.base.empty()) {
    config = parseConfig(text, source);
  } else {
    // The base's values and deviations with this preset's keys on top: a deviation whose
    // key this preset gives back its default drops out, its own deviations are added.
    config = presetConfig(p.base);
    std::vector<std::string> inherited;
    inherited.swap(config.deviations);
    applyToml(config, parseToml(text, source), source);
    std::vector<std::string> deviations;
    const Config defaults;
    for (const std::string& d : inherited) {
      const std::string key = d.substr(0, d.find(' '));
      if (valueText(config, key) != valueText(defaults, key)) deviations.push_back(d);
    }
    deviations.insert(deviations.end(), config.deviations.begin(), config.deviations.end());
    config.deviations = std::move(deviations);
    validate(config, source);
  }
  config.name = std::string(name);
  return config;
}

Config resolveConfig(const ConfigRequest& request, std::string* from) {
  // A file may name its base preset (`base = "quick"`, as a study does); --preset must then
  // agree. Without either, the embedded default: a partial file never silently becomes the
  // paper's full model.
  toml::table fileTable;
  std::string base;
  if (!request.file.empty()) {
    fileTable = readToml(request.file);
    if (const toml::node* b = fileTable.get("base")) {
      const std::string at = keyLocation(request.file.string(), b->source());
      auto* s = b->as_string();
      if (!s || !isPreset(s->get()))
        throw ConfigError(
            fmt::format("{}: base = {}: expected the name of a preset; known presets: {}", at,
                        s ? "\"" + s->get() + "\"" : std::string("(not a string)"), knownNames()));
      base = s->get();
      if (!request.preset.empty() && request.preset != base)
        throw ConfigError(
            fmt::format("{}: base = \"{}\" and --preset {} disagree; give one of them", at, base,
                        request.preset));
      fileTable.erase("base");
    }
  }
  const std::string preset = !request.preset.empty() ? request.preset
                             : !base.empty()         ? base
                                                     : std::string(kDefaultPreset);
  Config config = presetConfig(preset);
  std::string source = fmt::format("preset '{}'", preset);
  if (!request.file.empty()) {
    config.name = request.file.stem().string();  // unless the file names itself
    applyToml(config, fileTable, request.file.string());
    source += " + " + request.file.string();
  }
  for (const auto& o : request.overrides) applyOverride(config, o);
  if (!request.overrides.empty()) source += " + --set";
  validate(config, source);
  if (from != nullptr) *from = source;
  return config;
}

}  // namespace kerf::config
