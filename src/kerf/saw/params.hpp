#pragma once
// The sawing process's parameters in SI, built once from the user-unit Config (as Jolt
// turns its settings into runtime objects): every unit conversion and every parsed choice
// of the core is made here, once, and the set-up, the step and the checks read these.
// The Config itself stays the record of the run (config.toml, the checkpoint's check).
#include <cstdint>

#include "kerf/dem/world.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/saw/config.hpp"
#include "kerf/slurry/slurry_field.hpp"

namespace kerf::saw {

/// The grains to draw (MODEL.md 2.1): SiC of a FEPA grit and Si debris by volume.
struct GrainDrawParams {
  const geom::GritSpec* grit = nullptr;  // grains.grit
  geom::ShapeMode mode = geom::ShapeMode::Normal;
  geom::ShapeParams shape;
  int count = 0;                      // SiC grains
  double minDiameter = 0.0;           // lower size bound of the SiC [m], 0 = none
  double maxDiameter = 0.0;           // upper size bound of the SiC [m], 0 = none (ds3)
  double debrisD50Ratio = 0.5;        // debris d50 / SiC d50
  double debrisMinDiameter = 0.0;     // [m], 0 = none
  double debrisVolumeFraction = 0.0;  // debris volume / SiC volume
};

struct ProcessParams {
  /// Throws std::runtime_error for a grit or grain shape kerf does not know (io/config
  /// has already refused those; a Config built by hand may still hold them).
  explicit ProcessParams(const Config& config);

  dem::WorldParams world;       // L, skin, overlap guard, pair table, normal law (dt: set-up)
  slurry::SlurryParams slurry;  // viscosity, wire radius, shear torque
  GrainDrawParams grains;
  std::uint64_t seed = 1;

  double periodLength = 0.0;  // L [m]
  // The wire (MODEL.md 2.2).
  double wireRadius = 0.0;       // d_w / 2 [m]
  int wireSides = 64;            // of the prism
  double wireSpeed = 0.0;        // along z [m/s]
  double wireDampingTime = 0.0;  // tau_w [s]
  double lappingForce = 0.0;     // F_L = p d_w L towards the front (+y) [N]
  // The ingot and its profile.
  double initialGap = 0.0;      // R0 - d_w / 2 [m]
  double initialSideGap = 0.0;  // the same at the sides (ingot.side_gap_ratio) [m]
  double ingotThickness = 0.0;  // of the elements [m]
  int flankPartitions = 0, frontPartitions = 0, elementsAlongWire = 1;
  bool radialUpdate = true;   // ingot.update = "radial" (else "normal": offset)
  bool windowRemesh = false;  // ingot.remesh = "window" (else "material")
  // Removal and the process step.
  double period = 0.0;            // dT [s]
  double maxDepth = 0.0;          // du* [m]
  double footprintDiameters = 0;  // footprint width / d_eq
  int rateMemorySteps = 1;        // removal.rate_memory_steps
  bool elasticEventForce = true;  // removal.event_force = "elastic" (else "total")
  bool prestonWire = true;        // wire.ingot_removal = "preston" (else "none")
  // The process zone.
  double zoneBehindWire = 0.0;  // [m], 0 = the initial flank ends
  bool replenish = false;
  bool inflowFill = false;       // grains.inflow_fill
  int inflowSectors = 8;         // grains.inflow_sectors
  double renewalFraction = 0.0;  // grains.renewal_fraction
  // Time step (MODEL.md 3).
  double dtGiven = 0.0;   // contact.dt_s [s]; 0 = from dtSafety
  double dtSafety = 0.1;  // C
  int forceSamples = 0;   // output.force_samples
};

}  // namespace kerf::saw
