#pragma once
// The cores other programs leave free, for `kerf run`'s default thread count (no
// stalls when threads outnumber cores).
//
// A DEM step is a handful of short parallel phases with a barrier after each. A thread that
// has lost its core to another program holds up the whole team at every barrier, and the
// OpenMP runtime's waiting cannot fix that: threads that spin before they sleep (the default)
// take the other program's core, threads that sleep at once (OMP_WAIT_POLICY=passive) pay
// a kernel wake-up at every barrier even on an idle machine (bench/README.md: two `quick`
// runs at once on 2 cores ran 3.5 times slower each on 2 threads than on 1; alone, 2
// threads ran 1.76 times faster than 1). So the thread count follows the free cores
// instead: once a second the share of the allowed CPUs that other programs used since the
// last sample is read from /proc/stat, less this process's own CPU time, and the team is
// as large as the cores left. Results do not depend on the thread count (dem::World sums
// every force in a fixed order), so changing it between DEM steps changes no bit.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace kerf::platform {

/// The busy clock ticks (USER_HZ) of /proc/stat's text, summed over the lines "cpuN" whose N
/// is in `cpus`: user + nice + system + irq + softirq, running something. Not idle or iowait
/// (nothing to run), and not steal (a virtual CPU the host ran something else on: not a
/// program of this machine, and no thread of ours can have that time back by being fewer).
/// nullopt when a listed CPU has no line or a line does not parse (then no share can be
/// measured, and the caller keeps its thread count).
std::optional<std::uint64_t> parseProcStat(std::string_view text, std::span<const int> cpus);

/// The team for the next steps when other programs kept `othersCores` of the `cpus` CPUs
/// this process may run on busy: the cores left, rounded to the nearest, at least 1 and at
/// most `maxThreads`.
int threadsForShare(double othersCores, int cpus, int maxThreads);

/// Samples the CPUs this process may run on and proposes a thread count; `kerf run` asks
/// it between DEM steps (cheap while a second has not passed) and applies the answer with
/// omp_set_num_threads. A lower count is taken at the first sample that calls for it (a
/// stall costs more than a core left idle); a higher one when two samples in a row agree,
/// so a short burst of another program does not make the team swing. Several such
/// programs on one machine see each other's cores free at the same moment and would all
/// grow at once, then all shrink: so a rise that the next drop undoes doubles the samples
/// the next rise needs (up to 64), and a rise that holds that long halves them again.
class CoreShare {
 public:
  /// maxThreads: the largest team (the cores this process may use; no more than the CPUs of
  /// its affinity mask). interval: seconds of wall time between samples (the first one after
  /// kFirstInterval, or interval if shorter).
  explicit CoreShare(int maxThreads, double interval = 1.0);
  /// For tests of decide(): `cpus` allowed CPUs and `ticksPerSecond` ticks a second, given
  /// instead of read; nothing is sampled (measuring() is false, poll() keeps the count).
  CoreShare(int maxThreads, int cpus, double ticksPerSecond);
  /// False where /proc/stat or the affinity mask cannot be read: poll() then keeps
  /// maxThreads.
  bool measuring() const { return measuring_; }
  /// The thread count for the next DEM steps.
  int poll();
  int threads() const { return threads_; }
  int fewest() const { return fewest_; }  // the smallest team used so far
  int maxThreads() const { return max_; }
  int changes() const { return changes_; }
  /// Other programs' cores at the last sample (0 before the first).
  double othersCores() const { return others_; }

  /// One sample from its readings (poll() reads them; tests give them): wall and own CPU
  /// seconds since the last sample, and the allowed CPUs' busy ticks in that time. Returns
  /// the thread count.
  int decide(double wallSeconds, double ownCpuSeconds, std::uint64_t busyTicksDelta);

 private:
  bool read(double& wall, double& ownCpu, std::uint64_t& busy);

  int max_;
  static constexpr double kFirstInterval = 0.25;  // [s]: 25 ticks a CPU at USER_HZ = 100
  double interval_;
  int samples_ = 0;  // taken by poll()
  bool measuring_ = false;
  std::vector<int> cpus_;  // the affinity mask's CPUs (empty in the tests' constructor)
  int cpuCount_;        // cpus_.size(), or maxThreads where the mask cannot be read, or the tests'
                        // count
  std::string buffer_;  // /proc/stat, read into storage kept between samples
  double ticksPerSecond_ = 100.0;
  double lastWall_ = 0.0, lastCpu_ = 0.0;
  std::uint64_t lastBusy_ = 0;
  int threads_, fewest_, changes_ = 0;
  int pendingUp_ = 0;    // samples in a row that asked for more threads
  int upNeeded_ = 2;     // how many of them a rise needs (doubled when a rise had to be undone)
  bool lastUp_ = false;  // the last change was a rise that has not yet held upNeeded_ samples
  int sinceChange_ = 0;  // samples since that rise
  double others_ = 0.0;
};

}  // namespace kerf::platform
