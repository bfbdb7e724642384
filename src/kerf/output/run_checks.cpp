// The checks around a run directory: its lock, whether it is empty, the memory a run will
// need, and the tables a resume or `kerf report` relies on.
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>
#include <vector>

#include "kerf/config/config_toml.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/platform/files.hpp"

namespace kerf::output {
namespace fs = std::filesystem;

namespace {

/// The pid written in a lock file, or "unknown".
std::string holderPid(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() ? std::string("unknown") : pid;
}

/// The descriptor a parent handed on for `file` (kLockFdVariable), already holding its
/// lock, or -1: only a descriptor on this very file is taken (anything else is ignored).
int inheritedLock(const fs::path& file) {
  const char* env = std::getenv(kLockFdVariable);
  if (env == nullptr) return -1;
  const int fd = std::atoi(env);
  struct stat held {
  }, here{};
  if (fd < 3 || ::fstat(fd, &held) != 0 || ::lstat(file.c_str(), &here) != 0 ||
      held.st_dev != here.st_dev || held.st_ino != here.st_ino || !S_ISREG(here.st_mode))
    return -1;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) return -1;  // the same open file: held already
  ::unsetenv(kLockFdVariable);                         // once: not for this process's children
  ::fcntl(fd, F_SETFD, FD_CLOEXEC);
  return fd;
}

}  // namespace

std::unique_ptr<RunDirectoryLock> openRunDirectory(const fs::path& dir, bool wait) {
  const fs::path file = dir / kLockFile;
  int fd = inheritedLock(file);
  if (fd < 0) {
    // O_NOFOLLOW: a symlink named kerf.lock is refused (following it would truncate
    // whatever it points to); O_NONBLOCK: a FIFO there cannot hang the open. O_CLOEXEC: the
    // figure script and other children must not inherit (and keep) the lock.
    fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
    if (fd < 0) {
      const int err = errno;
      if (err == ELOOP)
        throw std::runtime_error(
            fmt::format("{} is a symbolic link; kerf does not follow it (it would overwrite what "
                        "it points to): remove it",
                        file.string()));
      throw std::runtime_error(
          fmt::format("cannot create the lock file {}: {}", file.string(), std::strerror(err)));
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw std::runtime_error(
          fmt::format("{} is not a regular file (a directory, a FIFO?): remove it", file.string()));
    }
    int rc = 0;
    while ((rc = ::flock(fd, wait ? LOCK_EX : LOCK_EX | LOCK_NB)) != 0 && errno == EINTR) {
    }
    if (rc != 0) {
      const int err = errno;
      const std::string pid = holderPid(fd);
      ::close(fd);
      if (err != EWOULDBLOCK)
        throw std::runtime_error(
            fmt::format("cannot lock {}: {}", file.string(), std::strerror(err)));
      throw RunDirectoryBusy(fmt::format(
          "'{}' is in use by another kerf process (pid {}, holding {}): two runs in one "
          "directory would write every row twice; wait for it to end, or stop it first",
          dir.string(), pid, file.string()));
    }
  }
  const std::string pid = fmt::format("{}\n", ::getpid());
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the pid; a refused process then says "pid unknown".
  }
  return std::make_unique<RunDirectoryLock>(fd, dir);
}

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

bool runDirectoryEmpty(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename() != kLockFile) return false;
  return true;
}

namespace {
std::string finishedText(int steps) {
  return fmt::format("finished after step {}\n", steps);
}
/// NAME.tmp.PID (writeFileAtomic's temporary file).
bool isTempName(const std::string& name) {
  const auto at = name.rfind(".tmp.");
  if (at == std::string::npos || at == 0 || at + 5 == name.size()) return false;
  for (std::size_t i = at + 5; i < name.size(); ++i)
    if (std::isdigit(static_cast<unsigned char>(name[i])) == 0) return false;
  return true;
}
void syncDirectory(const fs::path& dir) {
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}
}  // namespace

int finishedSteps(const fs::path& dir) {
  const fs::path file = dir / kFinishedFile;
  struct stat st {};
  if (::lstat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_size > 64) return -1;
  std::string text;
  try {
    text = platform::readFile(file);
  } catch (const std::runtime_error&) {
    return -1;
  }
  int steps = -1;
  if (std::sscanf(text.c_str(), "finished after step %d", &steps) != 1 || steps < 0 ||
      text != finishedText(steps))
    return -1;
  return steps;
}

