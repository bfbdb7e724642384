#include "kerf/analysis/stationarity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kerf::analysis {

SampleStats sampleStats(std::span<const double> values) {
  SampleStats s;
  if (values.empty()) return s;
  const std::size_t m = values.size();
  s.count = static_cast<int>(m);
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(m);
  if (m > 1) {
    double ss = 0.0;  // two-pass: no cancellation for nearly constant series
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.stddev = std::sqrt(ss / static_cast<double>(m - 1));
  }
  return s;
}

WindowStats windowStats(std::span<const double> series, int window) {
  if (window <= 0 || series.empty()) return {};
  const std::size_t m = std::min(series.size(), static_cast<std::size_t>(window));
  return sampleStats(series.last(m));
}

bool isStationary(std::span<const double> series, int window, double tolerance) {
  if (window <= 0 || series.size() < static_cast<std::size_t>(window)) return false;
  const WindowStats s = windowStats(series, window);
  return s.max - s.min < tolerance * std::abs(s.mean);
}

std::vector<double> windowColumnMeans(std::span<const std::vector<double>> rows, int window) {
  if (rows.empty() || window <= 0) return {};
  const std::size_t m = std::min(rows.size(), static_cast<std::size_t>(window));
  const auto tail = rows.last(m);
  std::vector<double> mean(tail.front().size(), 0.0);
  for (const auto& row : tail) {
    if (row.size() != mean.size())
      throw std::invalid_argument("windowColumnMeans: rows differ in length");
    for (std::size_t k = 0; k < mean.size(); ++k) mean[k] += row[k];
  }
  for (double& v : mean) v /= static_cast<double>(m);
  return mean;
}

}  // namespace kerf::analysis
