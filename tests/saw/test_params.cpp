// The sawing process's SI parameters, built once from the user-unit Config:
// each conversion and parsed choice, against the units the keys are documented in.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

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
  EXPECT_TRUE(p.radialUpdate);
  EXPECT_TRUE(p.elasticEventForce);
  EXPECT_FALSE(p.prestonWire);  // the paper's wire-ingot contact removes nothing
  EXPECT_FALSE(p.windowRemesh);
  EXPECT_EQ(p.rateMemorySteps, 1);
  EXPECT_EQ(p.footprintDiameters, 0.0);
  ASSERT_NE(p.grains.grit, nullptr);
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
  EXPECT_FALSE(p.radialUpdate);
  EXPECT_FALSE(p.elasticEventForce);
  EXPECT_TRUE(p.prestonWire);
  EXPECT_TRUE(p.windowRemesh);
  EXPECT_EQ(p.rateMemorySteps, 7);
  c.grains.grit = "F9999";
  EXPECT_THROW(ProcessParams{c}, std::runtime_error);
}

}  // namespace kerf::saw
