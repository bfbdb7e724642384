// The sawing process's SI parameters, built once from the user-unit Config:
// each conversion and parsed choice, against the units the keys are documented in.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "kerf/saw/params.hpp"

namespace kerf::saw {

TEST(ProcessParams, ConvertEveryUserUnitOnce) {
  Config c;  // the paper's defaults
  c.domain.length_mm = 0.1;
  c.wire.diameter_um = 140.0;
  c.wire.pressure_MPa = 0.3;
  c.ingot.initial_gap_um = 22.0;
  c.ingot.thickness_um = 10.0;
  c.process.period_us = 5.0;
  c.process.max_depth_um = 2.0;
  c.grains.zone_behind_wire_um = 60.0;
  c.grains.min_diameter_um = 4.0;
  c.contact.skin_um = 1.0;
  const ProcessParams p(c);
  // Relative 1e-15: the conversions are one or two roundings of exact decimal factors.
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-15 * std::abs(b); };
  EXPECT_TRUE(near(p.periodLength, 1e-4));
  EXPECT_TRUE(near(p.world.periodLength, 1e-4));
  EXPECT_TRUE(near(p.wireRadius, 70e-6));
  EXPECT_TRUE(near(p.slurry.wireRadius, 70e-6));
  EXPECT_TRUE(near(p.lappingForce, 0.3e6 * 140e-6 * 1e-4));  // F_L = p d_w L = 4.2 mN
  EXPECT_TRUE(near(p.initialGap, 22e-6));
  EXPECT_TRUE(near(p.ingotThickness, 10e-6));
  EXPECT_TRUE(near(p.period, 5e-6));
  EXPECT_TRUE(near(p.maxDepth, 2e-6));
  EXPECT_TRUE(near(p.zoneBehindWire, 60e-6));
  EXPECT_TRUE(near(p.grains.minDiameter, 4e-6));
  EXPECT_TRUE(near(p.world.skin, 1e-6));
  EXPECT_EQ(p.world.normalLaw, dem::NormalLaw::NassauerKuna);
  EXPECT_EQ(p.update, ProfileUpdate::Radial);
  EXPECT_EQ(p.eventForce, EventForce::Elastic);
  EXPECT_EQ(p.wireRemoval, WireRemoval::None);  // the paper's wire-ingot contact removes nothing
  EXPECT_EQ(p.remesh, Remesh::Material);
  EXPECT_EQ(p.rateMemorySteps, 1);
  EXPECT_EQ(p.footprintDiameters, 0.0);
  ASSERT_NE(p.grains.grit, nullptr);
  EXPECT_EQ(p.wireInertiaLength, p.periodLength);  // 0: the cell's own length
  c.wire.inertia_length_mm = 2.5;
  EXPECT_TRUE(near(ProcessParams(c).wireInertiaLength, 2.5e-3));
}

TEST(ProcessParams, WireFrictionSetsTheGrainWirePairsOnly) {
  Config c;
  c.contact.friction = 0.3;
  {
    const ProcessParams p(c);  // -1: the wire's pairs keep contact.friction
    EXPECT_EQ(p.world.pairs(dem::kSiliconCarbide, dem::kSteel).friction, 0.3);
  }
  c.contact.wire_friction = 0.6;
  const ProcessParams p(c);
  for (int m : {dem::kSiliconCarbide, dem::kSilicon}) {  // SiC grains and Si debris
    EXPECT_EQ(p.world.pairs(m, dem::kSteel).friction, 0.6);
    EXPECT_EQ(p.world.pairs(dem::kSteel, m).friction, 0.6);
  }
  EXPECT_EQ(p.world.pairs(dem::kSiliconCarbide, dem::kSilicon).friction, 0.3);  // the ingot
  EXPECT_EQ(p.world.pairs(dem::kSiliconCarbide, dem::kSiliconCarbide).friction, 0.3);
}

