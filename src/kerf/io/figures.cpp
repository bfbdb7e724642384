#include "kerf/io/figures.hpp"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <stdexcept>
#include <string>

#include "kerf/io/python.hpp"
#include "kerf/io/python_scripts.hpp"  // generated from src/kerf/io/python/*.py

namespace kerf::io {

// matplotlib rather than a C++ plotting library: it is packaged by Debian, draws
// publication-quality PNGs headless (Agg), and the script is easy to adjust by users.
// The script is src/kerf/io/python/run_figures.py, embedded at build time.
std::string_view figureScript() {
  return scripts::kRunFigures;
}

void makeFigures(const std::filesystem::path& runDir) {
  const std::string python = findPython({"matplotlib", "numpy"});
  static std::atomic<int> counter{0};
  const std::filesystem::path script =
      std::filesystem::temp_directory_path() /
      ("kerf-figures-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".py");
  {
    std::ofstream out(script, std::ios::binary);
    out << scripts::kRunFigures;
    if (!out) throw std::runtime_error("cannot write the figure script '" + script.string() + "'");
  }
  const ProcessResult r = runProcess({python, script.string(), runDir.string()});
  std::error_code ec;
  std::filesystem::remove(script, ec);
  if (r.exitCode != 0) {
    constexpr std::size_t kTail = 2000;  // the traceback's end says what went wrong
    const std::string tail =
        r.err.size() > kTail ? "..." + r.err.substr(r.err.size() - kTail) : r.err;
    throw std::runtime_error("making the figures of '" + runDir.string() + "' failed (" + python +
                             " exited with " + std::to_string(r.exitCode) + "):\n" + tail);
  }
}

}  // namespace kerf::io
