#include "kerf/saw/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "kerf/analysis/stationarity.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/saw/removal.hpp"

namespace kerf::saw {

bool wireOnIngot(const StepRecord& s, double bearingShare) {
  return s.wireGap <= 0.0 || s.wireLoadShare > bearingShare;
}

namespace {
// The wire's feed over the window that starts at step index `first` (to the last step).
double windowFeed(const std::vector<StepRecord>& steps, std::size_t first) {
  return steps.back().feed - (first > 0 ? steps[first - 1].feed : 0.0);
}

// Minus the least-squares slope of the wire-ingot gap against the step over the steps from
// index `first` to the last, per mean feed per step (Results::frontLagFraction).
double fittedFrontLag(const std::vector<StepRecord>& steps, int first) {
  const int end = static_cast<int>(steps.size());
  const int n = end - first;
  if (n < 2) return std::nan("");
  double mx = 0.0, my = 0.0;
  for (int i = first; i < end; ++i) {
    mx += i;
    my += steps[i].wireGap;
  }
  mx /= n;
  my /= n;
  double sxy = 0.0, sxx = 0.0;
  for (int i = first; i < end; ++i) {
    sxy += (i - mx) * (steps[i].wireGap - my);
    sxx += (i - mx) * (i - mx);
  }
  const double feedPerStep = windowFeed(steps, static_cast<std::size_t>(first)) / n;
  if (!(feedPerStep > 0.0)) return std::nan("");
  return -(sxy / sxx) / feedPerStep;
}

// The front must advance with the wire: the wire moved forward over the window, and the
// wire-ingot gap's least-squares drift over the window (fittedFrontLag: the gap's slope
// against the step per mean feed per step) is within max_front_lag_fraction of zero. A wire
// still closing its initial gap, or sinking into a front that lags, fails here; so does a
// front running away from the wire. Returns what failed, or "" when the front keeps up.
std::string frontLag(const ProcessParams& p, const std::vector<StepRecord>& steps,
                     std::size_t first) {
  if (!(windowFeed(steps, first) > 0.0)) return "the wire did not advance over the window";
  const double lag = fittedFrontLag(steps, static_cast<int>(first));
  if (!(std::abs(lag) <= p.stop.maxFrontLagFraction)) {
    char text[240];
    std::snprintf(text, sizeof text,
                  "the front did not advance with the wire (the wire-ingot gap's fitted drift "
                  "over the window is %.3g of the wire's feed, more than "
                  "process.max_front_lag_fraction = %g)",
                  lag, p.stop.maxFrontLagFraction);
    return text;
  }
  return "";
}

// The kerf must have stopped widening against the front's advance: a kerf that starts
// narrower than the grains saw it widens by tenths of a micrometre per micrometre of feed
// for hundreds of steps, and over a window of slow feed that stays inside the relative
// tolerance. Returns what failed, or "".
std::string stillWidening(const ProcessParams& p, const std::vector<StepRecord>& steps,
                          std::size_t first, double widening) {
  const double feed = windowFeed(steps, first);
  if (!(widening <= p.stop.maxKerfWideningPerFeed * std::max(feed, 0.0))) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the kerf still widened by %.3g um over the window against %.3g um of the "
                  "wire's feed (more than process.max_kerf_widening_per_feed = %g of it)",
                  widening * 1e6, feed * 1e6, p.stop.maxKerfWideningPerFeed);
    return text;
  }
  return "";
}
}  // namespace

WindowRates windowRates(const ProcessParams& p, const std::vector<StepRecord>& steps,
                        const std::vector<std::vector<PartitionRecord>>& partitions, int window) {
  WindowRates w;
  const int n = static_cast<int>(steps.size());
  window = std::min(window, n);
  if (window <= 0 || partitions.size() != steps.size()) return w;
  const int first = n - window;
  const std::size_t np = partitions.back().size();
  w.meanRate.assign(np, 0.0);
  const double period = p.period;
  double removed = 0.0, width = 0.0;
  for (int s = first; s < n; ++s) {
    w.processTime += steps[s].scale * period;
    removed += steps[s].removedVolume + steps[s].wireRemovedVolume;
    width += steps[s].kerfWidth / window;
    for (std::size_t k = 0; k < np && k < partitions[s].size(); ++k)
      w.meanRate[k] += partitions[s][k].rate / window;
  }
  // Sine over the front partitions (paper: 9 to 33), theta = the partition's nominal angle
  // in the layout (MODEL.md 3), not the direction its element faces after many updates.
  std::vector<double> theta, rate;
  const int frontFirst = p.flankPartitions;
  const int frontCount = p.frontPartitions;
  for (int j = 0; j < frontCount && static_cast<std::size_t>(frontFirst + j) < np; ++j) {
    theta.push_back(IngotProfile::nominalFrontAngle(j, frontCount));
    rate.push_back(w.meanRate[static_cast<std::size_t>(frontFirst + j)]);
  }
  if (rate.size() >= 3) {
    w.fit = analysis::fitSine(theta, rate);
    w.fitted = true;
  }
  if (w.processTime > 0.0)
    w.feedRate = windowFeed(steps, static_cast<std::size_t>(first)) / w.processTime;
  const double t0 = first > 0 ? steps[first - 1].time : 0.0;
  const double tw = steps.back().time - t0;
  const double length = p.periodLength;
  if (tw > 0.0 && width > 0.0 && length > 0.0)
    w.equivalentFeedRate = removed / tw / (width * length);
  return w;
}

