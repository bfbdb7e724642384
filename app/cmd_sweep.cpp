// `kerf sweep STUDY.toml`: a parameter study. The command line; the work is in
// src/kerf/study/: ranks (which cases this process runs, the barrier), the case runner
// (each case one `kerf run` child process) and the aggregation (sweep.csv, sweep_mean.csv,
// the figures), which rank 0 does once every rank is done.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cli_checks.hpp"
#include "command.hpp"
#include "kerf/config/config_toml.hpp"
#include "kerf/config/study_file.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/output/table.hpp"
#include "kerf/platform/output_dir.hpp"
#include "kerf/platform/team_size.hpp"
#include "kerf/study/aggregate.hpp"
#include "kerf/study/case_runner.hpp"
#include "kerf/study/ranks.hpp"
#include "run_common.hpp"

namespace kerf::app {
namespace fs = std::filesystem;
namespace {

struct SweepOptions {
  std::string study;
  std::string out;  // "" -> out/<study name>
  bool outGiven = false;
  int jobs = 1;
  int caseIndex = -1;  // --case K
  int threads = 0;     // 0: the usable cores / (jobs x ranks on this node)
  bool quiet = false;
  bool aggregateOnly = false;
  std::vector<std::string> reuse;  // --reuse DIR: other sweeps' finished runs
};

// The study, its cases and the directory, checked before anything runs (exit 2).
struct Prepared {
  config::Study study;
  std::vector<study::SweepCase> cases;
  fs::path dir;
};

// The sweep directory's own lock (DIR/kerf.lock), held while this process reads or writes
// the sweep's files (study.toml, sweep.csv, sweep_mean.csv, figures/): other sweeps on the
// same directory (ranks, batch-array tasks, a resubmitted job) wait for it; each case is
// taken by its own lock (study::runCases).
std::unique_ptr<output::RunDirectoryLock> sweepLock(const fs::path& dir) {
  try {
    return output::openRunDirectory(dir, true);
  } catch (const std::runtime_error& e) {
    throw BadInput(fmt::format("--out '{}': {}", dir.string(), e.what()));
  }
}

Prepared prepare(const SweepOptions& o) {
  Prepared p;
  try {
    p.study = config::loadStudy(o.study);
    p.cases = study::expandTolerant(p.study);
  } catch (const config::ConfigError& e) {
    throw BadInput(e.what());
  }
  if (o.caseIndex >= static_cast<int>(p.cases.size()))
    throw BadInput(fmt::format("--case {}: the study has {} cases (0 to {})", o.caseIndex,
                               p.cases.size(), p.cases.size() - 1));
  if (o.jobs < 1) throw BadInput(fmt::format("--jobs {}: must be at least 1", o.jobs));
  if (o.outGiven && o.out.empty())
    throw BadInput("--out '': the directory name is empty; nothing was written");
  for (const auto& r : o.reuse) {
    std::error_code ec;
    if (!fs::is_directory(fs::path(r) / "cases", ec))
      throw BadInput(fmt::format(
          "--reuse '{}': not a sweep directory (it has no cases/ folder of finished runs)", r));
  }
  p.dir = o.out.empty() ? fs::path("out") / p.study.name : fs::path(o.out);
  // Checked before anything is written, as `kerf run` checks its --out.
  for (const fs::path& d : {p.dir, p.dir / "cases"}) {
    std::error_code ec;
    if (fs::is_directory(d, ec)) continue;
    if (const std::string problem = platform::outputDirectoryProblem(d); !problem.empty())
      throw BadInput(fmt::format("--out '{}': {}; nothing was written", d.string(), problem));
  }
  std::error_code ec;
  fs::create_directories(p.dir / "cases", ec);
  if (ec)
    throw BadInput(
        fmt::format("--out '{}': cannot create the directory: {}", p.dir.string(), ec.message()));
  const auto lock = sweepLock(p.dir);
  if (std::string why = study::foreignResults(p.cases, p.dir); !why.empty()) throw BadInput(why);
  return p;
}

// This rank's cases: case i runs on rank i % size (only case K with --case K).
int runMine(const SweepOptions& o, const Prepared& p, const study::Ranks& ranks) {
  std::vector<const study::SweepCase*> mine;
  for (const auto& c : p.cases)
    if ((o.caseIndex < 0 || c.study.index == o.caseIndex) &&
        c.study.index % ranks.size == ranks.rank)
      mine.push_back(&c);
  // The cores this sweep may use: OpenMP's default team (OMP_NUM_THREADS where set, else the
  // CPUs of this process's affinity mask: what a batch scheduler's cpuset, `taskset` or
  // mpirun's binding leaves it). Not std::thread::hardware_concurrency(): that counts every
  // core of the node, and a sweep given 4 cores of a 64-core node would start 64 threads per
  // case, each DEM step then waiting at its barriers for threads that have no core.
  const int cores = platform::teamSize();
  study::CaseRunOptions ro;
  ro.exe = fs::read_symlink("/proc/self/exe");
  ro.jobs = o.jobs;
  ro.threads =
      o.threads > 0 ? o.threads : std::max(1, cores / (o.jobs * std::max(1, ranks.localSize)));
  // Given --threads, each case keeps it; else each follows the cores other programs leave.
  ro.fixedThreads = o.threads > 0;
  ro.quiet = o.quiet;
  ro.reuse.assign(o.reuse.begin(), o.reuse.end());
  // No live line under mpirun: the ranks share one terminal (which mpirun makes look like a
  // TTY).
  ro.live = ranks.size == 1;
  if (!o.quiet && ranks.size > 1)
    std::printf("rank %d of %d: %zu of %zu cases\n", ranks.rank, ranks.size, mine.size(),
                p.cases.size());
  const study::CaseRunResult r = study::runCases(mine, p.dir, ro);
  if (r.interrupted) return kInterrupted;
  return r.failed > 0 ? kFailed : kOk;
}

// Rank 0, once every rank is done: sweep.csv, sweep_mean.csv, the figures; what is missing.
int finishSweep(const SweepOptions& o, const Prepared& p) {
  const auto lock = sweepLock(p.dir);
  int code = kOk;
  const int done = study::aggregate(p.study, p.cases, p.dir);
  std::vector<int> missing;
  for (const auto& c : p.cases)
    if (!study::caseDone(p.dir, c)) missing.push_back(c.study.index);
  // With --case only the whole study's last case draws the figures.
  if (done > 0 && (o.caseIndex < 0 || missing.empty())) {
    try {
      study::makeSweepFigures(p.study, p.dir);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "kerf sweep: %s\n", e.what());
      code = kFailed;
    }
  }
  if (!o.quiet)
    std::printf("%d of %zu cases done; %s, %s%s\n", done, p.cases.size(),
                (p.dir / "sweep.csv").string().c_str(), (p.dir / "sweep_mean.csv").string().c_str(),
                done > 0 ? ", figures/" : "");
  if (!missing.empty() && o.caseIndex < 0) {
    std::fprintf(stderr, "kerf sweep: %zu of %zu cases not done:", missing.size(), p.cases.size());
    for (int k : missing) std::fprintf(stderr, " %d", k);
    std::fprintf(stderr, " (see cases/<id>/run.log)\n");
    code = kFailed;
  }
  return code;
}

int runRanks(const SweepOptions& o, const Prepared& p, const study::Ranks& ranks) {
  // The study as run, for the record (and to re-aggregate without the original file).
  if (ranks.rank == 0) {
    const auto lock = sweepLock(p.dir);
    platform::writeFileAtomic(p.dir / "study.toml",
                              platform::readFile(o.study, config::kMaxConfigBytes));
  }
  int code = kOk;
  if (!o.aggregateOnly) {
    code = runMine(o, p, ranks);
    if (code == kInterrupted) return code;
  }
  study::barrier(ranks);
  if (ranks.rank != 0) return code;
  const int end = finishSweep(o, p);
  return code != kOk ? code : end;
}

int runSweep(const SweepOptions& o, int* argc, char*** argv) {
  const Prepared p = prepare(o);
  study::Ranks ranks;
  try {
    ranks = study::detectRanks(argc, argv);
  } catch (const config::ConfigError& e) {
    throw BadInput(e.what());
  }
  int code = kOk;
  try {
    code = runRanks(o, p, ranks);
  } catch (...) {
    study::finalize(ranks);
    throw;
  }
  study::finalize(ranks);
  return code;
}

void setupSweep(CLI::App& root, int* code) {
  auto opts = std::make_shared<SweepOptions>();
  CLI::App* sub = root.add_subcommand(
      "sweep",
      "Run a parameter study (a study file: base, [vary], [[case]], seeds, [plot]); resumable");
  sub->add_option("study", opts->study, "study TOML file")->required()->check(CLI::ExistingFile);
  CLI::Option* out = sub->add_option(
      "--out", opts->out, "sweep directory (default out/<study name>); re-running it resumes");
  sub->add_option("--jobs", opts->jobs, "cases run at once on this machine (default 1)")
      ->check(integerIn(1, kMaxThreads));
  sub->add_option("--case", opts->caseIndex,
                  "run only case K (0-based; for batch-array schedulers)")
      ->check(integerIn(0, std::numeric_limits<int>::max()));
  sub->add_option("--threads", opts->threads,
                  "OpenMP threads per case, fixed (default: usable cores / jobs, fewer while "
                  "other programs keep cores busy)")
      ->check(integerIn(0, kMaxThreads));
  sub->add_option("--reuse", opts->reuse,
                  "another sweep's directory: a case with the same keys (all but name and "
                  "deviations) finished "
                  "there is copied instead of run (repeatable; the runs must come from this kerf "
                  "version, as a run's bytes depend on the build)")
      ->type_name("DIR")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::ExistingDirectory);
  sub->add_flag("--aggregate", opts->aggregateOnly,
                "only rewrite sweep.csv, sweep_mean.csv and figures");
  sub->add_flag("--quiet", opts->quiet, "no progress output (failures are still reported)");
  sub->callback([opts, code, out] {
    opts->outGiven = out->count() > 0;
    *code = runSweep(*opts, nullptr, nullptr);
  });
}

}  // namespace
KERF_REGISTER_COMMAND(40, setupSweep);
}  // namespace kerf::app
