#pragma once
// Helpers for the end-to-end tests: run the real `kerf` executable (common/kerf_cli.hpp).
#include <filesystem>
#include <string>

#include "common/kerf_cli.hpp"

namespace kerf::testing {

inline std::filesystem::path freshDir(const std::string& name) {
  const auto dir = std::filesystem::path(KERF_BINARY_DIR) / "test-runs" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir.parent_path());
  return dir;
}

/// A short run of the tiny preset (a few seconds): its deviations are listed in the preset.
inline const char* kShortRun =
    "--preset tiny --set process.max_steps=4 --set process.window_steps=3 --set process.period_us=0.5 "
    "--set output.vtk_every=2 --quiet";

}  // namespace kerf::testing