namespace {
// The window's rates must agree (process.max_rate_ratio): in a stationary state the front
// advances at the feed rate, so the fitted sine's maximum (the front's normal speed at its
// apex) and the volume-equivalent feed rate (all of the removal going into the advance)
// are that speed too. Where they are not, the time scale s of the steps or the shape of
// the front is still changing, or the rates are shot noise. Returns what failed, or "".
std::string ratesDisagree(const ProcessParams& p, const std::vector<StepRecord>& steps,
                          const std::vector<std::vector<PartitionRecord>>& partitions) {
  const WindowRates w = windowRates(p, steps, partitions, p.stop.windowSteps);
  if (!w.fitted || !(w.feedRate > 0.0))
    return "the window's rates cannot be compared (no sine fit over the front, or no feed)";
  const double f = p.stop.maxRateRatio;
  const double sine = w.fit.maximum / w.feedRate, veq = w.equivalentFeedRate / w.feedRate;
  auto within = [f](double q) { return q >= 1.0 / f && q <= f; };
  if (within(sine) && within(veq)) return "";
  char text[320];
  std::snprintf(text, sizeof text,
                "the window's rates disagree: the fitted sine's maximum is %.3g and the "
                "volume-equivalent feed rate %.3g times the feed rate (allowed: within a "
                "factor process.max_rate_ratio = %g either way)",
                sine, veq, f);
  return text;
}

// With ingot.remesh = "window" (process.require_window_fed), the window's widths must be of
// material the run cut: the initial kerf's flank vertices leave the profile once the wire
// has fed R0 and a spacing R0 / flank_partitions past them (MODEL.md 2, "The profile's
// window"), so the wire's feed before the window's first step must be at least that.
std::string initialKerfInWindow(const ProcessParams& p, const std::vector<StepRecord>& steps,
                                std::size_t first) {
  const double length = p.stop.windowFedLength;
  if (!(length > 0.0)) return "";
  const double fed = first > 0 ? steps[first - 1].feed : 0.0;
  if (fed >= length) return "";
  char text[320];
  std::snprintf(text, sizeof text,
                "the initial kerf is still in the profile's window: the wire had fed %.1f um "
                "before the window's first step, less than the window length R0 + R0 / "
                "flank_partitions = %.1f um (process.require_window_fed)",
                fed * 1e6, length * 1e6);
  return text;
}
}  // namespace

