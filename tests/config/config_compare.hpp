#pragma once
// Field-by-field comparison of two Configs, written out by hand (not through the io key
// registry) so that a key missing from the registry shows up as a failed round trip.
#include <gtest/gtest.h>

#include "kerf/saw/config.hpp"

namespace kerf::test {

inline void expectSameConfig(const Config& a, const Config& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.deviations, b.deviations);
  EXPECT_EQ(a.domain.length_mm, b.domain.length_mm);
  EXPECT_EQ(a.grains.grit, b.grains.grit);
  EXPECT_EQ(a.grains.count, b.grains.count);
  EXPECT_EQ(a.grains.shape, b.grains.shape);
  EXPECT_EQ(a.grains.seed, b.grains.seed);
  EXPECT_EQ(a.grains.debris_volume_fraction, b.grains.debris_volume_fraction);
  EXPECT_EQ(a.grains.replenish, b.grains.replenish);
  EXPECT_EQ(a.grains.inflow_fill, b.grains.inflow_fill);
  EXPECT_EQ(a.grains.renewal_fraction, b.grains.renewal_fraction);
  EXPECT_EQ(a.grains.inflow_sectors, b.grains.inflow_sectors);
  EXPECT_EQ(a.grains.cuts, b.grains.cuts);
  EXPECT_EQ(a.grains.cut_depth_normal, b.grains.cut_depth_normal);
  EXPECT_EQ(a.grains.cut_depth_elongated, b.grains.cut_depth_elongated);
  EXPECT_EQ(a.grains.debris_d50_ratio, b.grains.debris_d50_ratio);
  EXPECT_EQ(a.grains.min_diameter_um, b.grains.min_diameter_um);
  EXPECT_EQ(a.grains.max_diameter_um, b.grains.max_diameter_um);
  EXPECT_EQ(a.grains.debris_min_diameter_um, b.grains.debris_min_diameter_um);
  EXPECT_EQ(a.grains.zone_behind_wire_um, b.grains.zone_behind_wire_um);
  EXPECT_EQ(a.wire.diameter_um, b.wire.diameter_um);
  EXPECT_EQ(a.wire.speed_m_s, b.wire.speed_m_s);
  EXPECT_EQ(a.wire.pressure_MPa, b.wire.pressure_MPa);
  EXPECT_EQ(a.wire.sides, b.wire.sides);
  EXPECT_EQ(a.contact.overlap_abort_fraction, b.contact.overlap_abort_fraction);
  EXPECT_EQ(a.wire.damping_time_s, b.wire.damping_time_s);
  EXPECT_EQ(a.wire.inertia_length_mm, b.wire.inertia_length_mm);
  EXPECT_EQ(a.ingot.flank_partitions, b.ingot.flank_partitions);
  EXPECT_EQ(a.ingot.front_partitions, b.ingot.front_partitions);
  EXPECT_EQ(a.ingot.thickness_um, b.ingot.thickness_um);
  EXPECT_EQ(a.ingot.elements_along_wire, b.ingot.elements_along_wire);
  EXPECT_EQ(a.ingot.initial_gap_um, b.ingot.initial_gap_um);
  EXPECT_EQ(a.ingot.side_gap_ratio, b.ingot.side_gap_ratio);
  EXPECT_EQ(a.slurry.viscosity_Pa_s, b.slurry.viscosity_Pa_s);
  EXPECT_EQ(a.slurry.literal_shear_torque, b.slurry.literal_shear_torque);
  EXPECT_EQ(a.contact.restitution, b.contact.restitution);
  EXPECT_EQ(a.contact.friction, b.contact.friction);
  EXPECT_EQ(a.contact.wire_friction, b.contact.wire_friction);
  EXPECT_EQ(a.contact.stiffness_scale, b.contact.stiffness_scale);
  EXPECT_EQ(a.contact.dt_safety, b.contact.dt_safety);
  EXPECT_EQ(a.contact.dt_s, b.contact.dt_s);
  EXPECT_EQ(a.contact.skin_um, b.contact.skin_um);
  EXPECT_EQ(a.contact.law, b.contact.law);
  EXPECT_EQ(a.contact.damping, b.contact.damping);
  EXPECT_EQ(a.contact.tangential, b.contact.tangential);
  EXPECT_EQ(a.contact.geometry_refresh_steps, b.contact.geometry_refresh_steps);
  EXPECT_EQ(a.contact.geometry_tolerance, b.contact.geometry_tolerance);
  EXPECT_EQ(a.contact.geometry_check, b.contact.geometry_check);
  EXPECT_EQ(a.removal.critical_force_mN, b.removal.critical_force_mN);
  EXPECT_EQ(a.removal.release_force_mN, b.removal.release_force_mN);
  EXPECT_EQ(a.removal.alpha, b.removal.alpha);
  EXPECT_EQ(a.removal.beta_star_um_per_N_n, b.removal.beta_star_um_per_N_n);
  EXPECT_EQ(a.removal.half_angle_deg, b.removal.half_angle_deg);
  EXPECT_EQ(a.removal.hardness_GPa, b.removal.hardness_GPa);
  EXPECT_EQ(a.removal.n, b.removal.n);
  EXPECT_EQ(a.removal.crack_beta, b.removal.crack_beta);
  EXPECT_EQ(a.removal.toughness_MPa_sqrt_m, b.removal.toughness_MPa_sqrt_m);
  EXPECT_EQ(a.process.period_us, b.process.period_us);
  EXPECT_EQ(a.process.max_depth_um, b.process.max_depth_um);
  EXPECT_EQ(a.process.window_steps, b.process.window_steps);
  EXPECT_EQ(a.process.stationary_tolerance, b.process.stationary_tolerance);
  EXPECT_EQ(a.process.max_steps, b.process.max_steps);
  EXPECT_EQ(a.process.min_steps, b.process.min_steps);
  EXPECT_EQ(a.process.max_wire_contact_fraction, b.process.max_wire_contact_fraction);
  EXPECT_EQ(a.process.wire_bearing_share, b.process.wire_bearing_share);
  EXPECT_EQ(a.process.max_front_lag_fraction, b.process.max_front_lag_fraction);
  EXPECT_EQ(a.process.max_kerf_widening_per_feed, b.process.max_kerf_widening_per_feed);
  EXPECT_EQ(a.output.vtk_every, b.output.vtk_every);
  EXPECT_EQ(a.output.force_samples, b.output.force_samples);
}

