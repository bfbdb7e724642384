// `kerf report DIR`: recompute the post-processing and the figures from a run's files.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "kerf/output/figures.hpp"
#include "kerf/output/run_files.hpp"
#include "run_common.hpp"

namespace kerf::app {
namespace {
int reportCommand(const std::string& dir) {
  if (!std::filesystem::is_directory(dir))
    throw BadInput("report: '" + dir + "' is not a run directory");
  // Locked before anything in it is read: not while a run writes into it (nor two reports).
  const auto lock = lockRunDirectory(dir, "report");
  if (!std::filesystem::exists(std::filesystem::path(dir) / "steps.csv"))
    throw BadInput("report: '" + dir + "' has no steps.csv (not a kerf run directory)");
  // Only a finished run: a report of a run cut short would be taken for its result.
  if (output::finishedSteps(dir) < 0)
    throw BadInput(fmt::format(
        "report: '{}' holds no finished run (no {}: its end phase has not run); finish it with "
        "`kerf run --resume --out {}`; nothing was written",
        dir, output::kFinishedFile, dir));
  const output::ReportedRun r = output::reportRun(dir);
  platform::writeFileAtomic(std::filesystem::path(dir) / "summary.json", r.summary.dump(2) + "\n");
  output::makeFigures(dir);
  std::printf(
      "%s: sawing rate %.6g um/s, rate/wire speed %.6g, kerf width %.4f um, crack-affected width "
      "%.4f um, "
      "%s after %d steps\n",
      dir.c_str(), r.results.sawingRate * 1e6, r.results.ratePerWireSpeed,
      r.results.kerfWidth * 1e6, r.results.crackWidth * 1e6,
      r.results.converged ? "stationary" : "not stationary", r.results.steps);
  return kOk;
}

void setupReport(CLI::App& root, int* code) {
  auto dir = std::make_shared<std::string>();
  CLI::App* sub =
      root.add_subcommand("report", "Recompute summary.json and the figures of a run directory");
  sub->add_option("dir", *dir, "the run's output directory")->required();
  sub->callback([dir, code] { *code = reportCommand(*dir); });
}
}  // namespace
KERF_REGISTER_COMMAND(25, setupReport);
}  // namespace kerf::app