StopCheck stopCheck(const ProcessParams& p, const std::vector<StepRecord>& steps,
                    const std::vector<std::vector<PartitionRecord>>& partitions) {
  StopCheck out;
  const int window = p.stop.windowSteps;
  const int have = static_cast<int>(steps.size());
  if (have < std::max(window, p.stop.minSteps)) {
    out.reason = "fewer steps than process.window_steps and process.min_steps";
    return out;
  }
  const std::size_t first = steps.size() - static_cast<std::size_t>(window);
  // A kerf that does not move is not a stationary sawing state: at least half of the
  // window's steps must have removed material (choice).
  int moved = 0, resting = 0;
  for (std::size_t i = first; i < steps.size(); ++i) {
    moved += steps[i].moved ? 1 : 0;
    resting += wireOnIngot(steps[i], p.stop.wireBearingShare) ? 1 : 0;
  }
  if (2 * moved < window) {
    out.reason = "the profile moved in fewer than half of the window's steps";
    return out;
  }
  std::vector<double> widths(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) widths[i] = steps[i].kerfWidth;
  if (!analysis::isStationary(widths, window, p.stop.stationaryTolerance)) {
    out.reason = "the kerf width changed by more than process.stationary_tolerance over the window";
    return out;
  }
  const analysis::WindowStats w = analysis::windowStats(widths, window);
  if (const std::string why = stillWidening(p, steps, first, w.max - w.min); !why.empty()) {
    out.reason = why;
    return out;
  }
  // The wire resting on the ingot is not sawing, however constant the width (MODEL.md 3).
  if (resting > p.stop.maxWireContactFraction * window) {
    char share[120] = "carried load through it";  // wire_bearing_share 0: any load
    if (p.stop.wireBearingShare > 0.0)
      std::snprintf(share, sizeof share,
                    "carried more than process.wire_bearing_share = %g of the lapping load "
                    "through it",
                    p.stop.wireBearingShare);
    char text[320];
    std::snprintf(text, sizeof text,
                  "the wire rested on the ingot (ended the step on it, or %s) in %d of %d "
                  "window steps (process.max_wire_contact_fraction)",
                  share, resting, window);
    out.reason = text;
    return out;
  }
  out.reason = frontLag(p, steps, first);
  if (!out.reason.empty()) return out;
  out.reason = ratesDisagree(p, steps, partitions);
  if (!out.reason.empty()) return out;
  out.reason = initialKerfInWindow(p, steps, first);
  if (!out.reason.empty()) return out;
  out.stationary = true;
  out.reason = "stationary_sawing";
  return out;
}

bool kerfStationary(const ProcessParams& p, const std::vector<StepRecord>& steps,
                    const std::vector<std::vector<PartitionRecord>>& partitions) {
  return stopCheck(p, steps, partitions).stationary;
}

