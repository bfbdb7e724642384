#pragma once
// Running the real `kerf` executable from a test: the tests' one runner. It goes through
// kerf's own child-process helper (src/kerf/platform/child_process.hpp), so tests and kerf start
// processes the same way.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "kerf/platform/child_process.hpp"

namespace kerf::testing {

struct CliResult {
  int code = -1;
  std::string out, err;
  /// stdout then stderr, for messages that may be on either.
  std::string output() const { return out + err; }
};

/// A directory of this test process alone (ctest runs the tests of a file at once).
inline std::filesystem::path processDir(const std::string& tag) {
  auto dir = std::filesystem::temp_directory_path() /
             ("kerf_test_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

/// Runs `PREFIX kerf ARGS` through /bin/sh (ARGS already shell-quoted; PREFIX e.g. an
/// mpirun command line) and waits for it.
inline CliResult runKerfCli(const std::string& args, const std::string& prefix = "") {
  const platform::ProcessResult r =
      platform::runProcess({"/bin/sh", "-c", prefix + " '" + KERF_EXE + "' " + args});
  return {r.exitCode, r.out, r.err};
}

/// Starts `kerf ARGS` (one argument each, no shell) without waiting, its output discarded
/// unless `log` is given; platform::waitProcess(pid) collects its exit code.
inline pid_t startKerf(const std::vector<std::string>& args,
                       const std::filesystem::path& log = "/dev/null") {
  std::vector<std::string> argv{KERF_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  platform::ChildOutput out;
  out.log = log;
  return platform::startProcess(argv, out);
}

}  // namespace kerf::testing
