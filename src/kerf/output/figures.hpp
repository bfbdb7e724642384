#pragma once
// The paper-style figures of a run: PNGs drawn with matplotlib (Debian's
// python3-matplotlib, Agg backend, no display needed) from the run directory's files.
#include <array>
#include <filesystem>
#include <string_view>

namespace kerf::output {

/// The files makeFigures() writes into runDir/figures/, in the paper's figure order.
inline constexpr std::array<std::string_view, 4> kFigureFiles = {
    "fig05_cross_section.png",    // Fig. 5: ingot profile, wire, grains at start and end
    "fig06_kerf_width.png",       // Fig. 6: kerf and crack-affected width per step
    "fig07_partition_rates.png",  // Fig. 7: mean partition rates and the fitted sine
    "fig09_normal_forces.png",    // Fig. 9: grain-ingot normal forces vs time
};

/// Reads runDir's steps.csv, partitions.csv, profile.csv, grains_start.csv,
/// grains_end.csv, forces.csv and summary.json and writes kFigureFiles into
/// runDir/figures/. Runs the embedded Python script with an interpreter that has
/// matplotlib and numpy (see findPython). Throws std::runtime_error with the end of
/// Python's error output when a file is missing or malformed or Python is not found.
void makeFigures(const std::filesystem::path& runDir);

/// The embedded Python script, src/kerf/output/python/run_figures.py as it was at build time
/// (to debug a figure: save it, run `python3 it.py RUN_DIR`).
std::string_view figureScript();

}  // namespace kerf::output
