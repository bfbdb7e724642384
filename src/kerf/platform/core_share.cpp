#include "kerf/platform/core_share.hpp"

#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>

namespace kerf::platform {

namespace {

// The next whitespace-separated unsigned number of `s` from `pos`; false when there is none.
bool nextNumber(std::string_view s, std::size_t& pos, std::uint64_t& value) {
  while (pos < s.size() && (s[pos] == ' ' || s[pos] == '\t')) ++pos;
  const char* begin = s.data() + pos;
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr == begin) return false;
  pos += static_cast<std::size_t>(ptr - begin);
  return true;
}

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double processCpuSeconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0) return 0.0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

std::optional<std::uint64_t> parseProcStat(std::string_view text, std::span<const int> cpus) {
  std::uint64_t busy = 0;
  std::size_t lines = 0;
  std::size_t lineStart = 0;
  while (lineStart < text.size()) {
    std::size_t lineEnd = text.find('\n', lineStart);
    if (lineEnd == std::string_view::npos) lineEnd = text.size();
    const std::string_view line = text.substr(lineStart, lineEnd - lineStart);
    lineStart = lineEnd + 1;
    // "cpuN user nice system idle iowait irq softirq steal ...": the aggregate "cpu" line
    // and every other line are skipped.
    if (line.size() < 4 || line.substr(0, 3) != "cpu" || line[3] < '0' || line[3] > '9') continue;
    std::size_t pos = 3;
    std::uint64_t id = 0;
    if (!nextNumber(line, pos, id)) return std::nullopt;
    const auto it = std::find(cpus.begin(), cpus.end(), static_cast<int>(id));
    if (it == cpus.end()) continue;
    std::uint64_t f[7];
    for (auto& v : f)
      if (!nextNumber(line, pos, v)) return std::nullopt;
    // user, nice, system; idle, iowait skipped; irq, softirq.
    busy += f[0] + f[1] + f[2] + f[5] + f[6];
    ++lines;  // the kernel lists each CPU once
  }
  if (lines != cpus.size()) return std::nullopt;
  return busy;
}

int threadsForShare(double othersCores, int cpus, int maxThreads) {
  maxThreads = std::max(1, maxThreads);
  if (!std::isfinite(othersCores) || othersCores < 0.0) othersCores = 0.0;
  const double free = static_cast<double>(std::max(1, cpus)) - othersCores;
  const int n = static_cast<int>(std::floor(free + 0.5));
  return std::clamp(n, 1, maxThreads);
}

CoreShare::CoreShare(int maxThreads, double interval)
    : max_(std::max(1, maxThreads)),
      interval_(interval),
      cpuCount_(max_),
      threads_(max_),
      fewest_(max_) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus_.push_back(c);
  if (cpus_.empty()) return;
  // More threads than CPUs to run them on would wait for each other at every barrier.
  cpuCount_ = static_cast<int>(cpus_.size());
  max_ = std::min(max_, cpuCount_);
  threads_ = fewest_ = max_;
  const long hz = sysconf(_SC_CLK_TCK);
  if (hz > 0) ticksPerSecond_ = static_cast<double>(hz);
  buffer_.reserve(1 << 16);
  measuring_ = read(lastWall_, lastCpu_, lastBusy_);
}

CoreShare::CoreShare(int maxThreads, int cpus, double ticksPerSecond)
    : max_(std::max(1, maxThreads)),
      interval_(1.0),
      cpuCount_(std::max(1, cpus)),
      ticksPerSecond_(ticksPerSecond),
      threads_(max_),
      fewest_(max_) {}

bool CoreShare::read(double& wall, double& ownCpu, std::uint64_t& busy) {
  const int fd = ::open("/proc/stat", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  // Read whole into the kept buffer (grown only if the file outgrows it).
  buffer_.resize(buffer_.capacity() > 0 ? buffer_.capacity() : 4096);
  std::size_t used = 0;
  for (;;) {
    if (used == buffer_.size()) buffer_.resize(2 * buffer_.size());
    const ssize_t got = ::read(fd, buffer_.data() + used, buffer_.size() - used);
    if (got < 0) {
      ::close(fd);
      return false;
    }
    if (got == 0) break;
    used += static_cast<std::size_t>(got);
  }
  ::close(fd);
  wall = steadySeconds();
  ownCpu = processCpuSeconds();
  const auto ticks = parseProcStat(std::string_view(buffer_.data(), used), cpus_);
  if (!ticks) return false;
  busy = *ticks;
  return true;
}

int CoreShare::poll() {
  if (!measuring_) return threads_;
  // The first sample comes sooner: a run started beside another one would otherwise spend
  // its first second with a team the cores cannot hold (3.5 times slower on this VM).
  const double due = samples_ == 0 ? std::min(interval_, kFirstInterval) : interval_;
  if (steadySeconds() - lastWall_ < due) return threads_;
  double wall = 0.0, cpu = 0.0;
  std::uint64_t busy = 0;
  if (!read(wall, cpu, busy)) {
    measuring_ = false;  // /proc/stat went away: keep the team as it is
    return threads_;
  }
  const std::uint64_t delta = busy >= lastBusy_ ? busy - lastBusy_ : 0;
  const int n = decide(wall - lastWall_, cpu - lastCpu_, delta);
  ++samples_;
  lastWall_ = wall;
  lastCpu_ = cpu;
  lastBusy_ = busy;
  return n;
}

int CoreShare::decide(double wallSeconds, double ownCpuSeconds, std::uint64_t busyTicksDelta) {
  if (!(wallSeconds > 0.0)) return threads_;
  const double busyCores = static_cast<double>(busyTicksDelta) / ticksPerSecond_ / wallSeconds;
  const double ownCores = std::max(0.0, ownCpuSeconds) / wallSeconds;
  others_ = std::clamp(busyCores - ownCores, 0.0, static_cast<double>(cpuCount_));
  const int target = threadsForShare(others_, cpuCount_, max_);
  constexpr int kMostUpNeeded = 64;
  int next = threads_;
  if (target < threads_) {
    next = target;
    pendingUp_ = 0;
    if (lastUp_) upNeeded_ = std::min(2 * upNeeded_, kMostUpNeeded);  // the rise was undone
  } else if (target > threads_) {
    if (++pendingUp_ >= upNeeded_) {
      next = target;
      pendingUp_ = 0;
    }
  } else {
    pendingUp_ = 0;
  }
  if (next != threads_) {
    ++changes_;
    lastUp_ = next > threads_;
    sinceChange_ = 0;
  } else if (lastUp_ && ++sinceChange_ >= upNeeded_) {
    // The last rise held as long as it had waited: settled, and the next may come sooner.
    lastUp_ = false;
    if (upNeeded_ > 2) upNeeded_ /= 2;
  }
  threads_ = next;
  fewest_ = std::min(fewest_, threads_);
  return threads_;
}

}  // namespace kerf::platform
