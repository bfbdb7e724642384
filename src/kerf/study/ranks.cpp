#include "kerf/study/ranks.hpp"

#include <fmt/format.h>

#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <stop_token>
#include <thread>

#include "kerf/config/config_toml.hpp"
#include "kerf/output/table.hpp"

#ifdef KERF_HAVE_MPI
#include <mpi.h>
#endif

namespace kerf::study {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return (end && *end == '\0') ? static_cast<int>(x) : fallback;
}

// The launcher's name for this job, where it gives one: markers left by an earlier sweep
// in the same directory (killed before rank 0 removed them) are not taken for this one's.
std::string jobTag() {
  for (const char* name :
       {"PMIX_NAMESPACE", "OMPI_MCA_ess_base_jobid", "PMI_KVSNAME", "SLURM_JOB_ID"}) {
    if (const char* v = std::getenv(name); v && *v) return fmt::format("{}={}", name, v);
  }
  return "";
}

fs::path marker(const fs::path& dir, int rank, const char* what) {
  return dir / fmt::format(".rank{}.{}", rank, what);
}

// A marker's text, "" while it does not exist (or is being replaced).
std::string markerText(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return "";
  try {
    return platform::readFile(file);
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace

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

void finalize(const Ranks& r) {
#ifdef KERF_HAVE_MPI
  if (r.mpi) MPI_Finalize();
#else
  (void)r;
#endif
}

std::chrono::milliseconds rankTimeout() {
  constexpr const char* kName = "KERF_SWEEP_RANK_TIMEOUT_S";
  const char* v = std::getenv(kName);
  if (!v || !*v) return std::chrono::seconds(600);
  double s = 0.0;
  if (!output::parseDouble(v, s) || !(s > 0.0) || s > 1e7)
    throw config::ConfigError(fmt::format(
        "{}='{}': must be a number of seconds in (0, 1e7] (how long rank 0 waits for a sign "
        "of life from another rank)",
        kName, v));
  return std::chrono::milliseconds(static_cast<long long>(s * 1000.0 + 0.5));
}

struct Heartbeat::Impl {
  std::mutex mutex;
  std::condition_variable_any wake;
  std::jthread thread;
};

Heartbeat::Heartbeat(const Ranks& r, const fs::path& dir, std::chrono::milliseconds interval) {
  if (r.size <= 1 || r.mpi || r.rank == 0) return;
  impl_ = std::make_unique<Impl>();
  const fs::path file = marker(dir, r.rank, "alive");
  const std::string tag = jobTag();
  impl_->thread = std::jthread([this, file, tag, interval](std::stop_token stop) {
    for (long beat = 0; !stop.stop_requested(); ++beat) {
      try {
        platform::writeFileAtomic(file, fmt::format("alive {} {}\n", tag, beat));
      } catch (const std::exception&) {
        // A beat that cannot be written is a missed beat: rank 0 reports the rank if
        // they stay missing, which is what it should do when DIR is unwritable.
      }
      std::unique_lock lock(impl_->mutex);
      impl_->wake.wait_for(lock, stop, interval, [] { return false; });
    }
  });
}

Heartbeat::~Heartbeat() {
  if (!impl_) return;
  impl_->thread.request_stop();
  impl_->thread.join();
}

std::vector<int> barrier(const Ranks& r, const fs::path& dir, std::chrono::milliseconds timeout) {
  if (r.size <= 1) return {};
#ifdef KERF_HAVE_MPI
  if (r.mpi) {
    MPI_Barrier(MPI_COMM_WORLD);
    return {};
  }
#endif
  const std::string done = fmt::format("done {}\n", jobTag());
  if (r.rank != 0) {  // only rank 0 aggregates, so only it waits
    platform::writeFileAtomic(marker(dir, r.rank, "done"), done);
    return {};
  }
  struct Watch {
    std::string beat;      // the heartbeat last read
    Clock::time_point at;  // when it last changed (rank 0's clock: no clock skew)
    bool over = false;     // done, or given up
  };
  std::vector<Watch> watch(static_cast<std::size_t>(r.size), Watch{"", Clock::now(), false});
  std::vector<int> dead;
  for (bool waiting = true; waiting;) {
    waiting = false;
    for (int k = 1; k < r.size; ++k) {
      Watch& w = watch[static_cast<std::size_t>(k)];
      if (w.over) continue;
      if (markerText(marker(dir, k, "done")) == done) {
        w.over = true;
        continue;
      }
      const Clock::time_point now = Clock::now();
      if (std::string beat = markerText(marker(dir, k, "alive")); beat != w.beat) {
        w.beat = std::move(beat);
        w.at = now;
      }
      if (now - w.at > timeout) {
        dead.push_back(k);
        w.over = true;
      } else {
        waiting = true;
      }
    }
    if (waiting) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  std::error_code ec;
  for (int k = 1; k < r.size; ++k) {
    fs::remove(marker(dir, k, "done"), ec);
    fs::remove(marker(dir, k, "alive"), ec);
  }
  return dead;
}

std::string deadRanksMessage(const std::vector<int>& dead, const Ranks& r, const fs::path& dir,
                             std::chrono::milliseconds timeout) {
  std::string list;
  for (int k : dead) list += (list.empty() ? "" : ", ") + std::to_string(k);
  return fmt::format(
      "rank{} {} of {} gave no sign of life for {:g} s (no done marker, heartbeat "
      "{}/.rank<k>.alive unchanged): killed, or its node failed; its unfinished cases are "
      "left out of the aggregate. Re-run the sweep to run them (finished cases are skipped); "
      "KERF_SWEEP_RANK_TIMEOUT_S sets the wait",
      dead.size() > 1 ? "s" : "", list, r.size, std::chrono::duration<double>(timeout).count(),
      dir.string());
}

}  // namespace kerf::study
