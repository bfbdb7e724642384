#include "kerf/saw/removal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace kerf::saw {

RemovalModel::RemovalModel(const RemovalParams& p)
    : criticalForce(p.criticalForce),
      releaseForce(p.releaseForce),
      betaStar_(p.betaStar),
      exponent_(p.exponent),
      alpha_(p.alpha),
      hardness_(p.hardness),
      tanPhi_(p.tanPhi),
      volumeCoeff_(std::numbers::pi * std::sqrt(alpha_) * betaStar_ * betaStar_ /
                   (2.0 * tanPhi_ * std::sqrt(hardness_))),
      crackBeta_(p.crackBeta),
      toughness_(p.toughness) {}

double RemovalModel::lateralCrack(double F) const {
  return F > 0.0 ? betaStar_ * std::pow(F, exponent_) : 0.0;
}

double RemovalModel::indentDepth(double F) const {
  return F > 0.0 ? std::sqrt(alpha_ * F / hardness_) / tanPhi_ : 0.0;
}

double RemovalModel::removedVolume(double F) const {
  // Eq. 3 in closed form; the test checks it against pi/2 c_L^2 h from the two parts.
  return F > 0.0 ? volumeCoeff_ * std::pow(F, (4.0 * exponent_ + 1.0) / 2.0) : 0.0;
}

double RemovalModel::crackDepth(double F) const {
  return F > 0.0 ? std::cbrt(std::pow(crackBeta_ * F / toughness_, 2.0)) : 0.0;
}

void computeRemoval(std::span<const double> sumV0, std::span<const double> area, double period,
                    double maxDepth, RemovalStep& out) {
  if (sumV0.size() != area.size())
    throw std::invalid_argument("computeRemoval: sumV0 and area differ in size");
  if (!(period > 0.0)) throw std::invalid_argument("computeRemoval: period must be > 0");
  const std::size_t n = sumV0.size();
  out.rate.resize(n);  // no allocation once the buffers have this size
  for (std::size_t k = 0; k < n; ++k)
    // A partition of zero area cannot receive an event; treat it as no removal.
    out.rate[k] = area[k] > 0.0 ? sumV0[k] / (area[k] * period) : 0.0;
  depthsFromRates(out.rate, period, maxDepth, out);
}

void depthsFromRates(std::span<const double> rate, double period, double maxDepth,
                     RemovalStep& out) {
  if (!(period > 0.0)) throw std::invalid_argument("depthsFromRates: period must be > 0");
  const std::size_t n = rate.size();
  out.depth.resize(n);
  double rMax = 0.0;
  for (std::size_t k = 0; k < n; ++k) rMax = std::max(rMax, rate[k]);
  out.maxRate = rMax;
  if (!(rMax > 0.0)) {  // no event anywhere: nothing moves (MODEL.md 2)
    std::fill(out.depth.begin(), out.depth.end(), 0.0);
    out.scale = 0.0;
    out.moved = false;
    return;
  }
  out.scale = maxDepth / (rMax * period);
  // du_k = r_k s dT = du* r_k / r_max; the ratio form makes the largest depth exactly du*.
  for (std::size_t k = 0; k < n; ++k) out.depth[k] = maxDepth * (rate[k] / rMax);
  out.moved = true;
}

void rememberedRates(std::span<const double> current,
                     std::span<const std::vector<PartitionRecord>> earlier, int memorySteps,
                     std::vector<double>& out) {
  out.assign(current.begin(), current.end());
  const std::size_t used =
      std::min(earlier.size(), static_cast<std::size_t>(std::max(memorySteps, 1) - 1));
  if (used == 0) return;
  // Oldest first, then this step: one order of summation, whatever N.
  std::fill(out.begin(), out.end(), 0.0);
  for (std::size_t i = earlier.size() - used; i < earlier.size(); ++i) {
    if (earlier[i].size() != current.size())
      throw std::invalid_argument("rememberedRates: a step with another partition count");
    for (std::size_t k = 0; k < out.size(); ++k) out[k] += earlier[i][k].rate;
  }
  const double n = static_cast<double>(used + 1);
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = (out[k] + current[k]) / n;
}

void depositFootprint(std::span<const double> arcStart, int partition, double along, double width,
                      double v0, std::span<double> sumV0) {
  const int np = static_cast<int>(sumV0.size());
  if (!(width > 0.0)) {
    sumV0[partition] += v0;
    return;
  }
  const double total = arcStart[np];
  const double c = arcStart[partition] + along * (arcStart[partition + 1] - arcStart[partition]);
  const double lo = std::max(c - 0.5 * width, 0.0), hi = std::min(c + 0.5 * width, total);
  const double span = hi - lo;
  if (!(span > 0.0)) {
    sumV0[partition] += v0;
    return;
  }
  // First partition the interval touches (arcStart is sorted).
  int k = static_cast<int>(std::upper_bound(arcStart.begin(), arcStart.begin() + np, lo) -
                           arcStart.begin()) -
          1;
  k = std::clamp(k, 0, np - 1);
  for (; k < np && arcStart[k] < hi; ++k) {
    const double overlap = std::min(hi, arcStart[k + 1]) - std::max(lo, arcStart[k]);
    if (overlap > 0.0) sumV0[k] += v0 * overlap / span;
  }
}

}  // namespace kerf::saw
