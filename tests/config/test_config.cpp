// Config loading, printing, overrides and validation (the keys of MODEL.md 1-10).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/error_of.hpp"
#include "config/config_compare.hpp"
#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"

namespace kerf::config {
namespace {

using test::expectSameConfig;

std::string parseError(const std::string& toml) {
  return kerf::testing::errorOf<ConfigError>([&] { parseConfig(toml, "bad.toml"); });
}

/// A directory of this test process alone (ctest may run these tests at once).
std::filesystem::path tempDir() {
  auto dir = std::filesystem::temp_directory_path() /
             ("kerf_test_config_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir);
  return dir;
}

void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// ---------------------------------------------------------------------------------------
// Presets

TEST(Presets, PaperIsTheModelsBaselineWithOnlyNumericsChanged) {
  // The numbers are MODEL.md's (sections 1-10), typed in independently of
  // saw/config.hpp: the paper preset must be the paper's baseline model exactly. What it
  // changes is numerical only: the time step, the carried overlaps and the long steps,
  // each listed in its deviations.
  const Config c = presetConfig("paper");
  EXPECT_EQ(c.name, "paper");
  const std::vector<std::string> numerics = {"contact.dt_safety", "contact.geometry_refresh_steps",
                                             "contact.geometry_tolerance",
                                             "integrator.long_step_ratio"};
  std::vector<std::string> changed;
  for (const std::string& d : differencesFromPaper(c)) changed.push_back(d.substr(0, d.find(' ')));
  EXPECT_EQ(changed, numerics);
  EXPECT_EQ(c.deviations.size(), numerics.size());
  EXPECT_EQ(c.domain.length_mm, 1.0);
  EXPECT_EQ(c.grains.grit, "F800");
  EXPECT_EQ(c.grains.count, 4800);
  EXPECT_EQ(c.grains.shape, "normal");
  EXPECT_EQ(c.grains.seed, 1u);
  EXPECT_EQ(c.grains.debris_volume_fraction, 0.0);
  EXPECT_FALSE(c.grains.replenish);
  EXPECT_EQ(c.grains.cuts, 8);
  EXPECT_EQ(c.grains.cut_depth_normal, 0.3);
  EXPECT_EQ(c.grains.cut_depth_elongated, 0.1);
  EXPECT_EQ(c.grains.debris_d50_ratio, 0.5);
  EXPECT_EQ(c.wire.diameter_um, 140.0);
  EXPECT_EQ(c.wire.speed_m_s, 5.0);
  EXPECT_EQ(c.wire.pressure_MPa, 0.1);
  EXPECT_EQ(c.wire.sides, 64);
  EXPECT_EQ(c.wire.damping_time_s, 2e-6);
  EXPECT_EQ(c.wire.inertia_length_mm, 0.0);  // the cell's own length
  EXPECT_EQ(c.ingot.flank_partitions, 8);
  EXPECT_EQ(c.ingot.front_partitions, 25);
  EXPECT_EQ(c.ingot.thickness_um, 10.0);
  EXPECT_EQ(c.ingot.elements_along_wire, 1);
  EXPECT_EQ(c.slurry.viscosity_Pa_s, 0.1);
  EXPECT_FALSE(c.slurry.literal_shear_torque);
  EXPECT_EQ(c.contact.restitution, 0.5);
  EXPECT_EQ(c.contact.friction, 0.3);
  EXPECT_EQ(c.contact.stiffness_scale, 1.0);
  EXPECT_EQ(c.contact.dt_safety, 0.2);
  EXPECT_EQ(c.contact.dt_s, 0.0);
  EXPECT_EQ(c.contact.geometry_refresh_steps, 50);
  EXPECT_EQ(c.contact.geometry_tolerance, 0.1);
  EXPECT_EQ(c.integrator.long_step_ratio, 200);
  EXPECT_EQ(c.removal.critical_force_mN, 3.0);
  EXPECT_EQ(c.removal.release_force_mN, 1.0);
  EXPECT_EQ(c.removal.alpha, 2.0);
  EXPECT_EQ(c.removal.beta_star_um_per_N_n, 13.76);
  EXPECT_EQ(c.removal.half_angle_deg, 70.0);
  EXPECT_EQ(c.removal.hardness_GPa, 10.9);
  EXPECT_EQ(c.removal.n, 0.85);
  // MODEL.md prints 0.142857 = 1/7 to six digits.
  EXPECT_NEAR(c.removal.crack_beta, 0.142857, 1e-6);
  EXPECT_EQ(c.removal.toughness_MPa_sqrt_m, 0.75);
  EXPECT_EQ(c.process.period_us, 25.0);
  EXPECT_EQ(c.process.max_depth_um, 2.0);
  EXPECT_EQ(c.process.window_steps, 30);
  EXPECT_EQ(c.process.stationary_tolerance, 0.01);
  EXPECT_EQ(c.process.max_steps, 400);
  EXPECT_EQ(c.output.vtk_every, 10);
}

TEST(Presets, QuickAndTinyAreReducedModels) {
  // The lead tunes their values; what must hold is that they are smaller than the paper's
  // model, say so, and can reach the evaluation window.
  const Config paper = presetConfig("paper");
  for (const char* name : {"quick", "tiny"}) {
    SCOPED_TRACE(name);
    const Config c = presetConfig(name);
    EXPECT_EQ(c.name, name);
    EXPECT_LT(c.domain.length_mm, paper.domain.length_mm);
    EXPECT_LT(c.grains.count, paper.grains.count);
    EXPECT_LE(c.contact.stiffness_scale, 1.0);
    EXPECT_LE(c.process.period_us, paper.process.period_us);
    EXPECT_GE(c.process.max_steps, c.process.window_steps);
    EXPECT_FALSE(c.deviations.empty());
  }
  // tiny is for tests: no bigger than quick.
  const Config q = presetConfig("quick"), t = presetConfig("tiny");
  EXPECT_LE(t.domain.length_mm, q.domain.length_mm);
  EXPECT_LE(t.grains.count, q.grains.count);
  EXPECT_LE(t.process.max_steps, q.process.max_steps);

  std::vector<std::string> names;
  for (const auto& p : presets()) {
    names.push_back(p.name);
    EXPECT_FALSE(p.description.empty());
    EXPECT_EQ(p.description.find('\n'), std::string::npos) << "one line: " << p.name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"paper", "quick", "reduced", "tiny"}));
  EXPECT_EQ(kDefaultPreset, "quick");
}

TEST(Presets, DeviationsNameEveryModelKeyThatDiffersFromThePaper) {
  // Each preset must list every model deviation (output.* is not part of the model).
  for (const auto& p : presets()) {
    const Config c = presetConfig(p.name);
    for (const std::string& diff : differencesFromPaper(c)) {
      const std::string key = diff.substr(0, diff.find(' '));
      if (key.rfind("output.", 0) == 0) continue;
      bool listed = false;
      for (const auto& d : c.deviations) listed = listed || d.rfind(key + " ", 0) == 0;
      EXPECT_TRUE(listed) << p.name << ": " << diff << " is not in its deviations";
    }
    // ...and lists nothing that is not a deviation.
    for (const auto& d : c.deviations) {
      const std::string key = d.substr(0, d.find(' '));
      EXPECT_NE(valueText(c, key), valueText(Config{}, key)) << p.name << ": " << d;
    }
  }
}

TEST(Presets, UnknownPresetListsTheKnownOnes) {
  const std::string msg = kerf::testing::errorOf<ConfigError>([] { presetConfig("fast"); });
  EXPECT_NE(msg.find("'fast'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("paper, quick, reduced, tiny"), std::string::npos) << msg;
}

// ---------------------------------------------------------------------------------------
// Printing and round trips

TEST(ConfigToml, EveryPresetRoundTrips) {
  for (const auto& p : presets()) {
    const Config c = presetConfig(p.name);
    const std::string text = toToml(c);
    const Config back = parseConfig(text, "roundtrip.toml");
    SCOPED_TRACE(p.name);
    expectSameConfig(c, back);
    EXPECT_EQ(toToml(back), text);
  }
}

TEST(ConfigToml, EveryFieldRoundTripsExactly) {
  // Every field changed, with doubles that need 17 digits and strings that need escapes.
  const Config c = test::everyFieldChanged();
  validate(c);
  const Config back = parseConfig(toToml(c), "roundtrip.toml");
  expectSameConfig(c, back);
}

TEST(ConfigToml, StringsAreBasicStringsWithTomlEscapes) {
  // A run's config.toml is read back by resume and compared as text: the escapes are fixed.
  Config c = presetConfig("tiny");
  c.deviations = {"quote \" backslash \\ newline \n tab \t", "ctrl \x01\x1f del \x7f", "5 \u00b5m"};
  const std::string text = toToml(c);
  EXPECT_NE(text.find(R"("quote \" backslash \\ newline \n tab \t")"), std::string::npos) << text;
  EXPECT_NE(text.find(R"("ctrl \u0001\u001F del \u007F")"), std::string::npos) << text;
  EXPECT_NE(text.find("\"5 \u00b5m\""), std::string::npos) << text;  // UTF-8 kept as it is
  EXPECT_EQ(parseConfig(text, "escapes.toml").deviations, c.deviations);
}

TEST(ConfigToml, EveryKeyOnItsOwnLineWithUnitAndMeaning) {
  const std::string text = toToml(presetConfig("quick"));
  std::string section;
  for (const auto& k : configKeys()) {
    const auto dot = k.key.find('.');
    const std::string member = dot == std::string::npos ? k.key : k.key.substr(dot + 1);
    const std::string sec = dot == std::string::npos ? "" : k.key.substr(0, dot);
    // The key's line inside its section.
    const auto secPos = sec.empty() ? 0 : text.find("\n[" + sec + "]\n");
    ASSERT_NE(secPos, std::string::npos) << sec;
    const auto pos = text.find("\n" + member + " = ", secPos);
    ASSERT_NE(pos, std::string::npos) << k.key;
    const std::string line = text.substr(pos + 1, text.find('\n', pos + 1) - pos - 1);
    if (k.type == KeyType::StringList) continue;  // a list, its comment above it
    EXPECT_NE(line.find("# " + k.meaning), std::string::npos) << line;
    if (!k.unit.empty()) {
      EXPECT_NE(line.find("[" + k.unit + "]"), std::string::npos) << line;
    }
    EXPECT_NE(line.find(k.allowed), std::string::npos) << line;
  }
  const Config q = presetConfig("quick");
  EXPECT_NE(text.find("\ncount = " + std::to_string(q.grains.count) + " "), std::string::npos);
  EXPECT_NE(text.find("\npressure_MPa = 0.1 "), std::string::npos);
  EXPECT_NE(text.find("[MPa]"), std::string::npos);
  EXPECT_NE(text.find("\nspeed_m_s = 5.0 "), std::string::npos);  // a float stays a float
}

TEST(Presets, QuickAndReducedKeepThePapersDimensionlessGroups) {
  // The groups of the sawing-state issue (README "Presets"), computed from the configs:
  // equal to round-off (the inputs are decimal, 1e-12 relative).
  const Config paper = presetConfig("paper");
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); };
  auto lapOverCrit = [](const Config& c) {  // F_L / F_crit with F_L = p d_w L
    return c.wire.pressure_MPa * c.wire.diameter_um * c.domain.length_mm /
           c.removal.critical_force_mN;
  };
  for (const char* name : {"quick", "reduced"}) {
    SCOPED_TRACE(name);
    const Config red = presetConfig(name);
    // Grains per length of wire (the area coverage of eq. 8).
    EXPECT_TRUE(
        near(red.grains.count / red.domain.length_mm, paper.grains.count / paper.domain.length_mm));
    EXPECT_TRUE(near(lapOverCrit(red), lapOverCrit(paper)));
    EXPECT_TRUE(near(red.removal.release_force_mN / red.removal.critical_force_mN,
                     paper.removal.release_force_mN / paper.removal.critical_force_mN));
    // Not du*/dT: the group the paper's du* sets is the front's advance per unit DEM time,
    // about du* per period where 25 events sample each partition (paper) and 0.45 du* with
    // the reduced presets' noisier rates, so du* = 1 um in 5 us gives about the paper's
    // 2 um in 25 us (docs/VALIDATION.md, "Widths as results"). It is measured, not a ratio
    // of the configs. The period itself is shorter:
    EXPECT_LT(red.process.period_us, paper.process.period_us);
    // Gap over grain size and the fines: the same gap, the grit's whole distribution.
    EXPECT_EQ(red.ingot.initial_gap_um, paper.ingot.initial_gap_um);
    EXPECT_EQ(red.grains.grit, paper.grains.grit);
    EXPECT_EQ(red.grains.min_diameter_um, paper.grains.min_diameter_um);
  }
  // reduced is quick at the reference time step and with the exact contact geometry: the
  // model keys other than those and the run's length agree.
  Config q = presetConfig("quick"), r = presetConfig("reduced");
  EXPECT_EQ(r.contact.geometry_refresh_steps, 1);  // exact at every DEM step
  r.contact.dt_safety = q.contact.dt_safety;
  r.contact.geometry_refresh_steps = q.contact.geometry_refresh_steps;
  r.contact.geometry_tolerance = q.contact.geometry_tolerance;
  r.process.max_steps = q.process.max_steps;
  r.output.vtk_every = q.output.vtk_every;
  r.name = q.name;
  r.deviations = q.deviations;
  expectSameConfig(r, q);
}

TEST(ConfigToml, KeysMatchTheConfigSections) {
  EXPECT_EQ(configSections(),
            (std::vector<std::string>{"domain", "grains", "wire", "ingot", "slurry", "contact",
                                      "integrator", "removal", "process", "output"}));
  // 2 top-level keys + every field of the struct (counted by hand in saw/config.hpp).
  EXPECT_EQ(configKeys().size(), 2u + 1 + 17 + 7 + 8 + 2 + 14 + 1 + 12 + 12 + 2);
}

// ---------------------------------------------------------------------------------------
// Accepted forms

TEST(ConfigParse, SectionsDottedAndQuotedKeysAndIntegersForFloats) {
  const Config c = parseConfig(
      "wire.speed_m_s = 7\n"
      "\"wire.pressure_MPa\" = 0.2\n"
      "[grains]\ngrit = \"F600\"\ncount = 2000\nshape = \"mixture\"\n"
      "[ingot]\ninitial_gap_um = 30\n",
      "ok.toml");
  EXPECT_EQ(c.wire.speed_m_s, 7.0);
  EXPECT_EQ(c.wire.pressure_MPa, 0.2);
  EXPECT_EQ(c.grains.grit, "F600");
  EXPECT_EQ(c.grains.count, 2000);
  EXPECT_EQ(c.grains.shape, "mixture");
  EXPECT_EQ(c.ingot.initial_gap_um, 30.0);
  EXPECT_EQ(c.name, "default");        // parseConfig has no file stem
  EXPECT_EQ(c.domain.length_mm, 1.0);  // untouched keys keep the defaults
}

TEST(ConfigParse, FileNameGivesTheNameUnlessTheFileSetsIt) {
  const auto dir = tempDir();
  writeFile(dir / "my_study.toml", "[wire]\npressure_MPa = 0.3\n");
  const Config a = loadConfig(dir / "my_study.toml");
  EXPECT_EQ(a.name, "my_study");
  EXPECT_EQ(a.wire.pressure_MPa, 0.3);
  writeFile(dir / "named.toml", "name = \"explicit\"\n");
  EXPECT_EQ(loadConfig(dir / "named.toml").name, "explicit");
  std::filesystem::remove_all(dir);
}

TEST(ConfigParse, ClosestKey) {
  EXPECT_EQ(closestKey("wire.presure_MPa"), "wire.pressure_MPa");
  EXPECT_EQ(closestKey("wire.speed"), "wire.speed_m_s");  // unit left off
  EXPECT_EQ(closestKey("Wire.Pressure_mpa"), "wire.pressure_MPa");
  EXPECT_EQ(closestKey("completely.unrelated_thing"), "");
  EXPECT_EQ(closestKey("a"), "");           // too short to guess ("removal.n" is 1 edit away)
  EXPECT_EQ(closestKey("n"), "removal.n");  // ...unless exact
  EXPECT_EQ(closestKey("pressure_MPa"), "wire.pressure_MPa");  // section left off
}

// ---------------------------------------------------------------------------------------
// Bad input: every class names the source, key, value and what is allowed.

TEST(ConfigErrors, UnknownKeySuggestsTheClosest) {
  const std::string msg = parseError("[wire]\nspeed_m_s = 5\npresure_MPa = 0.3\n");
  EXPECT_NE(msg.find("bad.toml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key 'wire.presure_MPa'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'wire.pressure_MPa'?"), std::string::npos) << msg;
  // At top level without its section.
  const std::string top = parseError("pressure_MPa = 0.3\n");
  EXPECT_NE(top.find("did you mean 'wire.pressure_MPa'?"), std::string::npos) << top;
}

TEST(ConfigErrors, UnknownSection) {
  const std::string msg = parseError("[wires]\nspeed_m_s = 5\n");
  EXPECT_NE(msg.find("bad.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown section [wires]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean [wire]?"), std::string::npos) << msg;
  EXPECT_NE(msg.find("domain, grains, wire"), std::string::npos) << msg;
  const std::string notTable = parseError("wire = 5\n");
  EXPECT_NE(notTable.find("'wire' must be a table"), std::string::npos) << notTable;
}

TEST(ConfigErrors, WrongTypes) {
  struct Case {
    const char* toml;
    const char* expected;
  };
  const Case cases[] = {
      {"[wire]\nspeed_m_s = \"fast\"\n",
       "bad.toml:2: wire.speed_m_s: expected a number, got string \"fast\""},
      {"[grains]\ncount = 4800.5\n", "grains.count: expected an integer, got float 4800.5"},
      {"[grains]\nreplenish = \"yes\"\n",
       "grains.replenish: expected true or false, got string \"yes\""},
      {"[grains]\ngrit = 800\n", "grains.grit: expected a string, got integer 800"},
      {"[wire]\nsides = [64]\n", "wire.sides: expected an integer, got array [ 64 ]"},
      {"deviations = \"one\"\n", "deviations: expected a list of strings, got string \"one\""},
      {"[process]\nperiod_us = { a = 1 }\n", "process.period_us: expected a number, got a table"},
  };
  for (const auto& c : cases) {
    const std::string msg = parseError(c.toml);
    EXPECT_NE(msg.find(c.expected), std::string::npos) << "got: " << msg;
  }
}

TEST(ConfigErrors, OutOfRangeNamesKeyValueAndAllowed) {
  struct Case {
    const char* section;
    const char* key;
    const char* value;    // TOML
    const char* allowed;  // what the message must say is allowed
  };
  const Case cases[] = {
      {"wire", "speed_m_s", "0", "in [0.01, 100] m/s"},
      {"wire", "speed_m_s", "-5", "in [0.01, 100] m/s"},
      {"wire", "pressure_MPa", "0", "in [0.001, 10] MPa"},
      {"wire", "diameter_um", "-140", "in [10, 1000] um"},
      {"wire", "sides", "2", "an integer in [3, 4096]"},
      {"wire", "sides", "2147483647", "an integer in [3, 4096]"},
      {"wire", "damping_time_s", "0", "in [1e-09, 1] s"},
      {"wire", "inertia_length_mm", "-1", "in [0, 100] mm"},
      {"grains", "count", "0", "an integer in [1, 1000000]"},
      {"grains", "count", "3000000000", "an integer in [1, 1000000]"},
      {"grains", "seed", "-1", "an integer in [0, 9007199254740992]"},
      {"grains", "debris_volume_fraction", "-0.01", "in [0, 1]"},
      {"grains", "cut_depth_normal", "1", "in [0, 1)"},
      {"domain", "length_mm", "0", "in [0.01, 100] mm"},
      {"slurry", "viscosity_Pa_s", "-0.1", "in [1e-05, 100] Pa s"},
      {"contact", "restitution", "0", "in (0, 1]"},
      {"contact", "restitution", "1.5", "in (0, 1]"},
      {"contact", "friction", "-0.1", "in [0, 10]"},
      {"contact", "wire_friction", "-1.5", "in [-1, 10]"},
      {"contact", "stiffness_scale", "0", "in [1e-06, 10]"},
      {"contact", "dt_s", "-0.5", "in [0, 1e-06] s"},
      {"ingot", "thickness_um", "0", "in [0.1, 1000] um"},
      {"ingot", "front_partitions", "2", "an integer in [3, 10000]"},
      {"ingot", "flank_partitions", "2147483647", "an integer in [1, 10000]"},
      {"ingot", "elements_along_wire", "2147483647", "an integer in [1, 1000]"},
      {"output", "force_samples", "2147483647", "an integer in [0, 10000000]"},
      {"removal", "critical_force_mN", "0", "in [0.0001, 1000] mN"},
      {"removal", "half_angle_deg", "90", "in [10, 85] deg"},
      {"removal", "hardness_GPa", "nan", "in [0.1, 100] GPa"},
      {"process", "period_us", "0", "in [0.0001, 10000] us"},
      {"process", "max_depth_um", "-2", "in [0.0001, 50] um"},
      {"process", "window_steps", "1", "an integer in [2, 10000000]"},
      {"process", "max_steps", "0", "an integer in [1, 10000000]"},
      {"wire", "pressure_MPa", "inf", "in [0.001, 10] MPa"},
      // Regression: physical keys had no upper bounds.
      {"removal", "alpha", "1e+300", "in [0.01, 100]"},
      {"process", "max_depth_um", "1e+300", "in [0.0001, 50] um"},
      {"wire", "diameter_um", "1e+300", "in [10, 1000] um"},
  };
  for (const auto& c : cases) {
    const std::string toml = std::string("[") + c.section + "]\n" + c.key + " = " + c.value + "\n";
    const std::string msg = parseError(toml);
    const std::string key = std::string(c.section) + "." + c.key;
    EXPECT_NE(msg.find("bad.toml:2: " + key + " = " + c.value), std::string::npos)
        << "got: " << msg;
    EXPECT_NE(msg.find(std::string("allowed: ") + c.allowed), std::string::npos) << "got: " << msg;
  }
}

TEST(ConfigErrors, StringChoices) {
  const std::string grit = parseError("[grains]\ngrit = \"F40\"\n");
  EXPECT_NE(grit.find("grains.grit = \"F40\" is not allowed"), std::string::npos) << grit;
  EXPECT_NE(grit.find("did you mean 'F400'?"), std::string::npos) << grit;
  EXPECT_NE(grit.find("F230"), std::string::npos) << grit;
  EXPECT_NE(grit.find("F1200"), std::string::npos) << grit;
  const std::string shape = parseError("[grains]\nshape = \"round\"\n");
  EXPECT_NE(shape.find("grains.shape = \"round\""), std::string::npos) << shape;
  EXPECT_NE(shape.find("one of normal, prolate, oblate, mixture"), std::string::npos) << shape;
  // Every grit of MODEL.md's table is accepted.
  for (const char* g : {"F400", "F500", "F600", "F800"})
    EXPECT_EQ(parseConfig(std::string("grains.grit = \"") + g + "\"", "ok.toml").grains.grit, g);
}

TEST(ConfigErrors, CrossKeyRules) {
  const std::string equal = parseError("[removal]\ncritical_force_mN = 2\nrelease_force_mN = 2\n");
  EXPECT_NE(equal.find("removal.release_force_mN = 2 must be below removal.critical_force_mN = 2"),
            std::string::npos)
      << equal;
  EXPECT_NE(equal.find("bad.toml"), std::string::npos) << equal;
  const std::string above = parseError("[removal]\nrelease_force_mN = 5\n");
  EXPECT_NE(above.find("release_force_mN = 5 must be below removal.critical_force_mN = 3"),
            std::string::npos)
      << above;
  const std::string window = parseError("[process]\nmax_steps = 20\n");  // window 30
  EXPECT_NE(window.find("process.window_steps = 30 exceeds process.max_steps = 20"),
            std::string::npos)
      << window;
  const std::string minSteps = parseError("[process]\nmin_steps = 500\n");
  EXPECT_NE(minSteps.find("process.min_steps = 500 exceeds process.max_steps = 400"),
            std::string::npos)
      << minSteps;
  const std::string dt = parseError("[contact]\ndt_s = 5e-7\n[process]\nperiod_us = 0.4\n");
  EXPECT_NE(dt.find("contact.dt_s = 5e-07 must be below"), std::string::npos) << dt;
  // -1 means "the same as contact.friction"; other negative values mean nothing.
  const std::string wire = parseError("[contact]\nwire_friction = -0.5\n");
  EXPECT_NE(wire.find("contact.wire_friction = -0.5: allowed are -1"), std::string::npos) << wire;
  EXPECT_EQ(parseConfig("[contact]\nwire_friction = -1\n", "ok.toml").contact.wire_friction, -1.0);
}

TEST(ConfigErrors, SizeTruncationMustLeaveGrainsToDraw) {
  // Regression: a lower truncation at or above the grit's ds3 (14 um for F800,
  // 7 um for F1200) made the size sampler spin forever; it is refused as a cross-key rule.
  const std::string f800 = parseError("[grains]\nmin_diameter_um = 14\n");
  for (const char* word : {"bad.toml", "grains.min_diameter_um = 14", "F800", "ds3 = 14 um"})
    EXPECT_NE(f800.find(word), std::string::npos) << word << ": " << f800;
  const std::string f1200 = parseError("[grains]\ngrit = \"F1200\"\nmin_diameter_um = 7\n");
  EXPECT_NE(f1200.find("grains.min_diameter_um = 7"), std::string::npos) << f1200;
  EXPECT_NE(f1200.find("F1200"), std::string::npos) << f1200;
  // Far above ds3, and just below it (a 0.01 um sliver: ~1e6 draws a grain), the same.
  EXPECT_NE(parseError("[grains]\nmin_diameter_um = 1000\n").find("min_diameter_um"),
            std::string::npos);
  EXPECT_NE(parseError("[grains]\nmin_diameter_um = 13.99\n").find("min_diameter_um"),
            std::string::npos);
  // The debris distribution (the grit scaled by debris_d50_ratio, 0.5 by default: ds3 7 um).
  const std::string debris = parseError("[grains]\ndebris_min_diameter_um = 7\n");
  EXPECT_NE(debris.find("grains.debris_min_diameter_um = 7"), std::string::npos) << debris;
  EXPECT_NE(debris.find("debris_d50_ratio"), std::string::npos) << debris;
  // The upper truncation (grains.max_diameter_um) must stay above the lower bound.
  const std::string cap = parseError("[grains]\nmin_diameter_um = 4\nmax_diameter_um = 3.9\n");
  for (const char* word : {"grains.max_diameter_um = 3.9", "start at 4 um", "F800"})
    EXPECT_NE(cap.find(word), std::string::npos) << word << ": " << cap;
  EXPECT_NO_THROW(parseConfig("[grains]\nmax_diameter_um = 8\n", "ok.toml"));
  // What the reduced presets use, and the largest value the message allows, still load.
  EXPECT_NO_THROW(parseConfig("[grains]\nmin_diameter_um = 4\n", "ok.toml"));
  EXPECT_NO_THROW(parseConfig("[grains]\nmin_diameter_um = 13\n", "ok.toml"));
  EXPECT_NO_THROW(parseConfig("[grains]\ndebris_min_diameter_um = 2\n", "ok.toml"));
}

TEST(ConfigErrors, ValidateChecksConfigsBuiltInCode) {
  Config c;
  c.wire.speed_m_s = -1;
  const std::string msg = kerf::testing::errorOf<ConfigError>([&] { validate(c, "code"); });
  EXPECT_NE(msg.find("code: wire.speed_m_s = -1 is out of range"), std::string::npos) << msg;
  Config g;
  g.grains.grit = "F9";
  EXPECT_NE(kerf::testing::errorOf<ConfigError>([&] { validate(g); }).find("grains.grit"),
            std::string::npos);
}

TEST(ConfigErrors, SyntaxMissingAndUnreadableFiles) {
  const std::string syntax = parseError("[wire]\nspeed_m_s = = 5\n");
  EXPECT_NE(syntax.find("bad.toml:2:"), std::string::npos) << syntax;
  EXPECT_NE(syntax.find("TOML syntax error"), std::string::npos) << syntax;

  const auto dir = tempDir();
  const std::string missing =
      kerf::testing::errorOf<ConfigError>([&] { loadConfig(dir / "nope.toml"); });
  EXPECT_NE(missing.find((dir / "nope.toml").string()), std::string::npos) << missing;
  EXPECT_NE(missing.find("not found"), std::string::npos) << missing;
  const std::string isDir = kerf::testing::errorOf<ConfigError>([&] { loadConfig(dir); });
  EXPECT_NE(isDir.find("is a directory"), std::string::npos) << isDir;
  // The file's name (not "config") in errors inside the file.
  writeFile(dir / "typo.toml", "[wire]\nspeed_m_s = 0\n");
  const std::string inFile =
      kerf::testing::errorOf<ConfigError>([&] { loadConfig(dir / "typo.toml"); });
  EXPECT_NE(inFile.find((dir / "typo.toml").string() + ":2: wire.speed_m_s = 0"), std::string::npos)
      << inFile;
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------
// --set

TEST(ConfigOverride, TomlValuesAndBareStrings) {
  Config c;
  applyOverride(c, "wire.pressure_MPa=0.3");
  applyOverride(c, "grains.grit=F400");         // bare string
  applyOverride(c, "grains.shape=\"oblate\"");  // quoted string
  applyOverride(c, "grains.replenish=true");
  applyOverride(c, "wire.speed_m_s=10");    // integer for a float key
  applyOverride(c, "  wire.sides = 32  ");  // spaces around key and value
  applyOverride(c, "deviations=[\"a\", \"b\"]");
  applyOverride(c, "name=my run");  // bare string with a space
  EXPECT_EQ(c.wire.pressure_MPa, 0.3);
  EXPECT_EQ(c.grains.grit, "F400");
  EXPECT_EQ(c.grains.shape, "oblate");
  EXPECT_TRUE(c.grains.replenish);
  EXPECT_EQ(c.wire.speed_m_s, 10.0);
  EXPECT_EQ(c.wire.sides, 32);
  EXPECT_EQ(c.deviations, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(c.name, "my run");
}

TEST(ConfigOverride, CrossKeyChecksWaitForValidate) {
  // Raising both thresholds one --set at a time passes through an order that is only
  // valid at the end.
  Config c;
  applyOverride(c, "removal.release_force_mN=5");
  applyOverride(c, "removal.critical_force_mN=10");
  EXPECT_NO_THROW(validate(c));
  EXPECT_EQ(c.removal.release_force_mN, 5.0);
}

TEST(ConfigOverride, Errors) {
  Config c;
  const std::string type =
      kerf::testing::errorOf<ConfigError>([&] { applyOverride(c, "wire.speed_m_s=fast"); });
  EXPECT_NE(type.find("--set: wire.speed_m_s: expected a number, got string \"fast\""),
            std::string::npos)
      << type;
  const std::string unknown =
      kerf::testing::errorOf<ConfigError>([&] { applyOverride(c, "wire.presure_MPa=1"); });
  EXPECT_NE(unknown.find("--set: unknown key 'wire.presure_MPa' (did you mean "
                         "'wire.pressure_MPa'?)"),
            std::string::npos)
      << unknown;
  const std::string range =
      kerf::testing::errorOf<ConfigError>([&] { applyOverride(c, "grains.count=-3"); });
  EXPECT_NE(
      range.find("--set: grains.count = -3 is out of range; allowed: an integer in [1, 1000000]"),
      std::string::npos)
      << range;
  const std::string noEq =
      kerf::testing::errorOf<ConfigError>([&] { applyOverride(c, "wire.speed_m_s"); });
  EXPECT_NE(noEq.find("expected KEY=VALUE"), std::string::npos) << noEq;
  const std::string grit =
      kerf::testing::errorOf<ConfigError>([&] { applyOverride(c, "grains.grit=F9999"); });
  EXPECT_NE(grit.find("--set: grains.grit = \"F9999\" is not allowed"), std::string::npos) << grit;
  EXPECT_EQ(c.wire.speed_m_s, 5.0);  // failed overrides leave the value alone
}

// ---------------------------------------------------------------------------------------
// Layering of preset, file and --set

TEST(ConfigResolve, Layering) {
  const auto dir = tempDir();
  writeFile(dir / "mine.toml", "[wire]\npressure_MPa = 0.5\nspeed_m_s = 10\n");

  // Nothing: the embedded default.
  expectSameConfig(resolveConfig({}), presetConfig("quick"));
  // A file alone: on top of the embedded default, as `kerf run --help` says (not the
  // paper's full model, which takes days instead of minutes).
  std::string from;
  const Config file = resolveConfig({"", dir / "mine.toml", {}}, &from);
  EXPECT_EQ(file.name, "mine");
  EXPECT_EQ(file.domain.length_mm, presetConfig("quick").domain.length_mm);
  EXPECT_EQ(file.deviations, presetConfig("quick").deviations);
  EXPECT_EQ(file.wire.pressure_MPa, 0.5);
  EXPECT_EQ(from, "preset 'quick' + " + (dir / "mine.toml").string());
  // ... or on top of the preset its `base` names (the paper's, here), which --preset must
  // not contradict.
  writeFile(dir / "full.toml", "base = \"paper\"\n[wire]\npressure_MPa = 0.5\n");
  const Config paper = resolveConfig({"", dir / "full.toml", {}}, &from);
  EXPECT_EQ(paper.domain.length_mm, 1.0);
  EXPECT_EQ(paper.wire.pressure_MPa, 0.5);
  EXPECT_EQ(from, "preset 'paper' + " + (dir / "full.toml").string());
  EXPECT_EQ(resolveConfig({"paper", dir / "full.toml", {}}).domain.length_mm, 1.0);
  const std::string clash = kerf::testing::errorOf<ConfigError>([&] {
    resolveConfig({"tiny", dir / "full.toml", {}});
  });
  EXPECT_NE(clash.find("full.toml:1: base = \"paper\" and --preset tiny disagree"),
            std::string::npos)
      << clash;
  writeFile(dir / "typo.toml", "base = \"quik\"\n");
  const std::string typo = kerf::testing::errorOf<ConfigError>([&] {
    resolveConfig({"", dir / "typo.toml", {}});
  });
  EXPECT_NE(typo.find("typo.toml:1: base = \"quik\""), std::string::npos) << typo;
  EXPECT_NE(typo.find("paper, quick, reduced, tiny"), std::string::npos) << typo;
  // Preset, then file, then --set in order.
  const Config all = resolveConfig(
      {"tiny", dir / "mine.toml", {"wire.speed_m_s=15", "wire.speed_m_s=20", "grains.grit=F600"}});
  EXPECT_EQ(all.name, "mine");
  EXPECT_EQ(all.domain.length_mm, presetConfig("tiny").domain.length_mm);
  EXPECT_EQ(all.wire.pressure_MPa, 0.5);  // from the file
  EXPECT_EQ(all.wire.speed_m_s, 20.0);    // the last --set wins
  EXPECT_EQ(all.grains.grit, "F600");
  EXPECT_EQ(all.deviations, presetConfig("tiny").deviations);
  // Cross-key failure after all layers, naming them.
  const std::string msg = kerf::testing::errorOf<ConfigError>([&] {
    resolveConfig({"quick", "", {"removal.release_force_mN=4"}});
  });
  EXPECT_NE(msg.find("preset 'quick' + --set: removal.release_force_mN = 4 must be below"),
            std::string::npos)
      << msg;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kerf::config
