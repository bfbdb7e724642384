#include "kerf/saw/params.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace kerf::saw {
namespace {
constexpr double kUm = 1e-6;
}  // namespace

RemovalParams removalParams(const RemovalConfig& c) {
  RemovalParams p;
  p.criticalForce = c.critical_force_mN * 1e-3;
  p.releaseForce = c.release_force_mN * 1e-3;
  p.betaStar = c.beta_star_um_per_N_n * 1e-6;
  p.exponent = c.n;
  p.alpha = c.alpha;
  p.hardness = c.hardness_GPa * 1e9;
  p.tanPhi = std::tan(c.half_angle_deg * std::numbers::pi / 180.0);
  p.crackBeta = c.crack_beta;
  p.toughness = c.toughness_MPa_sqrt_m * 1e6;
  return p;
}

dem::WorldParams ProcessParams::worldParams(double L, bool sawing) const {
  dem::WorldParams w = contact;
  w.periodLength = L;
  if (!sawing) return w;
  w.longStepRatio = longStepRatio;
  if (wireFriction >= 0.0) {
    // The grains' contacts with the wire (steel); the wire-ingot contact is frictionless
    // whatever its entry says (World::wireIngotContacts).
    for (int m = 0; m < dem::kMaterialCount; ++m) {
      w.pairs.at(m, dem::kSteel).friction = wireFriction;
      w.pairs.at(dem::kSteel, m).friction = wireFriction;
    }
  }
  return w;
}

ProcessParams::ProcessParams(const Config& c) : seed(c.grains.seed) {
  // Each value as the one expression the process has always used for it (the same
  // rounding, so the same bytes).
  periodLength = c.domain.length_mm * 1e-3;
  wireRadius = 0.5 * c.wire.diameter_um * kUm;
  contact.skin = c.contact.skin_um * kUm;
  contact.geometryRefreshSteps = c.contact.geometry_refresh_steps;
  contact.geometryTolerance = c.contact.geometry_tolerance;
  contact.geometryCheck = c.contact.geometry_check;
  contact.overlapAbortFraction = c.contact.overlap_abort_fraction;
  contact.pairs =
      dem::PairTable(c.contact.stiffness_scale, c.contact.friction, c.contact.restitution);
  contact.normalLaw = dem::parseNormalLaw(c.contact.law);
  contact.damping = dem::parseDampingModel(c.contact.damping);
  contact.tangential = dem::parseTangentialModel(c.contact.tangential);
  wireFriction = c.contact.wire_friction;
  longStepRatio = c.integrator.long_step_ratio;
  world = worldParams(periodLength, true);
  stiffnessScale = c.contact.stiffness_scale;
  slurry.viscosity = c.slurry.viscosity_Pa_s;
  slurry.wireRadius = wireRadius;
  slurry.literalShearTorque = c.slurry.literal_shear_torque;

  grains.grit = geom::findGrit(c.grains.grit);
  if (grains.grit == nullptr) throw std::runtime_error("unknown grit '" + c.grains.grit + "'");
  const auto mode = geom::parseShapeMode(c.grains.shape);
  if (!mode) throw std::runtime_error("unknown grain shape '" + c.grains.shape + "'");
  grains.mode = *mode;
  grains.shape.cuts = c.grains.cuts;
  grains.shape.cutDepthNormal = c.grains.cut_depth_normal;
  grains.shape.cutDepthElongated = c.grains.cut_depth_elongated;
  grains.count = c.grains.count;
  grains.minDiameter = c.grains.min_diameter_um * kUm;
  grains.maxDiameter = c.grains.max_diameter_um * kUm;
  grains.debrisD50Ratio = c.grains.debris_d50_ratio;
  grains.debrisMinDiameter = c.grains.debris_min_diameter_um * kUm;
  grains.debrisVolumeFraction = c.grains.debris_volume_fraction;

  wireSides = c.wire.sides;
  wireSpeed = c.wire.speed_m_s;
  wireDampingTime = c.wire.damping_time_s;
  wireInertiaLength =
      c.wire.inertia_length_mm > 0.0 ? c.wire.inertia_length_mm * 1e-3 : periodLength;
  lappingForce = c.wire.pressure_MPa * 1e6 * c.wire.diameter_um * kUm * periodLength;
  initialGap = c.ingot.initial_gap_um * kUm;
  initialSideGap = c.ingot.side_gap_ratio * initialGap;
  ingotThickness = c.ingot.thickness_um * kUm;
  flankPartitions = c.ingot.flank_partitions;
  frontPartitions = c.ingot.front_partitions;
  elementsAlongWire = c.ingot.elements_along_wire;
  update = dem::parseModel(kProfileUpdates, c.ingot.update, "ingot.update");
  remesh = dem::parseModel(kRemeshes, c.ingot.remesh, "ingot.remesh");
  initialKerfWidth =
      (c.wire.diameter_um + 2.0 * c.ingot.side_gap_ratio * c.ingot.initial_gap_um) * 1e-6;
  period = c.process.period_us * kUm;
  maxDepth = c.process.max_depth_um * kUm;
  footprintDiameters = c.removal.footprint_diameters;
  rateMemorySteps = c.removal.rate_memory_steps;
  eventForce = dem::parseModel(kEventForces, c.removal.event_force, "removal.event_force");
  wireRemoval = dem::parseModel(kWireRemovals, c.wire.ingot_removal, "wire.ingot_removal");
  removal = removalParams(c.removal);
  stop.windowSteps = c.process.window_steps;
  stop.minSteps = c.process.min_steps;
  stop.maxSteps = c.process.max_steps;
  stop.stationaryTolerance = c.process.stationary_tolerance;
  stop.maxWireContactFraction = c.process.max_wire_contact_fraction;
  stop.wireBearingShare = c.process.wire_bearing_share;
  stop.maxFrontLagFraction = c.process.max_front_lag_fraction;
  stop.maxKerfWideningPerFeed = c.process.max_kerf_widening_per_feed;
  stop.maxRateRatio = c.process.max_rate_ratio;
  if (remesh == Remesh::Window && c.process.require_window_fed)
    stop.windowFedLength = (wireRadius + initialGap) * (1.0 + 1.0 / flankPartitions);
  zoneBehindWire = c.grains.zone_behind_wire_um * kUm;
  replenish = c.grains.replenish;
  inflowFill = c.grains.inflow_fill;
  inflowSectors = c.grains.inflow_sectors;
  renewalFraction = c.grains.renewal_fraction;
  dtGiven = c.contact.dt_s;
  dtSafety = c.contact.dt_safety;
  forceSamples = c.output.force_samples;
}

}  // namespace kerf::saw
