// `kerf sweep STUDY.toml`: a parameter study (issue 6). Every case (parameter point x seed)
// is one ordinary `kerf run` in DIR/cases/<id>/, run as a child process of this one, so a
// case's run is byte-for-byte what `kerf run` gives and a crash of one case cannot take the
// others down. Cases are spread over --jobs slots on one machine and over the ranks under
// mpirun (case i on rank i % size); afterwards rank 0 writes sweep.csv, sweep_mean.csv and
// the figures.
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "cli_checks.hpp"
#include "command.hpp"
#include "kerf/io/config.hpp"
#include "kerf/io/python.hpp"
#include "kerf/io/run_output.hpp"
#include "kerf/io/study.hpp"
#include "kerf/io/table.hpp"

#ifdef KERF_HAVE_MPI
#include <mpi.h>
#endif

namespace kerf::app {
namespace fs = std::filesystem;
namespace {

struct SweepOptions {
  std::string study;
  std::string out;  // "" -> out/<study name>
  int jobs = 1;
  int caseIndex = -1;  // --case K
  int threads = 0;     // 0: cores / (jobs x ranks on this node)
  bool quiet = false;
  bool aggregateOnly = false;
};

/// One case of the study; `error` is set when the case cannot even be built (an invalid
/// value in its [[case]]): it is then reported as failed without being run.
struct SweepCase {
  io::StudyCase study;
  std::string error;
};

// The results in sweep.csv, in this order: summaryFields() plus `converged` (a flag, 0/1).
std::vector<std::string> resultFields() {
  std::vector<std::string> f = io::summaryFields();
  auto at = std::find(f.begin(), f.end(), "steps");
  f.insert(at, "converged");
  return f;
}

/// Every case of the study; a case whose config is invalid comes back with `error` set
/// (io::expandAll), so it costs only its own runs and is reported as failed.
std::vector<SweepCase> expandTolerant(const io::Study& study) {
  std::vector<SweepCase> out;
  for (auto& c : io::expandAll(study)) {
    std::string error = c.error;
    out.push_back({std::move(c), std::move(error)});
  }
  return out;
}

// ---- ranks ----------------------------------------------------------------------------

struct Ranks {
  int rank = 0, size = 1, localSize = 1;
  bool mpi = false;  // MPI_Init was called
};

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return (end && *end == '\0') ? static_cast<int>(x) : fallback;
}

/// Under mpirun (OpenMPI's OMPI_COMM_WORLD_*, or a PMI launcher's PMI_*), this process is
/// one rank of several. With MPI compiled in, MPI says which; otherwise the launcher's env.
Ranks detectRanks(int* argc, char*** argv) {
  Ranks r;
  const int envSize = envInt("OMPI_COMM_WORLD_SIZE", envInt("PMI_SIZE", envInt("PMIX_SIZE", 1)));
  if (envSize <= 1) return r;
  r.localSize = envInt("OMPI_COMM_WORLD_LOCAL_SIZE", envInt("MPI_LOCALNRANKS", 1));
#ifdef KERF_HAVE_MPI
  MPI_Init(argc, argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &r.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &r.size);
  r.mpi = true;
#else
  (void)argc;
  (void)argv;
  r.size = envSize;
  r.rank = envInt("OMPI_COMM_WORLD_RANK", envInt("PMI_RANK", envInt("PMIX_RANK", 0)));
#endif
  return r;
}

/// Waits until every rank has run its cases. Without MPI, through marker files in DIR.
void barrier(const Ranks& r, const fs::path& dir) {
  if (r.size <= 1) return;
#ifdef KERF_HAVE_MPI
  if (r.mpi) {
    MPI_Barrier(MPI_COMM_WORLD);
    return;
  }
#endif
  std::ofstream(dir / fmt::format(".rank{}.done", r.rank)) << "done\n";
  if (r.rank != 0) return;  // only rank 0 aggregates, so only it waits
  for (int k = 0; k < r.size;) {
    if (fs::exists(dir / fmt::format(".rank{}.done", k))) {
      ++k;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  for (int k = 0; k < r.size; ++k) fs::remove(dir / fmt::format(".rank{}.done", k));
}

void finalize(const Ranks& r) {
#ifdef KERF_HAVE_MPI
  if (r.mpi) MPI_Finalize();
#else
  (void)r;
#endif
}

// ---- running cases --------------------------------------------------------------------

// The run directory's checkpoint (kerf run writes it; its presence means "resume").
constexpr const char* kCheckpoint = io::kCheckpointFile;

std::atomic<int> gSignal{0};
void onSignal(int sig) {  // C++ linkage: run_common.cpp has its own extern "C" one
  gSignal = sig;
}

fs::path caseDir(const fs::path& dir, const io::StudyCase& c) {
  return dir / "cases" / c.id;
}

std::string lastLines(const std::string& text, int n) {
  std::size_t pos = text.size();
  while (pos > 0 && text[pos - 1] == '\n') --pos;
  const std::size_t end = pos;
  for (int k = 0; k < n && pos > 0; ++k) {
    pos = text.rfind('\n', pos - 1);
    if (pos == std::string::npos) {
      pos = 0;
      break;
    }
  }
  if (pos > 0) ++pos;
  return text.substr(pos, end - pos);
}

std::string readOrEmpty(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Running {
  pid_t pid = -1;
  const SweepCase* c = nullptr;
  std::chrono::steady_clock::time_point start;
};

/// fork + exec of this executable: `kerf run CONFIG --out DIR ...` (or `--resume`), its
/// stdout and stderr going to LOG.
pid_t launch(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>("kerf"));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execv("/proc/self/exe", argv.data());
    std::fprintf(stderr, "kerf sweep: cannot exec /proc/self/exe\n");
    ::_exit(127);
  }
  return pid;
}

struct Summary {
  bool ok = false;
  std::map<std::string, double> values;
};

Summary readSummary(const fs::path& runDir) {
  Summary s;
  const fs::path file = runDir / "summary.json";
  if (!fs::exists(file)) return s;
  try {
    const auto j = nlohmann::json::parse(io::readFile(file));
    for (const auto& f : resultFields()) {
      double v = std::nan("");
      if (j.contains(f)) {
        const auto& x = j.at(f);
        if (x.is_boolean()) v = x.get<bool>() ? 1.0 : 0.0;
        if (x.is_number()) v = x.get<double>();
      }
      s.values[f] = v;
    }
    // A run's summary: an object with its step count (JSON that parses is not enough).
    s.ok = j.is_object() && j.contains("steps") && j.at("steps").is_number();
  } catch (const std::exception&) {
    s.ok = false;
  }
  return s;
}

/// A case is done when its summary.json reads back: one that is cut or unreadable is run
/// again (resumed from its checkpoint, which redoes only the end phase), never counted
/// done and then left out of sweep.csv.
bool caseDone(const fs::path& dir, const SweepCase& c) {
  return c.error.empty() && readSummary(caseDir(dir, c.study)).ok;
}

class Progress {
 public:
  Progress(int total, bool quiet, bool live)
      : total_(total), quiet_(quiet), tty_(live && !quiet && ::isatty(1)) {}
  void line(const std::string& text) {
    if (quiet_) return;
    clearLive();
    std::fputs((text + "\n").c_str(), stdout);
    std::fflush(stdout);
  }
  void finished(const SweepCase& c, const Summary& s, double seconds) {
    ++done_;
    line(
        fmt::format("case {}/{} {} done: rate {:.4g} um/s, rate/speed {:.4g}, kerf {:.4g} um, "
                    "crack {:.4g} um ({:.0f} s)",
                    done_, total_, c.study.id, s.values.at("sawing_rate_um_s"),
                    s.values.at("rate_per_wire_speed"), s.values.at("kerf_width_um"),
                    s.values.at("crack_width_um"), seconds));
  }
  void failed(const SweepCase& c, int code, const std::string& tail) {
    ++done_;
    ++failed_;
    // Failures are shown even with --quiet: they decide the exit code.
    clearLive();
    std::fputs(fmt::format("case {}/{} {} FAILED (exit {}); log: {}\n{}\n", done_, total_,
                           c.study.id, code, "cases/" + c.study.id + "/run.log", tail)
                   .c_str(),
               stderr);
    std::fflush(stderr);
  }
  void live(int running, std::chrono::steady_clock::time_point t0) {
    if (!tty_) return;
    const auto s =
        std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() - t0)
            .count();
    std::fputs(fmt::format("\r\033[K  {}/{} cases done, {} running, {} failed, {}:{:02} elapsed",
                           done_, total_, running, failed_, s / 60, s % 60)
                   .c_str(),
               stdout);
    std::fflush(stdout);
    liveShown_ = true;
  }
  int failures() const { return failed_; }

 private:
  void clearLive() {
    if (liveShown_) std::fputs("\r\033[K", stdout);
    liveShown_ = false;
  }
  int total_, done_ = 0, failed_ = 0;
  bool quiet_, tty_, liveShown_ = false;
};

/// Runs `mine` with at most `jobs` children at a time. Returns 130 when interrupted, else
/// the number of failed cases.
int runCases(const std::vector<const SweepCase*>& mine, const fs::path& dir, int jobs, int threads,
             bool quiet, bool live) {
  // Finished cases (summary.json) are skipped: a re-run only does what is missing.
  std::vector<const SweepCase*> todo;
  int skipped = 0;
  for (const auto* c : mine) {
    if (caseDone(dir, *c)) {
      ++skipped;
    } else {
      todo.push_back(c);
    }
  }
  Progress progress(static_cast<int>(todo.size()), quiet, live);
  if (skipped > 0)
    progress.line(fmt::format("{} of {} cases already done (skipped)", skipped, mine.size()));
  if (todo.empty()) return 0;
  progress.line(fmt::format("running {} cases, {} at a time, {} thread{} each", todo.size(), jobs,
                            threads, threads == 1 ? "" : "s"));

  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  struct sigaction oldInt {
  }, oldTerm{};
  sigaction(SIGINT, &sa, &oldInt);
  sigaction(SIGTERM, &sa, &oldTerm);

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Running> running;
  std::size_t next = 0;
  bool forwarded = false;
  fs::create_directories(dir / "cases");
  // After Ctrl-C / SIGTERM nothing new starts: wait for the running cases, then stop.
  while ((gSignal == 0 && next < todo.size()) || !running.empty()) {
    // Launch while there are free slots (not after Ctrl-C / SIGTERM).
    while (gSignal == 0 && next < todo.size() && static_cast<int>(running.size()) < jobs) {
      const SweepCase& c = *todo[next++];
      const fs::path cdir = caseDir(dir, c.study);
      const fs::path log = dir / "cases" / (c.study.id + ".log");
      fs::remove(log);
      if (!c.error.empty()) {
        fs::create_directories(cdir);
        const std::string msg = "kerf sweep: this case cannot be built: " + c.error + "\n";
        std::ofstream(cdir / "run.log", std::ios::app) << msg;
        progress.failed(c, kBadInput, lastLines(msg, 5));
        continue;
      }
      std::vector<std::string> args;
      if (fs::exists(cdir / kCheckpoint)) {
        args = {"run", "--resume", "--out", cdir.string()};  // an interrupted case: continue it
      } else {
        // A case that never reached its first checkpoint starts again from nothing.
        fs::remove_all(cdir);
        const fs::path toml = dir / "cases" / (c.study.id + ".toml");
        io::writeFileAtomic(toml, io::toToml(c.study.config));
        args = {"run", toml.string(), "--out", cdir.string()};
      }
      args.insert(args.end(), {"--threads", std::to_string(threads), "--quiet"});
      running.push_back({launch(args, log), &c, std::chrono::steady_clock::now()});
    }
    // Forwarded, SIGINT too: Ctrl-C in a terminal reaches the children by itself, but a
    // `kill -INT` of the sweep alone does not (a second SIGINT does a child no harm).
    if (gSignal != 0 && !forwarded) {
      for (const auto& r : running) ::kill(r.pid, gSignal);
      forwarded = true;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      progress.live(static_cast<int>(running.size()), t0);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    auto it = std::find_if(running.begin(), running.end(),
                           [pid](const Running& r) { return r.pid == pid; });
    if (it == running.end()) continue;
    const SweepCase& c = *it->c;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - it->start).count();
    running.erase(it);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    // The child's output goes into the case directory (it must be empty when a run starts).
    const fs::path cdir = caseDir(dir, c.study);
    const fs::path log = dir / "cases" / (c.study.id + ".log");
    fs::create_directories(cdir);
    const std::string text = readOrEmpty(log);
    std::ofstream(cdir / "run.log", std::ios::app | std::ios::binary) << text;
    fs::remove(log);
    const fs::path toml = dir / "cases" / (c.study.id + ".toml");
    if (fs::exists(toml)) fs::rename(toml, cdir / "case.toml");
    if (code == 0) {
      progress.finished(c, readSummary(cdir), seconds);
    } else if (code == kInterrupted) {
      progress.line(fmt::format("case {} interrupted; its checkpoint is kept, a re-run resumes it",
                                c.study.id));
    } else {
      progress.failed(c, code, lastLines(text, 5));
    }
  }
  sigaction(SIGINT, &oldInt, nullptr);
  sigaction(SIGTERM, &oldTerm, nullptr);
  if (gSignal != 0) return kInterrupted;
  return progress.failures();
}

// ---- aggregation ----------------------------------------------------------------------

void appendCell(std::string& line, const io::CsvValue& v) {
  if (!line.empty() && line.back() != '\n') line += ',';
  v.appendTo(line);
}

// Text of a varied key's value: a number as it is written (so it reads back as one).
std::string pointId(const std::string& caseId) {
  const auto at = caseId.rfind("-s");
  return at == std::string::npos ? caseId : caseId.substr(0, at);
}

constexpr std::string_view kPlotScript =
    R"PY("""kerf sweep figures (paper Figs. 3, 4, 8, 11-13, 15, 16, 18, 19).

Usage: python3 kerf_sweep_figures.py SWEEP_DIR X CURVES RESULTS  -> SWEEP_DIR/figures/*.png
X, CURVES: study keys (CURVES may be ""); RESULTS: comma-separated summary fields.
Written by kerf (app/cmd_sweep.cpp); needs matplotlib (Agg backend).
"""
import csv
import math
import os
import sys

if len(sys.argv) != 5:
    raise SystemExit("usage: kerf_sweep_figures.py SWEEP_DIR X CURVES RESULTS")
root, xkey, ckey, results = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split(",")
path = os.path.join(root, "sweep_mean.csv")
if not os.path.isfile(path):
    raise SystemExit(f"{path}: missing")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 150
LABELS = {
    "wire.pressure_MPa": "lapping pressure [MPa]",
    "wire.speed_m_s": "wire speed [m/s]",
    "grains.count": "grain count",
    "grains.grit": "grit",
    "grains.shape": "grain shape",
    "grains.debris_volume_fraction": "debris volume fraction",
    "sawing_rate_um_s": "sawing rate [um/s]",
    "rate_per_wire_speed": "sawing rate / wire speed",
    "kerf_width_um": "kerf width [um]",
    "crack_width_um": "crack-affected width [um]",
    "front_mean_rate_um_s": "mean removal rate of the front partitions [um/s]",
    "mean_kerf_width_um": "kerf width, mean over the evaluated steps [um]",
    "window_events": "removal events in the evaluated steps",
    "max_event_force_mN": "largest event force in the evaluated steps [mN]",
    "wire_gap_um": "gap between wire and ingot at the end [um]",
    "window_wire_contact_steps": "evaluated steps ending with the wire on the ingot",
    "window_removal_rate_um3_s": "removed volume per time, evaluated steps [um^3/s]",
    "run_removal_rate_um3_s": "removed volume per time, whole run [um^3/s]",
    "feed_rate_um_s": "time-consistent feed rate [um/s]",
    "time_weighted_sawing_rate_um_s": "time-weighted sawing rate [um/s]",
    "window_wire_load_share": "share of the load on the wire-ingot contact",
    "window_wire_removal_share": "share of the removal by the wire-ingot contact (Preston)",
    "window_wire_bearing_steps": "evaluated steps with the wire resting on the ingot",
    "steps": "process steps",
    "grains_lost": "grains lost",
    "wall_time_s": "wall time [s]",
}

with open(path, newline="") as f:
    rows = list(csv.DictReader(f))


def num(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def ordered(values):
    """Distinct values, numerically sorted when they are numbers, else in file order."""
    seen = []
    for v in values:
        if v not in seen:
            seen.append(v)
    if all(not math.isnan(num(v)) for v in seen):
        seen.sort(key=num)
    return seen


xs = ordered([r.get(xkey, "") for r in rows]) if xkey else [""]
numeric_x = xkey and all(not math.isnan(num(v)) for v in xs)


def xpos(v):
    return num(v) if numeric_x else xs.index(v)


curves = ordered([r[ckey] for r in rows]) if ckey else [None]
colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]


def series(curve, result):
    pts = [r for r in rows if curve is None or r[ckey] == curve]
    pts.sort(key=lambda r: xpos(r.get(xkey, "")) if xkey else 0)
    x = [xpos(r.get(xkey, "")) if xkey else 0 for r in pts]
    y = [num(r[result + "_mean"]) for r in pts]
    e = [num(r[result + "_std"]) for r in pts]
    e = [0.0 if math.isnan(v) else v for v in e]  # one seed: no spread to show
    return x, y, e


def curve_label(curve):
    return f"{LABELS.get(ckey, ckey)} = {curve}" if curve is not None else None


def finish(ax, fig, name, xaxis_is_key):
    if not numeric_x and xkey:
        (ax.set_yticks if not xaxis_is_key else ax.set_xticks)(range(len(xs)))
        (ax.set_yticklabels if not xaxis_is_key else ax.set_xticklabels)(xs)
    ax.grid(alpha=0.3)
    if ckey:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(root, "figures", name), dpi=DPI)
    plt.close(fig)


os.makedirs(os.path.join(root, "figures"), exist_ok=True)
# Figs. 3, 8, 12, 15, 18: removal rate / wire speed on x, lapping pressure on y.
if "rate_per_wire_speed" in results:
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, c in enumerate(curves):
        x, y, e = series(c, "rate_per_wire_speed")
        ax.errorbar(y, x, xerr=e, marker="o", capsize=3, color=colours[k % len(colours)],
                    label=curve_label(c))
    ax.set_xlabel(LABELS["rate_per_wire_speed"])
    ax.set_ylabel(LABELS.get(xkey, xkey))
    finish(ax, fig, "fig_rate.png", False)
# Figs. 4, 11, 13, 16, 19: kerf width (solid) and crack-affected width (dashed) vs x.
if "kerf_width_um" in results or "crack_width_um" in results:
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, c in enumerate(curves):
        col = colours[k % len(colours)]
        for result, style, what in (("kerf_width_um", "-", "kerf"), ("crack_width_um", "--", "crack")):
            if result not in results:
                continue
            x, y, e = series(c, result)
            lab = curve_label(c)
            ax.errorbar(x, y, yerr=e, linestyle=style, marker="o", capsize=3, color=col,
                        label=f"{what}, {lab}" if lab else what)
    ax.set_xlabel(LABELS.get(xkey, xkey))
    ax.set_ylabel("width [um] (solid: kerf, dashed: crack-affected)")
    finish(ax, fig, "fig_widths.png", True)
for result in results:
    if result in ("rate_per_wire_speed", "kerf_width_um", "crack_width_um"):
        continue
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, c in enumerate(curves):
        x, y, e = series(c, result)
        ax.errorbar(x, y, yerr=e, marker="o", capsize=3, color=colours[k % len(colours)],
                    label=curve_label(c))
    ax.set_xlabel(LABELS.get(xkey, xkey))
    ax.set_ylabel(LABELS.get(result, result))
    finish(ax, fig, f"fig_{result}.png", True)
)PY";

void makeSweepFigures(const io::Study& study, const fs::path& dir) {
  const std::string python = io::findPython({"matplotlib"});
  const fs::path script = dir / "figures" / "kerf_sweep_figures.py";
  fs::create_directories(script.parent_path());
  io::writeFileAtomic(script, kPlotScript);  // kept: users may adjust and re-run it
  std::string results;
  for (const auto& r : study.plot.results) results += (results.empty() ? "" : ",") + r;
  const io::ProcessResult r = io::runProcess(
      {python, script.string(), dir.string(), study.plot.x, study.plot.curves, results});
  if (r.exitCode != 0)
    throw std::runtime_error(
        fmt::format("drawing the sweep figures failed ({} exited with {}):\n{}", python, r.exitCode,
                    lastLines(r.err, 15)));
}

/// Writes sweep.csv and sweep_mean.csv from the finished cases; returns how many are done.
int aggregate(const io::Study& study, const std::vector<SweepCase>& cases, const fs::path& dir) {
  const auto varied = study.variedKeys();
  const auto fields = resultFields();
  std::string all, mean;
  for (const char* h : {"case", "id", "seed"}) appendCell(all, h);
  for (const auto& k : varied) appendCell(all, k);
  for (const auto& f : fields) appendCell(all, f);
  all += '\n';
  for (const char* h : {"point", "id"}) appendCell(mean, h);
  for (const auto& k : varied) appendCell(mean, k);
  appendCell(mean, "n_seeds");
  for (const auto& f : fields) {
    appendCell(mean, f + "_mean");
    appendCell(mean, f + "_std");
  }
  mean += '\n';

  int done = 0;
  std::size_t k = 0;
  while (k < cases.size()) {  // cases of one point are consecutive (seeds fastest)
    std::size_t end = k;
    while (end < cases.size() && cases[end].study.point == cases[k].study.point) ++end;
    std::vector<Summary> got;
    for (std::size_t i = k; i < end; ++i) {
      const auto& c = cases[i].study;
      const Summary s = cases[i].error.empty() ? readSummary(caseDir(dir, c)) : Summary{};
      if (!s.ok) continue;
      ++done;
      std::string line;
      appendCell(line, c.index);
      appendCell(line, c.id);
      appendCell(line, c.seed);
      for (const auto& v : c.values) appendCell(line, v);
      for (const auto& f : fields) appendCell(line, s.values.at(f));
      all += line + '\n';
      got.push_back(s);
    }
    if (!got.empty()) {
      const auto& c = cases[k].study;
      std::string line;
      appendCell(line, c.point);
      appendCell(line, pointId(c.id));
      for (const auto& v : c.values) appendCell(line, v);
      appendCell(line, got.size());
      for (const auto& f : fields) {
        const double n = static_cast<double>(got.size());
        double sum = 0.0;
        for (const auto& s : got) sum += s.values.at(f);
        const double m = sum / n;
        double ss = 0.0;
        for (const auto& s : got) ss += (s.values.at(f) - m) * (s.values.at(f) - m);
        // Sample standard deviation (n - 1): the spread a further seed would show; none for one
        // seed.
        appendCell(line, m);
        appendCell(line, got.size() > 1 ? std::sqrt(ss / (n - 1.0)) : std::nan(""));
      }
      mean += line + '\n';
    }
    k = end;
  }
  io::writeFileAtomic(dir / "sweep.csv", all);
  io::writeFileAtomic(dir / "sweep_mean.csv", mean);
  return done;
}

int runSweep(const SweepOptions& o, int* argc, char*** argv) {
  io::Study study;
  std::vector<SweepCase> cases;
  try {
    study = io::loadStudy(o.study);
    cases = expandTolerant(study);
  } catch (const io::ConfigError& e) {
    throw BadInput(e.what());
  }
  if (o.caseIndex >= static_cast<int>(cases.size()))
    throw BadInput(fmt::format("--case {}: the study has {} cases (0 to {})", o.caseIndex,
                               cases.size(), cases.size() - 1));
  if (o.jobs < 1) throw BadInput(fmt::format("--jobs {}: must be at least 1", o.jobs));
  const fs::path dir = o.out.empty() ? fs::path("out") / study.name : fs::path(o.out);
  fs::create_directories(dir);

  // Results in DIR must be this study's: a case run before under other keys (the study's
  // [set] edited since) would be skipped as done and aggregated as if it were this study's.
  for (const auto& c : cases) {
    const fs::path ran = caseDir(dir, c.study) / "config.toml";
    if (!c.error.empty() || !fs::exists(ran)) continue;
    std::vector<std::string> diff;
    try {
      diff = io::configDifferences(io::parseConfig(io::readFile(ran), ran.string()), c.study.config,
                                   "this study");
    } catch (const std::exception& e) {
      diff = {e.what()};
    }
    if (!diff.empty())
      throw BadInput(fmt::format(
          "--out '{}' holds results of another version of this study: case {} ran with {}{}; "
          "they are left untouched (and study.toml with them): choose another --out, or delete "
          "{} to run it again",
          dir.string(), c.study.id, diff.front(),
          diff.size() > 1 ? fmt::format(" and {} more difference(s)", diff.size() - 1) : "",
          caseDir(dir, c.study).string()));
  }

  const Ranks ranks = detectRanks(argc, argv);
  int code = 0;
  try {
    if (ranks.rank == 0) {
      // The study as run, for the record (and to re-aggregate without the original file).
      io::writeFileAtomic(dir / "study.toml", io::readFile(o.study));
    }
    std::vector<const SweepCase*> mine;
    for (const auto& c : cases)
      if ((o.caseIndex < 0 || c.study.index == o.caseIndex) &&
          c.study.index % ranks.size == ranks.rank)
        mine.push_back(&c);
    if (!o.aggregateOnly) {
      const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
      const int threads =
          o.threads > 0 ? o.threads : std::max(1, cores / (o.jobs * std::max(1, ranks.localSize)));
      if (!o.quiet && ranks.size > 1)
        std::printf("rank %d of %d: %zu of %zu cases\n", ranks.rank, ranks.size, mine.size(),
                    cases.size());
      // No live line under mpirun: the ranks share one terminal (which mpirun makes look like a
      // TTY).
      const int r = runCases(mine, dir, o.jobs, threads, o.quiet, ranks.size == 1);
      if (r == kInterrupted) {
        finalize(ranks);
        return kInterrupted;
      }
      if (r > 0) code = kFailed;
    }
    barrier(ranks, dir);
    if (ranks.rank == 0) {
      const int done = aggregate(study, cases, dir);
      int missing = 0;
      for (const auto& c : cases)
        if (!caseDone(dir, c)) ++missing;
      // With --case only the whole study's last case draws the figures.
      if (done > 0 && (o.caseIndex < 0 || missing == 0)) {
        try {
          makeSweepFigures(study, dir);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "kerf sweep: %s\n", e.what());
          code = kFailed;
        }
      }
      if (!o.quiet)
        std::printf("%d of %zu cases done; %s, %s%s\n", done, cases.size(),
                    (dir / "sweep.csv").string().c_str(), (dir / "sweep_mean.csv").string().c_str(),
                    done > 0 ? ", figures/" : "");
      if (missing > 0 && o.caseIndex < 0) {
        std::fprintf(stderr, "kerf sweep: %d of %zu cases not done:", missing, cases.size());
        for (const auto& c : cases)
          if (!caseDone(dir, c)) std::fprintf(stderr, " %d", c.study.index);
        std::fprintf(stderr, " (see cases/<id>/run.log)\n");
        code = kFailed;
      }
    }
  } catch (...) {
    finalize(ranks);
    throw;
  }
  finalize(ranks);
  return code;
}

void setupSweep(CLI::App& root, int* code) {
  auto opts = std::make_shared<SweepOptions>();
  CLI::App* sub = root.add_subcommand(
      "sweep",
      "Run a parameter study (a study file: base, [vary], [[case]], seeds, [plot]); resumable");
  sub->add_option("study", opts->study, "study TOML file")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", opts->out,
                  "sweep directory (default out/<study name>); re-running it resumes");
  sub->add_option("--jobs", opts->jobs, "cases run at once on this machine (default 1)")
      ->check(integerIn(1, kMaxThreads));
  sub->add_option("--case", opts->caseIndex,
                  "run only case K (0-based; for batch-array schedulers)")
      ->check(integerIn(0, std::numeric_limits<int>::max()));
  sub->add_option("--threads", opts->threads, "OpenMP threads per case (default cores / jobs)")
      ->check(integerIn(0, kMaxThreads));
  sub->add_flag("--aggregate", opts->aggregateOnly,
                "only rewrite sweep.csv, sweep_mean.csv and figures");
  sub->add_flag("--quiet", opts->quiet, "no progress output (failures are still reported)");
  sub->callback([opts, code] { *code = runSweep(*opts, nullptr, nullptr); });
}

}  // namespace
KERF_REGISTER_COMMAND(40, setupSweep);
}  // namespace kerf::app
