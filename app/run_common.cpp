#include "run_common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "command.hpp"
#include "kerf/io/checkpoint.hpp"
#include "kerf/io/config.hpp"
#include "kerf/io/figures.hpp"
#include "kerf/io/presets.hpp"
#include "kerf/io/run_output.hpp"

namespace kerf::app {

Config resolveConfig(const std::string& configFile, const std::string& preset,
                     const std::vector<std::string>& sets) {
  try {
    return io::resolveConfig(io::ConfigRequest{preset, configFile, sets});
  } catch (const io::ConfigError& e) {
    throw BadInput(e.what());
  }
}

namespace fs = std::filesystem;
namespace {
std::atomic<bool> gInterrupted{false};
extern "C" void onSignal(int) {
  gInterrupted.store(true);
}

std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

std::string formatDuration(double s) {
  if (!(s >= 0.0) || s > 1e7) return "?";
  const int t = static_cast<int>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02d}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02d}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

}  // namespace

int runSimulation(const RunOptions& o) {
  fs::path outDir;
  Config config;
  if (o.resume) {
    if (o.out.empty()) throw BadInput("--resume needs --out DIR: the run directory to continue");
    outDir = o.out;
    if (!fs::exists(outDir / io::kCheckpointFile))
      throw BadInput(
          fmt::format("--resume: no checkpoint {} in '{}'", io::kCheckpointFile, outDir.string()));
    // The run's own resolved config, unless the user names one again.
    config = (o.config.empty() && o.preset.empty())
                 ? resolveConfig((outDir / "config.toml").string(), "", o.sets)
                 : resolveConfig(o.config, o.preset, o.sets);
  } else {
    config = resolveConfig(o.config, o.preset, o.sets);
    outDir = o.out.empty() ? fs::path("out") / (config.name + "-" + timestamp()) : fs::path(o.out);
    if (fs::exists(outDir) && !fs::is_empty(outDir))
      throw BadInput(
          fmt::format("--out '{}' exists and is not empty; it is left untouched (use --resume to "
                      "continue that run, or choose another directory)",
                      outDir.string()));
  }

  const auto wall0 = std::chrono::steady_clock::now();
  saw::SawingProcess process(config, o.threads);
  int resumeStep = -1;
  if (o.branch && !o.resume) throw BadInput("--branch needs --resume (and --out DIR)");
  if (o.resume) resumeStep = io::loadRunCheckpoint(outDir, process, o.branch);
  io::RunOutput output(outDir, config, resumeStep);
  // A branch runs under its own config from here on: record it for --resume and report.
  if (o.branch) io::writeFileAtomic(outDir / "config.toml", io::toToml(config));
  if (!o.resume) {
    output.writeStart(process);
    output.writeCheckpoint(process);
  }

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  process.setCancelFlag(&gInterrupted);
  const bool tty = isatty(STDERR_FILENO) != 0;
  const auto& setup = process.setup();
  if (!o.quiet) {
    std::fprintf(
        stderr,
        "kerf run: %s -> %s\n  %d SiC + %d debris grains, initial volume fraction %.2f %%, "
        "dt = %.3g s, %d DEM steps per process step, up to %d process steps%s\n",
        config.name.c_str(), outDir.string().c_str(), setup.sicGrains, setup.debrisGrains,
        100.0 * setup.initialVolumeFraction, setup.timeStep, setup.demStepsPerPeriod,
        config.process.max_steps,
        o.resume ? fmt::format(" (resumed at step {})", resumeStep).c_str() : "");
  }
  double stepWallSum = 0.0;
  int stepsThisSession = 0;
  // Progress inside a process step (a paper-scale step takes minutes or more): the process
  // reports DEM steps done every kProgressEvery steps; this prints at most every few
  // seconds on a terminal (a line that the step's own line then overwrites), less often
  // into a log, with the time left in the step from the rate so far.
  constexpr int kProgressEvery = 1000;
  const double progressInterval = tty ? 3.0 : 60.0;  // [s] of wall time
  using Clock = std::chrono::steady_clock;
  Clock::time_point stepStart = Clock::now(), lastProgress = stepStart;
  if (!o.quiet) {
    process.setDemObserver(
        [&](int done, int total) {
          const Clock::time_point now = Clock::now();
          if (std::chrono::duration<double>(now - lastProgress).count() < progressInterval) return;
          lastProgress = now;
          const double elapsed = std::chrono::duration<double>(now - stepStart).count();
          const std::string line = fmt::format(
              "step {:4d}/{}  DEM {}/{} ({:.1f} %)  {:6.0f} DEM steps/s  step left ~ {}",
              process.stepsDone() + 1, config.process.max_steps, done, total, 100.0 * done / total,
              done / std::max(elapsed, 1e-9), formatDuration(elapsed * (total - done) / done));
          if (tty)
            std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
          else
            std::fprintf(stderr, "%s\n", line.c_str());
        },
        kProgressEvery);
  }
  try {
    while (!process.finished()) {
      stepStart = lastProgress = Clock::now();
      const saw::StepRecord& r = process.runStep();
      output.writeStep(process);
      output.writeCheckpoint(process);
      stepWallSum += r.wallSeconds;
      ++stepsThisSession;
      if (o.quiet) continue;
      const saw::Results so = process.results();
      const double perStep = stepWallSum / stepsThisSession;
      const double left = perStep * (config.process.max_steps - r.step);
      const double demRate = setup.demStepsPerPeriod / std::max(r.wallSeconds, 1e-9);
      const std::string line = fmt::format(
          "step {:4d}/{}  kerf {:7.2f} um  crack {:7.2f} um  rate {:8.3f} um/s  {:6.0f} DEM "
          "steps/s  "
          "grains {:5d}  left <= {}",
          r.step, config.process.max_steps, r.kerfWidth * 1e6, r.crackWidth * 1e6,
          so.sawingRate * 1e6, demRate, r.grainsInZone, formatDuration(left));
      if (tty)
        std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
      else
        std::fprintf(stderr, "%s\n", line.c_str());
    }
  } catch (const saw::Interrupted&) {
    if (tty && !o.quiet) std::fprintf(stderr, "\n");
    std::fprintf(stderr,
                 "kerf run: interrupted; the checkpoint of step %d is saved in %s. Continue with:\n"
                 "  kerf run --resume --out %s\n",
                 process.stepsDone(), outDir.string().c_str(), outDir.string().c_str());
    return kInterrupted;
  } catch (const dem::SimulationError& e) {
    if (tty && !o.quiet) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "kerf run: failed: %s\n", e.what());
    return kFailed;
  }
  if (tty && !o.quiet) std::fprintf(stderr, "\n");
  const saw::Results results = process.results();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  output.writeEnd(process, results, wall);
  try {
    if (o.figures) io::makeFigures(outDir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kerf run: warning: figures not drawn: %s\n", e.what());
  }
  if (!o.quiet) {
    std::fprintf(
        stderr,
        "kerf run: %s after %d steps (%s): sawing rate %.4g um/s (rate/wire speed %.4g), feed "
        "rate %.4g um/s, kerf width %.2f um, crack-affected width %.2f um; results in %s\n",
        results.converged ? "stationary sawing" : "not stationary", results.steps,
        results.stopDetail.c_str(), results.sawingRate * 1e6, results.ratePerWireSpeed,
        results.feedRate * 1e6, results.kerfWidth * 1e6, results.crackWidth * 1e6,
        outDir.string().c_str());
  }
  return kOk;
}

}  // namespace kerf::app