namespace {
void setStopReason(Results& r, const ProcessParams& p, const std::vector<StepRecord>& steps,
                   const std::vector<std::vector<PartitionRecord>>& partitions) {
  const StopCheck stop = stopCheck(p, steps, partitions);
  r.converged = stop.stationary;
  if (stop.stationary) {
    r.stopReason = "stationary_sawing";
    r.stopDetail =
        "kerf width stationary over the window, the profile moving, the wire off the "
        "ingot, the front advancing with it and the window's rates agreeing";
    if (p.stop.windowFedLength > 0.0)
      r.stopDetail += ", on material the run cut (the initial kerf out of the profile's window)";
  } else if (r.steps >= p.stop.maxSteps) {
    r.stopReason = "max_steps";
    r.stopDetail = "process.max_steps reached; not stationary sawing: " + stop.reason;
  } else {
    r.stopReason = "running";
    r.stopDetail = stop.reason;
  }
}

// The sums over the window (and the run's removal): rates, forces, events, kerf width,
// wire contact, removed volumes. Returns the depth moved per partition over the window.
std::vector<double> windowSums(Results& r, const ProcessParams& p,
                               const std::vector<StepRecord>& steps,
                               const std::vector<std::vector<PartitionRecord>>& partitions,
                               int np) {
  const int window = r.windowSteps;
  r.windowMaxForce.assign(np, 0.0);
  std::vector<double> windowDepth(static_cast<std::size_t>(np), 0.0);
  double wireV = 0.0, grainV = 0.0;
  for (int s = r.steps - window; s < r.steps; ++s) {
    r.windowWireLoadShare += steps[s].wireLoadShare / window;
    wireV += steps[s].wireRemovedVolume;
    grainV += steps[s].removedVolume;
    for (int k = 0; k < np; ++k) {
      windowDepth[k] += partitions[s][k].depth;
      r.windowMaxForce[k] = std::max(r.windowMaxForce[k], partitions[s][k].maxForce);
      r.windowEvents += partitions[s][k].events;
    }
    r.meanKerfWidth += steps[s].kerfWidth / window;
    r.windowWireContactSteps += steps[s].wireGap <= 0.0 ? 1 : 0;
    r.windowWireBearingSteps += wireOnIngot(steps[s], p.stop.wireBearingShare) ? 1 : 0;
    r.windowRemovalRate += steps[s].removedVolume;
  }
  for (int k = 0; k < np; ++k) r.maxEventForce = std::max(r.maxEventForce, r.windowMaxForce[k]);
  r.windowWireRemovalShare = wireV + grainV > 0.0 ? wireV / (wireV + grainV) : 0.0;
  r.frontLagFraction = fittedFrontLag(steps, r.steps - window);
  for (const StepRecord& s : steps) r.removedVolume += s.removedVolume;
  if (r.steps > 0) {
    const double t0 = r.steps > window ? steps[r.steps - window - 1].time : 0.0;
    const double tw = steps.back().time - t0;
    r.windowRemovalRate = tw > 0.0 ? r.windowRemovalRate / tw : 0.0;
    r.runRemovalRate = steps.back().time > 0.0 ? r.removedVolume / steps.back().time : 0.0;
  }
  return windowDepth;
}

// The window's rates (windowRates: the partitions' mean rates, the sine over the front, the
// feed rate and v_eq), the front's plain mean rate and the time-weighted sawing rate.
void frontRates(Results& r, const ProcessParams& p, const std::vector<StepRecord>& steps,
                const std::vector<std::vector<PartitionRecord>>& partitions,
                std::span<const double> windowDepth, int np) {
  WindowRates w = windowRates(p, steps, partitions, r.windowSteps);
  r.meanRate = std::move(w.meanRate);
  r.meanRate.resize(static_cast<std::size_t>(np), 0.0);
  r.windowProcessTime = w.processTime;
  r.feedRate = w.feedRate;
  r.equivalentFeedRate = w.equivalentFeedRate;
  std::vector<double> theta, timeRate;
  const int frontFirst = p.flankPartitions;
  const int frontCount = p.frontPartitions;
  for (int j = 0; j < frontCount && frontFirst + j < np; ++j) {
    const int k = frontFirst + j;
    theta.push_back(IngotProfile::nominalFrontAngle(j, frontCount));
    timeRate.push_back(r.windowProcessTime > 0.0 ? windowDepth[k] / r.windowProcessTime : 0.0);
    r.frontMeanRate += r.meanRate[k];
  }
  if (!theta.empty()) r.frontMeanRate /= static_cast<double>(theta.size());
  if (r.windowSteps > 0 && w.fitted) {
    r.fit = w.fit;
    r.sawingRate = r.fit.maximum;
    r.timeWeightedSawingRate = analysis::fitSine(theta, timeRate).maximum;
  }
  r.ratePerWireSpeed = r.sawingRate / p.wireSpeed;
}

// Orientation of the long axes relative to the wire axis (paper Fig. 17).
void orientations(Results& r, std::span<const Vec3> longAxes,
                  std::span<const std::uint8_t> shapeClass) {
  std::vector<Vec3> prolate;
  for (std::size_t i = 0; i < longAxes.size(); ++i)
    if (shapeClass[i] == static_cast<std::uint8_t>(geom::ShapeClass::Prolate))
      prolate.push_back(longAxes[i]);
  r.orientationAll = analysis::orientationStats(longAxes, Vec3::UnitZ());
  r.orientationProlate = analysis::orientationStats(prolate, Vec3::UnitZ());
  r.prolateCount = static_cast<int>(prolate.size());
}
}  // namespace

Results evaluateRun(const ProcessParams& p, const std::vector<StepRecord>& steps,
                    const std::vector<std::vector<PartitionRecord>>& partitions,
                    const IngotProfile& finalProfile, std::span<const Vec3> longAxes,
                    std::span<const std::uint8_t> shapeClass, int grainsLost) {
  Results r;
  const RemovalModel removal(p.removal);
  const int np = finalProfile.partitionCount();
  r.steps = static_cast<int>(steps.size());
  setStopReason(r, p, steps, partitions);
  r.grainsLost = grainsLost;
  r.windowSteps = std::min(p.stop.windowSteps, r.steps);
  const std::vector<double> windowDepth = windowSums(r, p, steps, partitions, np);
  r.crackDepth.assign(np, 0.0);
  for (int k = 0; k < np; ++k)
    r.crackDepth[k] = r.windowMaxForce[k] > 0.0 ? removal.crackDepth(r.windowMaxForce[k]) : 0.0;
  frontRates(r, p, steps, partitions, windowDepth, np);
  r.kerfWidth = finalProfile.kerfWidth();
  r.initialKerfWidth = p.initialKerfWidth;
  r.crackWidth = (p.update == ProfileUpdate::Normal
                      ? finalProfile.offsetCopy(r.crackDepth)
                      : finalProfile.moveRadialFromCopy(
                            r.crackDepth, Vec2(steps.empty() ? 0.0 : steps.back().wireX, 0.0)))
                     .kerfWidth();
  orientations(r, longAxes, shapeClass);
  return r;
}

}  // namespace kerf::saw
