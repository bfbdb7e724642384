#include "kerf/output/figures.hpp"

#include <stdexcept>
#include <string>

#include "kerf/output/python_scripts.hpp"  // generated from python/run_figures.py
#include "kerf/platform/python_interpreter.hpp"

namespace kerf::output {

// matplotlib rather than a C++ plotting library: it is packaged by Debian, draws
// publication-quality PNGs headless (Agg), and the script is easy to adjust by users.
// The script is src/kerf/output/python/run_figures.py, embedded at build time.
std::string_view figureScript() {
  return scripts::kRunFigures;
}

void makeFigures(const std::filesystem::path& runDir) {
  const std::string python = platform::findPython({"matplotlib", "numpy"});
  // The script goes in as `python -c SCRIPT RUN_DIR` (sys.argv = ['-c', RUN_DIR]), not as
  // a temporary file: a kill while the figures are drawn leaves nothing behind in /tmp
  //.
  const platform::ProcessResult r =
      platform::runProcess({python, "-c", std::string(scripts::kRunFigures), runDir.string()});
  if (r.exitCode != 0) {
    constexpr std::size_t kTail = 2000;  // the traceback's end says what went wrong
    const std::string tail =
        r.err.size() > kTail ? "..." + r.err.substr(r.err.size() - kTail) : r.err;
    throw std::runtime_error("making the figures of '" + runDir.string() + "' failed (" + python +
                             " exited with " + std::to_string(r.exitCode) + "):\n" + tail);
  }
}

}  // namespace kerf::output
