#include "kerf/saw/params.hpp"

#include <stdexcept>
#include <string>

namespace kerf::saw {
namespace {
constexpr double kUm = 1e-6;
}  // namespace

ProcessParams::ProcessParams(const Config& c) : seed(c.grains.seed) {
  // Each value as the one expression the process has always used for it (the same
  // rounding, so the same bytes).
  periodLength = c.domain.length_mm * 1e-3;
  wireRadius = 0.5 * c.wire.diameter_um * kUm;
  world.periodLength = periodLength;
  world.skin = c.contact.skin_um * kUm;
  world.longStepRatio = c.integrator.long_step_ratio;
  world.geometryRefreshSteps = c.contact.geometry_refresh_steps;
  world.geometryTolerance = c.contact.geometry_tolerance;
  world.geometryCheck = c.contact.geometry_check;
  world.overlapAbortFraction = c.contact.overlap_abort_fraction;
  world.pairs =
      dem::PairTable(c.contact.stiffness_scale, c.contact.friction, c.contact.restitution);
  if (c.contact.wire_friction >= 0.0) {
    // The grains' contacts with the wire (steel); the wire-ingot contact is frictionless
    // whatever its entry says (World::wireIngotContacts).
    for (int m = 0; m < dem::kMaterialCount; ++m) {
      world.pairs.at(m, dem::kSteel).friction = c.contact.wire_friction;
      world.pairs.at(dem::kSteel, m).friction = c.contact.wire_friction;
    }
  }
  world.normalLaw = dem::parseNormalLaw(c.contact.law);
  world.damping = dem::parseDampingModel(c.contact.damping);
  world.tangential = dem::parseTangentialModel(c.contact.tangential);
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
  lappingForce = c.wire.pressure_MPa * 1e6 * c.wire.diameter_um * kUm * periodLength;
  initialGap = c.ingot.initial_gap_um * kUm;
  initialSideGap = c.ingot.side_gap_ratio * initialGap;
  ingotThickness = c.ingot.thickness_um * kUm;
  flankPartitions = c.ingot.flank_partitions;
  frontPartitions = c.ingot.front_partitions;
  elementsAlongWire = c.ingot.elements_along_wire;
  radialUpdate = c.ingot.update != "normal";
  windowRemesh = c.ingot.remesh == "window";
  period = c.process.period_us * kUm;
  maxDepth = c.process.max_depth_um * kUm;
  footprintDiameters = c.removal.footprint_diameters;
  rateMemorySteps = c.removal.rate_memory_steps;
  elasticEventForce = c.removal.event_force != "total";
  prestonWire = c.wire.ingot_removal == "preston";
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
