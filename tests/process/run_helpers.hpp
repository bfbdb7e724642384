#pragma once
// Helpers for the end-to-end tests: run the real `kerf` executable (common/kerf_cli.hpp).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/kerf_cli.hpp"
#include "kerf/platform/files.hpp"

namespace kerf::testing {

/// One command's exit code and its stdout then stderr (the tests search its messages).
struct CommandResult {
  int exitCode;
  std::string output;
};

/// Runs a shell command line through the tests' one runner (platform::runProcess, as runKerfCli).
inline CommandResult runShell(const std::string& cmd) {
  const platform::ProcessResult r = platform::runProcess({"/bin/sh", "-c", cmd});
  return {r.exitCode, r.out + r.err};
}

/// `kerf ARGS` (ARGS already shell-quoted).
inline CommandResult runKerf(const std::string& args) {
  return runShell(std::string("'") + KERF_EXE + "' " + args);
}

/// A file's bytes, or "" when it does not exist (a test then fails on the contents).
inline std::string slurp(const std::filesystem::path& f) {
  std::error_code ec;
  return std::filesystem::exists(f, ec) ? platform::readFile(f) : std::string();
}

inline std::filesystem::path freshDir(const std::string& name) {
  const auto dir = std::filesystem::path(KERF_BINARY_DIR) / "test-runs" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir.parent_path());
  return dir;
}

/// Figures by a stand-in Python (KERF_PYTHON on the command lines of these tests only: the
/// other tests of this binary draw real ones): it passes kerf's import check and draws
/// nothing, so each run costs its simulation only (matplotlib takes seconds a run).
inline const std::string& noFigures() {
  static const std::string env = [] {
    const std::filesystem::path dir = freshDir("cli-python-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "python") << "#!/bin/sh\nexit 0\n";
    std::filesystem::permissions(dir / "python", std::filesystem::perms::owner_all);
    return "KERF_PYTHON='" + (dir / "python").string() + "' ";
  }();
  return env;
}

/// A short run of the tiny preset (a few seconds): its deviations are listed in the preset.
inline const char* kShortRun =
    "--preset tiny --set process.max_steps=4 --set process.window_steps=3 --set "
    "process.period_us=0.5 "
    "--set output.vtk_every=2 --quiet";

}  // namespace kerf::testing