void writeFinished(const fs::path& dir, int steps) {
  platform::writeFileAtomic(dir / kFinishedFile, finishedText(steps));
}

void removeFinished(const fs::path& dir) {
  std::error_code ec;
  if (fs::remove(dir / kFinishedFile, ec)) syncDirectory(dir);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot remove {}: {}", (dir / kFinishedFile).string(), ec.message()));
}

bool startedWithoutCheckpoint(const fs::path& dir) {
  static const std::set<std::string> kTop{kLockFile,          "config.toml", "steps.csv",
                                          "partitions.csv",   "events.csv",  "profile.csv",
                                          "grains_start.csv", "vtk",         "figures"};
  static const std::set<std::string> kVtk{"grains_00000.vtp", "wire_00000.vtp", "ingot_00000.vtp",
                                          "grains.pvd",       "wire.pvd",       "ingot.pvd"};
  std::error_code ec;
  struct stat st {};
  if (::lstat((dir / kCheckpointFile).c_str(), &st) == 0) return false;
  bool any = false;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!kTop.count(name) && !isTempName(name)) return false;
    if (name == "vtk" || name == "figures") {
      if (!e.is_directory(ec) || e.is_symlink(ec)) return false;
      for (const auto& v : fs::directory_iterator(e.path(), ec)) {
        const std::string vn = v.path().filename().string();
        if (name == "figures" || (!kVtk.count(vn) && !isTempName(vn))) return false;
      }
    }
    any = any || name != kLockFile;
  }
  return !ec && any;
}

void clearRunDirectory(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename() != kLockFile) entries.push_back(e.path());
  if (ec) throw std::runtime_error(fmt::format("cannot list {}: {}", dir.string(), ec.message()));
  for (const auto& p : entries) {
    fs::remove_all(p, ec);
    if (ec) throw std::runtime_error(fmt::format("cannot remove {}: {}", p.string(), ec.message()));
  }
  syncDirectory(dir);
}

double memoryBudgetBytes() {
  double budget = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * ::sysconf(_SC_PAGESIZE);
  if (!(budget > 0.0)) budget = std::numeric_limits<double>::infinity();
  try {  // cgroup v2 (containers, batch jobs): "max" or a number of bytes
    std::string text = platform::readFile("/sys/fs/cgroup/memory.max");
    double limit = 0.0;
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    if (parseDouble(text, limit) && limit > 0.0) budget = std::min(budget, limit);
  } catch (const std::exception&) {
  }
  rlimit rl{};
  if (::getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY)
    budget = std::min(budget, static_cast<double>(rl.rlim_cur));
  return budget;
}

double memoryInUseBytes() {
  unsigned long pages = 0;
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0.0;
  const int got = std::fscanf(f, "%lu", &pages);
  std::fclose(f);
  return got == 1 ? static_cast<double>(pages) * static_cast<double>(::sysconf(_SC_PAGESIZE)) : 0.0;
}

void checkRunMemory(const Config& c, std::string_view source) {
  // Rough sizes of what grows with the keys, in bytes (the fixed part is a few MB).
  const double partitions = 2.0 * c.ingot.flank_partitions + c.ingot.front_partitions;
  const double debrisShare =
      c.grains.debris_volume_fraction / std::pow(c.grains.debris_d50_ratio, 3);  // by number
  struct Part {
    std::string keys;
    double bytes;
  };
  const std::vector<Part> parts{
      {"grains.count (with grains.debris_volume_fraction)",
       c.grains.count * (1.0 + debrisShare) * kBytesPerGrain},
      // A brick: its polyhedron, piece and contact lists (~2 kB).
      {"ingot.flank_partitions, ingot.front_partitions x ingot.elements_along_wire",
       partitions * c.ingot.elements_along_wire * 2e3},
      // Per step: a step record (~0.2 kB) and one record per partition (40 B) in memory.
      {"process.max_steps x partitions (ingot.flank_partitions, ingot.front_partitions)",
       c.process.max_steps * (200.0 + 40.0 * partitions)},
      {"output.force_samples", c.output.force_samples * 24.0},
      // The wire prism: vertices, faces and per-side caches (~0.5 kB a side).
      {"wire.sides", c.wire.sides * 500.0},
  };
  double total = 0.0;
  const Part* largest = &parts.front();
  for (const Part& p : parts) {
    total += p.bytes;
    if (p.bytes > largest->bytes) largest = &p;
  }
  const double budget = memoryBudgetBytes();
  if (total <= budget) return;
  throw config::ConfigError(fmt::format(
      "{}: this run needs about {:.3g} GB of memory, more than the {:.3g} GB this machine allows "
      "(physical memory, cgroup and ulimit); the largest part, {:.3g} GB, comes from {}: lower "
      "them",
      source, total / 1e9, budget / 1e9, largest->bytes / 1e9, largest->keys));
}

