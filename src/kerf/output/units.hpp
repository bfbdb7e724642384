#pragma once
// SI -> the units of a run's output columns and summary fields (`kerf_width_um`, ...):
// the writers (run_files.cpp) multiply by them, the reader (run_report.cpp) divides.

namespace kerf::output::units {

inline constexpr double kToUm = 1e6;    // m -> um
inline constexpr double kToMN = 1e3;    // N -> mN
inline constexpr double kToUm3 = 1e18;  // m^3 -> um^3

}  // namespace kerf::output::units