/// A config with every field away from its default (and awkward doubles and strings), so
/// that a round trip that drops or rounds any field fails.
inline Config everyFieldChanged() {
  Config c;
  c.name = "odd \"name\" with \\ and tab\t";
  c.deviations = {"first: 0.1 mm", "second with \"quotes\"", "unicode: 5 \xC2\xB5m"};
  c.domain.length_mm = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  c.grains.grit = "F400";
  c.grains.count = 1136;
  c.grains.shape = "prolate";
  c.grains.seed = 9007199254740992ULL;  // 2^53, the largest seed
  c.grains.debris_volume_fraction = 0.1137;
  c.grains.replenish = true;
  c.grains.inflow_fill = true;
  c.grains.renewal_fraction = 0.375;
  c.grains.inflow_sectors = 25;
  c.grains.cuts = 5;
  c.grains.cut_depth_normal = 0.25;
  c.grains.cut_depth_elongated = 0.05;
  c.grains.debris_d50_ratio = 1.0 / 3.0;
  c.grains.min_diameter_um = 4.5;
  c.grains.max_diameter_um = 9.5;
  c.grains.debris_min_diameter_um = 1.75;
  c.grains.zone_behind_wire_um = 70.0 + 1e-9;
  c.wire.diameter_um = 120.0;
  c.wire.speed_m_s = 15.0;
  c.wire.pressure_MPa = 0.7;
  c.wire.sides = 32;
  c.contact.overlap_abort_fraction = 0.5;
  c.wire.damping_time_s = 3.3e-7;
  c.wire.inertia_length_mm = 2.5;
  c.ingot.flank_partitions = 6;
  c.ingot.front_partitions = 21;
  c.ingot.thickness_um = 12.5;
  c.ingot.elements_along_wire = 3;
  c.ingot.initial_gap_um = 31.0;
  c.ingot.side_gap_ratio = 0.5;
  c.slurry.viscosity_Pa_s = 0.05;
  c.slurry.literal_shear_torque = true;
  c.contact.restitution = 0.9;
  c.contact.friction = 0.0;
  c.contact.wire_friction = 0.6;
  c.contact.stiffness_scale = 1e-4;
  c.contact.dt_safety = 0.05;
  c.contact.dt_s = 1e-9;
  c.contact.skin_um = 0.5;
  c.contact.law = "volumetric";
  c.contact.damping = "none";
  c.contact.tangential = "none";
  c.contact.geometry_refresh_steps = 20;
  c.contact.geometry_tolerance = 0.2;
  c.contact.geometry_check = true;
  c.removal.critical_force_mN = 4.0;
  c.removal.release_force_mN = 1.5;
  c.removal.alpha = 2.5;
  c.removal.beta_star_um_per_N_n = 14.0;
  c.removal.half_angle_deg = 65.0;
  c.removal.hardness_GPa = 11.0;
  c.removal.n = 0.8;
  c.removal.crack_beta = 0.2;
  c.removal.toughness_MPa_sqrt_m = 0.8;
  c.process.period_us = 12.0;
  c.process.max_depth_um = 1.5;
  c.process.window_steps = 20;
  c.process.stationary_tolerance = 0.02;
  c.process.max_steps = 300;
  c.process.min_steps = 50;
  c.process.max_wire_contact_fraction = 0.2;
  c.process.wire_bearing_share = 0.25;
  c.process.max_front_lag_fraction = 0.7;
  c.process.max_kerf_widening_per_feed = 0.05;
  c.output.vtk_every = 0;
  c.output.force_samples = 100;
  return c;
}

}  // namespace kerf::test
