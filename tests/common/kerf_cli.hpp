#pragma once
// Running the real `kerf` executable from a test: stdout, stderr and the exit code.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace kerf::testing {

struct CliResult {
  int code = -1;
  std::string out, err;
};

/// A directory of this test process alone (ctest runs the tests of a file at once).
inline std::filesystem::path processDir(const std::string& tag) {
  auto dir = std::filesystem::temp_directory_path() / ("kerf_test_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `PREFIX kerf ARGS` (ARGS already shell-quoted; PREFIX e.g. an mpirun command line).
inline CliResult runKerfCli(const std::string& args, const std::string& tag, const std::string& prefix = "") {
  const auto dir = processDir(tag);
  const std::string cmd = prefix + " '" + KERF_EXE + "' " + args + " >'" + (dir / "out.txt").string() +
                          "' 2>'" + (dir / "err.txt").string() + "'";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readText(dir / "out.txt");
  r.err = readText(dir / "err.txt");
  return r;
}

}  // namespace kerf::testing