TEST(ProcessParams, ChoicesAreParsedOnce) {
  Config c;
  c.contact.law = "volumetric";
  c.ingot.update = "normal";
  c.removal.event_force = "total";
  c.wire.ingot_removal = "preston";
  c.ingot.remesh = "window";
  c.removal.rate_memory_steps = 7;
  const ProcessParams p(c);
  EXPECT_EQ(p.world.normalLaw, dem::NormalLaw::Volumetric);
  EXPECT_EQ(p.update, ProfileUpdate::Normal);
  EXPECT_EQ(p.eventForce, EventForce::Total);
  EXPECT_EQ(p.wireRemoval, WireRemoval::Preston);
  EXPECT_EQ(p.remesh, Remesh::Window);
  EXPECT_EQ(p.rateMemorySteps, 7);
  c.grains.grit = "F9999";
  EXPECT_THROW(ProcessParams{c}, std::runtime_error);
}

TEST(ProcessParams, AChoiceOutsideItsTableNamesTheKeyAndTheAllowedValues) {
  // io/ refuses such a value first (config_check); a Config built in code still gets a
  // clear error, and the registry's allowed values are the table's names.
  Config c;
  c.ingot.update = "sideways";
  try {
    const ProcessParams p(c);
    ADD_FAILURE() << "no error for ingot.update = sideways";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown ingot.update \"sideways\" (expected \"radial\" or \"normal\")");
  }
  c = Config{};
  c.wire.ingot_removal = "all";
  EXPECT_THROW(ProcessParams{c}, std::invalid_argument);
  EXPECT_EQ(dem::modelNames(kEventForces), (std::vector<std::string>{"elastic", "total"}));
  EXPECT_EQ(dem::modelNames(kRemeshes), (std::vector<std::string>{"material", "window"}));
}

TEST(ProcessParams, RemovalAndStopRuleInSI) {
  Config c;
  c.removal.critical_force_mN = 4.0;
  c.removal.release_force_mN = 2.0;
  c.removal.beta_star_um_per_N_n = 10.0;
  c.removal.hardness_GPa = 12.0;
  c.removal.half_angle_deg = 45.0;
  c.removal.toughness_MPa_sqrt_m = 0.5;
  c.process.window_steps = 12;
  c.process.max_rate_ratio = 1.5;
  c.wire.diameter_um = 100.0;
  c.ingot.initial_gap_um = 10.0;
  c.ingot.side_gap_ratio = 0.5;
  const ProcessParams p(c);
  // Relative 1e-15: one or two roundings of exact decimal factors (tan 45 deg: of pi / 4).
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-15 * std::abs(b); };
  EXPECT_TRUE(near(p.removal.criticalForce, 4e-3));
  EXPECT_TRUE(near(p.removal.releaseForce, 2e-3));
  EXPECT_TRUE(near(p.removal.betaStar, 10e-6));
  EXPECT_TRUE(near(p.removal.hardness, 12e9));
  EXPECT_TRUE(near(p.removal.tanPhi, 1.0));
  EXPECT_TRUE(near(p.removal.toughness, 0.5e6));
  EXPECT_EQ(p.stop.windowSteps, 12);
  EXPECT_EQ(p.stop.maxRateRatio, 1.5);
  EXPECT_TRUE(near(p.initialKerfWidth, 110e-6));  // d_w + 2 x 0.5 x 10 um
}

TEST(ProcessParams, TheBoxWorldHasTheContactModelWithoutTheWire) {
  // kerf bench's box (steel walls, no wire): the process's contact model, but neither the
  // grains' friction on the wire nor the multi-rate integrator.
  Config c;
  c.contact.friction = 0.3;
  c.contact.wire_friction = 0.9;
  c.integrator.long_step_ratio = 10;
  const ProcessParams p(c);
  const dem::WorldParams box = p.worldParams(2e-4, false);
  EXPECT_EQ(box.periodLength, 2e-4);
  EXPECT_EQ(box.pairs(dem::kSiliconCarbide, dem::kSteel).friction, 0.3);
  EXPECT_EQ(box.longStepRatio, 1);
  EXPECT_EQ(box.skin, p.world.skin);
  EXPECT_EQ(box.normalLaw, p.world.normalLaw);
  EXPECT_EQ(p.world.pairs(dem::kSiliconCarbide, dem::kSteel).friction, 0.9);
  EXPECT_EQ(p.world.longStepRatio, 10);
  EXPECT_EQ(p.world.periodLength, p.periodLength);
}

}  // namespace kerf::saw
