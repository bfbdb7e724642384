#pragma once
// The set-up of the sawing scene (MODEL.md 5-7, 1): the grains drawn and placed, the wire, the
// ingot elements of the profile, the time step. SawingProcess builds its scene with these
// and re-uses the placement and the ingot pieces during the run.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "kerf/dem/world.hpp"
#include "kerf/geom/random.hpp"
#include "kerf/saw/config.hpp"
#include "kerf/saw/ingot_profile.hpp"
#include "kerf/saw/params.hpp"

namespace kerf::saw {

/// Thrown by the set-up when the config, though every key is in its range, gives a set-up
/// that cannot run (a time step that is not finite, or too many DEM steps per process
/// step): bad input. The message names the keys.
struct SetupError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
/// The most DEM steps one process step may take (an int, and weeks of computing per step
/// at today's speeds); the paper's baseline takes about 1e6.
inline constexpr double kMaxDemStepsPerPeriod = 1e9;

/// Static facts of the set-up (reported once).
struct SetupInfo {
  int sicGrains = 0, debrisGrains = 0;
  double sicVolume = 0.0, debrisVolume = 0.0;  // [m^3]
  double gapVolume = 0.0;                      // [m^3]
  double initialVolumeFraction = 0.0;          // grains / gap
  /// grains / gap ahead of the wire's centre after the initial placement: the inflow's
  /// volume fraction that grains.inflow_fill keeps there.
  double inflowVolumeFraction = 0.0;
  double timeStep = 0.0;  // [s]
  int demStepsPerPeriod = 0;
  double wireMass = 0.0, lappingForce = 0.0;  // [kg], [N]
  /// Order of the initial random sequential addition: "random" (the grains as drawn) or,
  /// where that jams before every grain fits, "largest first" (denser packings).
  std::string placement = "random";
};

/// One generated grain (shape in the world, class, material, d_eq), indexed by its id: the
/// full set, in the zone or not.
struct GrainTemplate {
  std::uint32_t shape;
  std::uint8_t material, shapeClass;
  double dEq;
};

/// Draws the SiC grains and then the debris up to its volume fraction (MODEL.md 5), adds
/// their shapes to `world` and counts them in `setup`. Returns the templates by id;
/// `maxRadius` receives the largest circumradius.
std::vector<GrainTemplate> drawGrains(const GrainDrawParams& p, geom::Rng& rng, dem::World& world,
                                      SetupInfo& setup, double& maxRadius);

/// Adds the wire (MODEL.md 6): one prism spanning the period and `zMargin` beyond it (it
/// is invariant along z), its mass, damping, axial speed and lapping force; fills `setup`.
void addWire(const ProcessParams& p, double zMargin, dem::World& world, SetupInfo& setup);

/// The y below which a grain has left the process zone: the flank ends, or `zoneBehindWire`
/// behind the wire centre where that is higher.
double zoneEndY(const IngotProfile& profile, double wireY, double zoneBehindWire);

/// Random sequential addition of the grains `which` (template ids) into the gap between
/// the wire and the profile, without overlap; returns how many fit. Without `unplaced` it
/// stops at the first that does not fit (initial placement); with it, those are listed
/// there and the rest still placed (re-insertion). The drag coefficients are the caller's.
std::size_t placeGrains(dem::World& world, const IngotProfile& profile, const ProcessParams& p,
                        std::span<const GrainTemplate> templates,
                        std::span<const std::size_t> which, geom::Rng& rng,
                        std::vector<std::size_t>* unplaced = nullptr);

/// One grain (template id `t`) placed at random in sector `sector` of the `sectors` ahead
/// of the wire's centre (saw/inflow.hpp), uniformly by area, with the same tests as
/// placeGrains; returns whether it fit.
bool placeInSector(dem::World& world, const IngotProfile& profile, const ProcessParams& p,
                   std::span<const GrainTemplate> templates, std::size_t t, int sector, int sectors,
                   geom::Rng& rng);

/// Gap kept between a placed grain's bounding sphere and the walls: more than the sag of
/// the front chords (R0 (1 - cos(pi/50)) ~ 0.2 um for the paper's kerf) [m].
inline constexpr double kPlacementMargin = 0.3e-6;

/// The initial placement: every template in the order drawn; where that jams, again from
/// the same random state with the largest grains first (setup.placement). Throws
/// std::runtime_error when even that leaves a grain out.
void placeInitialGrains(dem::World& world, const IngotProfile& profile, const ProcessParams& p,
                        std::span<const GrainTemplate> templates, geom::Rng& rng, SetupInfo& setup);

/// The ingot elements of the profile as pieces of the world (MODEL.md 7): per partition
/// `elementsAlongWire` extruded quads (one spanning the period and `zMargin` beyond it, or
/// several with periodic images), and the partitions' areas.
class IngotPieces {
 public:
  /// Adds the pieces of `profile` to `world` (once, at the set-up).
  void build(const IngotProfile& profile, const ProcessParams& p, double zMargin,
             dem::World& world);
  /// Replaces their shapes by those of the moved `profile` (same partitions).
  void rebuild(const IngotProfile& profile, dem::World& world);
  /// Area of each partition's inner face [m^2].
  std::span<const double> areas() const { return area_; }

 private:
  void update(const IngotProfile& profile, dem::World& world, bool firstTime);
  std::vector<std::uint32_t> first_;  // first piece index of each partition
  std::vector<double> area_;
  int along_ = 1;
  double L_ = 0.0, thickness_ = 0.0, zMargin_ = 0.0;
};

/// The time step (MODEL.md 1): contact.dt_s, or C min sqrt(m / k_ref) over the grains with
/// the law's reference stiffness; then a whole number of steps per period. Fills
/// setup.timeStep and setup.demStepsPerPeriod. Throws SetupError (naming the config's keys)
/// for a dt that is not finite and positive or too many steps per period.
void chooseTimeStep(const dem::World& world, const ProcessParams& p, SetupInfo& setup);

/// The gap between wire and profile [m^3] (kerf polygon minus the wire prism, times L).
double gapVolume(const IngotProfile& profile, const ProcessParams& p);

}  // namespace kerf::saw
