#pragma once
// The sawing process's parameters in SI, built once from the user-unit Config (as Jolt
// turns its settings into runtime objects): every unit conversion and every parsed choice
// of the core is made here, once, and the set-up, the step and the checks read these.
// The Config itself stays the record of the run (config.toml, the checkpoint's check).
#include <array>
#include <cstdint>
#include <string_view>

#include "kerf/dem/model_table.hpp"
#include "kerf/dem/world.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/saw/config.hpp"
#include "kerf/saw/removal.hpp"
#include "kerf/slurry/slurry_field.hpp"

namespace kerf::saw {

// The process's choices, each an enum with its name table in enum order (as the contact
// sub-models, dem/model_table.hpp): ProcessParams parses the config's strings by them, and
// config/'s registry takes the allowed values from them.
template <class E>
struct Choice {
  std::string_view name;
  E model;
};
/// ingot.update: how the profile moves by the depths (MODEL.md 2).
enum class ProfileUpdate : std::uint8_t {
  Radial,  // vertices move radially from the wire's centre (the paper)
  Normal,  // each element offset along its normal
};
inline constexpr std::array<Choice<ProfileUpdate>, 2> kProfileUpdates = {
    {{"radial", ProfileUpdate::Radial}, {"normal", ProfileUpdate::Normal}}};
/// ingot.remesh: where the profile's vertices are kept (MODEL.md 2).
enum class Remesh : std::uint8_t {
  Material,  // on the material, as they move
  Window,    // resampled each step on a mesh attached to the wire
};
inline constexpr std::array<Choice<Remesh>, 2> kRemeshes = {
    {{"material", Remesh::Material}, {"window", Remesh::Window}}};
/// removal.event_force: the force an event records (MODEL.md 2).
enum class EventForce : std::uint8_t {
  Elastic,  // the elastic normal force
  Total,    // elastic + dashpot
};
inline constexpr std::array<Choice<EventForce>, 2> kEventForces = {
    {{"elastic", EventForce::Elastic}, {"total", EventForce::Total}}};
/// wire.ingot_removal: what a wire-ingot contact removes (MODEL.md 2).
enum class WireRemoval : std::uint8_t {
  Preston,  // per unit normal impulse what the grains remove per unit of theirs
  None,     // nothing
};
inline constexpr std::array<Choice<WireRemoval>, 2> kWireRemovals = {
    {{"preston", WireRemoval::Preston}, {"none", WireRemoval::None}}};
static_assert(dem::inEnumOrder(kProfileUpdates) && dem::inEnumOrder(kRemeshes) &&
              dem::inEnumOrder(kEventForces) && dem::inEnumOrder(kWireRemovals));

/// The removal model's constants in SI from removal.* (mN, um/N^n, degrees, GPa,
/// MPa sqrt(m)): the conversion ProcessParams makes, also for `kerf report`'s recomputed
/// volumes of a run's events (output/run_report).
RemovalParams removalParams(const RemovalConfig& c);

/// The stop rule's bounds (process.*, MODEL.md 3), dimensionless or counts of steps; their
/// defaults are the Config's.
struct StopRule {
  int windowSteps = 0;
  int minSteps = 0;
  int maxSteps = 0;
  double stationaryTolerance = 0.0;
  double maxWireContactFraction = 0.0;
  double wireBearingShare = 0.0;
  double maxFrontLagFraction = 0.0;
  double maxKerfWideningPerFeed = 0.0;
  double maxRateRatio = 0.0;
  /// With ingot.remesh = "window" and process.require_window_fed: the wire's feed needed
  /// before the window's first step, the window length R0 (1 + 1 / flank_partitions) [m];
  /// 0: no such condition.
  double windowFedLength = 0.0;
};

/// The grains to draw (MODEL.md 5): SiC of a FEPA grit and Si debris by volume.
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
  /// Throws std::runtime_error for a grit or grain shape kerf does not know and
  /// std::invalid_argument for a choice outside its table (config/config_toml has already refused
  /// those; a Config built by hand may still hold them).
  explicit ProcessParams(const Config& config);

  /// The DEM world's parameters for a scene of period `periodLength` [m] with the config's
  /// contact model (skin, overlap guard, pair table, normal, damping and tangential laws):
  /// the one builder of dem::WorldParams from a config. `sawing` adds what only the process's
  /// scene has: the grains' friction on the steel wire (contact.wire_friction) and the
  /// multi-rate integrator (integrator.long_step_ratio); `kerf bench`'s box of steel walls
  /// takes neither.
  dem::WorldParams worldParams(double periodLength, bool sawing) const;

  dem::WorldParams contact;     // the contact model alone, no period (worldParams' base)
  double wireFriction = -1.0;   // contact.wire_friction, < 0: contact.friction
  int longStepRatio = 1;        // integrator.long_step_ratio
  dem::WorldParams world;       // worldParams(periodLength, true) (dt: set-up)
  slurry::SlurryParams slurry;  // viscosity, wire radius, shear torque
  GrainDrawParams grains;
  std::uint64_t seed = 1;

  double periodLength = 0.0;  // L [m]
  // The wire (MODEL.md 6).
  double wireRadius = 0.0;         // d_w / 2 [m]
  int wireSides = 64;              // of the prism
  double wireSpeed = 0.0;          // along z [m/s]
  double wireDampingTime = 0.0;    // tau_w [s]
  double wireInertiaLength = 0.0;  // the length whose mass the wire has (L unless set) [m]
  double lappingForce = 0.0;       // F_L = p d_w L towards the front (+y) [N]
  // The ingot and its profile.
  double initialGap = 0.0;      // R0 - d_w / 2 [m]
  double initialSideGap = 0.0;  // the same at the sides (ingot.side_gap_ratio) [m]
  double ingotThickness = 0.0;  // of the elements [m]
  int flankPartitions = 0, frontPartitions = 0, elementsAlongWire = 1;
  ProfileUpdate update = ProfileUpdate::Radial;  // ingot.update
  Remesh remesh = Remesh::Material;              // ingot.remesh
  double initialKerfWidth = 0.0;  // d_w + 2 side gaps [m] (Results::initialKerfWidth)
  // Removal and the process step.
  double period = 0.0;                          // dT [s]
  double maxDepth = 0.0;                        // du* [m]
  double footprintDiameters = 0;                // footprint width / d_eq
  int rateMemorySteps = 1;                      // removal.rate_memory_steps
  EventForce eventForce = EventForce::Elastic;  // removal.event_force
  WireRemoval wireRemoval = WireRemoval::None;  // wire.ingot_removal
  RemovalParams removal;                        // removal.* in SI
  StopRule stop;                                // the stop rule (MODEL.md 3)
  // The process zone.
  double zoneBehindWire = 0.0;  // [m], 0 = the initial flank ends
  bool replenish = false;
  bool inflowFill = false;       // grains.inflow_fill
  int inflowSectors = 8;         // grains.inflow_sectors
  double renewalFraction = 0.0;  // grains.renewal_fraction
  // Time step (MODEL.md 1).
  double dtGiven = 0.0;         // contact.dt_s [s]; 0 = from dtSafety
  double dtSafety = 0.1;        // C
  double stiffnessScale = 1.0;  // contact.stiffness_scale (the time step's message)
  int forceSamples = 0;         // output.force_samples
};

}  // namespace kerf::saw