CsvReader wholeLines(const fs::path& file) {
  std::string text;
  try {
    text = platform::readFile(file);
  } catch (const std::runtime_error& e) {
    throw CsvError(e.what());
  }
  text.resize(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
  return CsvReader::fromString(text, file.string());
}

void checkRunTables(const fs::path& dir, const Config& config, int steps, bool laterRows) {
  const int np = 2 * config.ingot.flank_partitions + config.ingot.front_partitions;
  const std::size_t n = static_cast<std::size_t>(steps);
  auto fail = [&](const fs::path& file, const std::string& what) {
    throw CsvError(fmt::format(
        "{}: {}; the run's files are cut or do not belong together (nothing was changed)",
        file.string(), what));
  };
  // Rows per step 0..n; each table's rows come in step order, rows after step n only
  // where `laterRows` (written after the last checkpoint). Every number finite.
  auto perStep = [&](const char* name, const std::vector<std::string>& numeric) {
    const fs::path file = dir / name;
    const CsvReader t = wholeLines(file);
    std::vector<std::size_t> count(n + 1, 0);
    const std::vector<double> step = t.numbers("step");
    double last = 0.0;
    for (std::size_t i = 0; i < step.size(); ++i) {
      const double s = step[i];
      if (!(s >= last) || s != std::floor(s))
        fail(file, fmt::format("row {} has step {} after step {}", i + 1, t.text(i, "step"), last));
      last = s;
      if (s > steps) {
        if (!laterRows)
          fail(file, fmt::format("row {} is of step {}, after the last step {}", i + 1, s, steps));
        break;
      }
      ++count[static_cast<std::size_t>(s)];
      for (const auto& col : numeric)
        if (!std::isfinite(t.number(i, col)))
          fail(file,
               fmt::format("row {}: {} = {} is not a finite number", i + 1, col, t.text(i, col)));
    }
    return count;
  };
  const auto stepRows =
      perStep("steps.csv", {"time_s", "kerf_width_um", "crack_width_um", "feed_um"});
  for (std::size_t s = 1; s <= n; ++s)
    if (stepRows[s] != 1)
      fail(dir / "steps.csv",
           fmt::format("{} rows of step {} (one per step expected, steps 1 to {})", stepRows[s], s,
                       n));
  const auto partRows = perStep("partitions.csv", {"rate_um_s", "depth_um", "crack_depth_um"});
  for (std::size_t s = 1; s <= n; ++s)
    if (partRows[s] != static_cast<std::size_t>(np))
      fail(dir / "partitions.csv",
           fmt::format("{} rows of step {}, expected {} (one per partition)", partRows[s], s, np));
  const auto profRows = perStep("profile.csv", {"x_um", "y_um"});
  for (std::size_t s = 0; s <= n; ++s)
    if (profRows[s] != static_cast<std::size_t>(np + 1))
      fail(dir / "profile.csv",
           fmt::format("{} vertices at step {}, expected {}", profRows[s], s, np + 1));
  if (fs::exists(dir / "events.csv")) {
    const CsvReader st = wholeLines(dir / "steps.csv");
    const auto eventRows = perStep("events.csv", {"max_force_mN"});
    for (std::size_t i = 0; i < st.rowCount() && i < n; ++i)
      if (static_cast<double>(eventRows[i + 1]) != st.number(i, "events"))
        fail(dir / "events.csv", fmt::format("{} events of step {}, steps.csv says {}",
                                             eventRows[i + 1], i + 1, st.text(i, "events")));
  }
}

}  // namespace kerf::output
