#pragma once
// The stop rule and evaluation-window statistics (MODEL.md 3, paper Sec. 2): the kerf width
// is stationary when it "did not change significantly for 30 steps".
#include <span>
#include <vector>

namespace kerf::analysis {

/// Mean and spread of a sample: kerf's one mean/standard-deviation routine (the stop
/// rule's window, the seeds of a sweep point).
struct SampleStats {
  double mean = 0.0;
  double stddev = 0.0;  // sample standard deviation (n - 1); 0 for one value
  double min = 0.0, max = 0.0;
  int count = 0;  // values used
};
using WindowStats = SampleStats;

/// Statistics of `values` (all zero when empty); the sum runs in order, the spread in a
/// second pass (no cancellation for nearly constant samples).
SampleStats sampleStats(std::span<const double> values);

/// Statistics of the last `window` values (all of them when the series is shorter).
WindowStats windowStats(std::span<const double> series, int window);

/// True when the last `window` values exist and max - min < tolerance * |mean| (MODEL.md 3:
/// window 30, tolerance 1 %). A too-short series is never stationary.
bool isStationary(std::span<const double> series, int window, double tolerance);

/// Column means over the last `window` rows (all rows when fewer), e.g. the partition rates
/// averaged over the evaluation window. Rows must have equal length.
std::vector<double> windowColumnMeans(std::span<const std::vector<double>> rows, int window);

}  // namespace kerf::analysis
