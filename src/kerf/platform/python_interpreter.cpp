#include "kerf/platform/python_interpreter.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>

namespace kerf::platform {

std::string findPython(const std::vector<std::string>& modules) {
  static std::mutex mutex;
  static std::map<std::vector<std::string>, std::string> cache;
  std::lock_guard lock(mutex);
  if (auto it = cache.find(modules); it != cache.end()) return it->second;

  std::vector<std::string> candidates;
  if (const char* env = std::getenv("KERF_PYTHON"); env && *env) candidates.emplace_back(env);
  candidates.emplace_back("/usr/bin/python3");
  candidates.emplace_back("python3");
  std::string imports = "import sys";
  for (const auto& m : modules) imports += "; import " + m;
  std::string tried;
  for (const auto& py : candidates) {
    if (py.find('/') != std::string::npos && !std::filesystem::exists(py)) continue;
    const ProcessResult r = runProcess({py, "-c", imports});
    if (r.exitCode == 0) {
      cache[modules] = py;
      return py;
    }
    std::string why = r.err;
    if (const auto pos = why.rfind('\n', why.size() > 1 ? why.size() - 2 : 0);
        pos != std::string::npos) {
      why = why.substr(pos + 1);  // the last line: the ImportError
    }
    while (!why.empty() && why.back() == '\n') why.pop_back();
    tried += "\n  " + py + ": " + (why.empty() ? "exit " + std::to_string(r.exitCode) : why);
  }
  throw std::runtime_error("no Python 3 interpreter imports [" +
                           fmt::format("{}", fmt::join(modules, ", ")) + "]; tried:" + tried +
                           "\n(install the Debian packages, e.g. python3-matplotlib python3-vtk9,"
                           " or set KERF_PYTHON to an interpreter that has them)");
}

}  // namespace kerf::platform
