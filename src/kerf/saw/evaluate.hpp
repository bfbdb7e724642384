#pragma once
// The evaluation of a sawing run (MODEL.md 3) from its records alone: the stop rule and the
// post-processing into Results (the window's rates, the sine fit over the front, widths,
// orientations). The process calls it after each step, `kerf report` on a run's files.
// It stays in saw/ rather than analysis/ because it reads saw's records, parameters and
// profile; analysis/ holds the generic pieces it uses (sine fit, stationarity,
// orientation statistics) and depends on nothing above geom.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "kerf/analysis/orientation.hpp"
#include "kerf/analysis/sine_fit.hpp"
#include "kerf/geom/vec.hpp"
#include "kerf/saw/ingot_profile.hpp"
#include "kerf/saw/params.hpp"
#include "kerf/saw/records.hpp"

namespace kerf::saw {

struct Results {
  double sawingRate = 0.0;        // maximum of the fitted sine [m/s]
  double ratePerWireSpeed = 0.0;  // sawing rate / wire speed [-]
  double kerfWidth = 0.0;         // [m]
  double crackWidth = 0.0;        // [m]
  bool converged = false;
  /// Which rule ended (or would end) the run: "stationary_sawing", "max_steps",
  /// "running" (neither yet), with the reason in words (MODEL.md 3).
  std::string stopReason = "running";
  std::string stopDetail;
  int steps = 0;
  int windowSteps = 0;  // steps actually evaluated
  int grainsLost = 0;
  analysis::SineFit fit{};             // rates in m/s
  std::vector<double> meanRate;        // per partition over the window [m/s]
  std::vector<double> windowMaxForce;  // per partition [N]
  std::vector<double> crackDepth;      // per partition from windowMaxForce [m]
  double meanKerfWidth = 0.0;          // over the window [m]
  /// The initial kerf's width, d_w + 2 side gaps (ingot.side_gap_ratio x initial_gap_um)
  /// [m]. Removal only widens a kerf: a width that stays at this value is the initial
  /// geometry, not a result of the sawing (docs/VALIDATION.md).
  double initialKerfWidth = 0.0;
  /// Robust companions of the fitted maximum, over the same window: the plain mean of the
  /// front partitions' mean rates [m/s] (no fit, no amplitude bias from noise), the number
  /// of removal events, and the largest event force [N].
  double frontMeanRate = 0.0;
  int windowEvents = 0;
  double maxEventForce = 0.0;
  /// Steps of the window that ended with the wire on the ingot (StepRecord::wireGap <= 0).
  int windowWireContactSteps = 0;
  /// Steps of the window in which the wire rested on the ingot (wireOnIngot): the count the
  /// stop rule uses.
  int windowWireBearingSteps = 0;
  /// Removed volume per DEM time [m^3/s], sum of V0 over the events divided by the time:
  /// over the window and over the whole run. No partition areas, no fit: the most robust
  /// measure of how much a set-up removes (Preston), though not the feed rate itself.
  double windowRemovalRate = 0.0, runRemovalRate = 0.0;
  double removedVolume = 0.0;  // whole run [m^3]
  /// Time-consistent rates over the window (MODEL.md 3): each step stands for s dT of
  /// process time. feedRate = wire feed / sum(s dT); timeWeightedSawingRate = the fitted
  /// sine's maximum of sum(du_k) / sum(s dT) per partition [m/s].
  double feedRate = 0.0, timeWeightedSawingRate = 0.0;
  /// The volume-equivalent feed rate v_eq [m/s]: the window's removal rate (grains and wire,
  /// per DEM time) over the mean kerf width times L, the speed at which a front of the
  /// kerf's width would advance if all of the removed volume went into the advance.
  double equivalentFeedRate = 0.0;
  double windowProcessTime = 0.0;    // sum of s dT over the window [s]
  double windowWireLoadShare = 0.0;  // mean over the window
  /// How fast the wire-ingot gap closed over the window, per unit of the wire's feed: minus
  /// the least-squares slope of the gap against the step, divided by the mean feed per step
  /// [-]. 0 when the front advances with the wire, 1 when it does not advance at all; NaN
  /// when the wire did not advance. The stop rule bounds it by max_front_lag_fraction.
  double frontLagFraction = 0.0;
  /// Share of the window's removed volume that the wire-ingot contact removed (Preston).
  double windowWireRemovalShare = 0.0;
  analysis::OrientationStats orientationAll{}, orientationProlate{};
  int prolateCount = 0;
};

/// The post-processing of MODEL.md 3 over the last window_steps steps, from the records
/// alone (so `kerf report` can recompute it from a run's files). `longAxes` and
/// `shapeClass`: the SiC grains at the end (for the orientation statistics).
Results evaluateRun(const ProcessParams& params, const std::vector<StepRecord>& steps,
                    const std::vector<std::vector<PartitionRecord>>& partitions,
                    const IngotProfile& finalProfile, std::span<const Vec3> longAxes,
                    std::span<const std::uint8_t> shapeClass, int grainsLost);
/// The stop rule (MODEL.md 3) over the last window_steps steps: the kerf width stationary,
/// the profile moving in at least half of the steps, the wire off the ingot in all but
/// max_wire_contact_fraction of them, and the front advancing with the wire (the wire's
/// feed over the window positive and the wire-ingot gap's least-squares drift over the window
/// at most max_front_lag_fraction of it, either way), and the kerf no longer widening against
/// the feed (max_kerf_widening_per_feed). `reason` says which
/// condition failed (or "stationary_sawing"). A step in which the wire rests on the ingot: it ended
/// on it (wireGap <= 0), or the wire-ingot contact carried more than `bearingShare`
/// (process.wire_bearing_share) of the lapping load on average over the period (with
/// wire.ingot_removal = "preston" the contact removes what it presses on, so the wire may be
/// off the ingot at the step's end and still have rested on it).
bool wireOnIngot(const StepRecord& s, double bearingShare);
struct StopCheck {
  bool stationary = false;
  std::string reason;  // "stationary_sawing" or what is missing, in words
};
/// ... and, last, the window's three rates agree (process.max_rate_ratio): the fitted sine's
/// maximum and the volume-equivalent feed rate each within that factor of the feed rate
/// (windowRates), which needs the partition records of the same steps.
StopCheck stopCheck(const ProcessParams& params, const std::vector<StepRecord>& steps,
                    const std::vector<std::vector<PartitionRecord>>& partitions);
/// stopCheck(...).stationary.
bool kerfStationary(const ProcessParams& params, const std::vector<StepRecord>& steps,
                    const std::vector<std::vector<PartitionRecord>>& partitions);

/// The rates of the last `window` steps (MODEL.md 3), shared by the stop rule and
/// evaluateRun: each partition's mean rate, the sine fitted to the front's (partitions
/// flank_partitions .. + front_partitions at their nominal angles; `fitted` false with fewer
/// than three), the process time sum(s dT), the feed rate (the wire's feed over it) and the
/// volume-equivalent feed rate (Results::equivalentFeedRate).
struct WindowRates {
  std::vector<double> meanRate;  // per partition [m/s]
  analysis::SineFit fit{};
  bool fitted = false;
  double processTime = 0.0;         // [s]
  double feedRate = 0.0;            // [m/s]
  double equivalentFeedRate = 0.0;  // [m/s]
};
WindowRates windowRates(const ProcessParams& params, const std::vector<StepRecord>& steps,
                        const std::vector<std::vector<PartitionRecord>>& partitions, int window);

}  // namespace kerf::saw
