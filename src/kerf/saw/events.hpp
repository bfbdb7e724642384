#pragma once
// Contact-event detection between grains and ingot partitions (MODEL.md 2, paper Sec. 2).
// An event of a (grain, partition) pair opens when the normal force summed over the
// partition's elements exceeds the start force (3 mN), tracks the maximum while open and
// closes when the force falls below the release force (1 mN); the hysteresis keeps one
// indentation from being counted twice. A pair that reports no force in a sample has force 0.
//
// Hot path (called every DEM step): an open-addressing table keyed on (grain, partition),
// emptied in O(1) per sample by a generation stamp, so no allocation once warm.
#include <cstdint>
#include <span>
#include <vector>

namespace kerf::saw {

struct RemovalEvent {
  int step = 0;            // process step (setStep)
  double startTime = 0.0;  // s: sample in which the force first exceeded the start force
  double peakTime = 0.0;   // s: sample of the maximum force
  double endTime = 0.0;    // s: sample in which it fell below release, or closeAll's time
  int partition = 0;
  std::uint32_t grain = 0;
  double maxForce = 0.0;  // N
  /// Where on the partition the force acted at the peak: the force-weighted mean position
  /// of the contact points along the partition, 0 at its first vertex, 1 at its last.
  double along = 0.5;
};

/// An event still open (it carries across DEM periods, MODEL.md 2), as a checkpoint stores it.
struct OpenEvent {
  std::uint64_t key = 0;
  double startTime = 0.0, peakTime = 0.0, maxForce = 0.0, along = 0.5;

  template <class S, class F>
  static void fields(S& s, F&& f) {
    f(s.key);
    f(s.startTime);
    f(s.peakTime);
    f(s.maxForce);
    f(s.along);
  }
};

class EventDetector {
 public:
  EventDetector(double startForce, double releaseForce);

  /// Pre-size the tables so that up to `pairs` pairs per sample and `events` events per
  /// period need no allocation (the tables also grow on their own, allocating once).
  void reserve(std::size_t pairs, std::size_t events);

  void beginSample(double time);  // one DEM time step
  /// Adds a normal force [N] of `grain` on `partition` (call once per element; summed),
  /// acting at `along` (0..1) along the partition.
  void addForce(std::uint32_t grain, int partition, double normalForce, double along = 0.5);
  /// Runs the state machine of every pair seen this sample or open. Events closed in this
  /// sample are appended sorted by (grain, partition), so the order does not depend on the
  /// order of addForce calls.
  void endSample();
  /// Open events close at `time`, each counted once, sorted by (grain, partition). The
  /// process does not call it at period ends (events run across them, MODEL.md 2).
  void closeAll(double time);
  /// The open events (checkpoint) and their restoration; restoring needs no open sample.
  std::vector<OpenEvent> openEvents() const;
  void restoreOpen(const std::vector<OpenEvent>& open);
  void setStep(int step) { step_ = step; }

  std::span<const RemovalEvent> events() const { return events_; }
  void clearEvents() { events_.clear(); }
  std::size_t openCount() const { return open_.size(); }
  double startForce() const { return start_; }
  double releaseForce() const { return release_; }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t generation = 0;  // slot is empty unless == generation_
    double force = 0.0;            // summed over this sample
    double forceAlong = 0.0;       // sum of force * along
  };
  struct Open {
    std::uint64_t key;
    double startTime, peakTime, maxForce, along;
    std::uint32_t slot;  // this sample's slot
  };

  static std::uint64_t makeKey(std::uint32_t grain, int partition) {
    return (static_cast<std::uint64_t>(grain) << 32) | static_cast<std::uint32_t>(partition);
  }
  std::uint32_t findOrInsert(std::uint64_t key);
  void newGeneration();
  void grow();
  void emit(const Open& o, double endTime);
  void sortEmitted(std::size_t from);

  double start_, release_;
  double time_ = 0.0;
  int step_ = 0;
  bool inSample_ = false;
  std::uint32_t generation_ = 1;
  std::vector<Slot> slots_;           // power-of-two size, load <= 1/2
  std::vector<std::uint32_t> live_;   // slots filled this generation (for growth)
  std::vector<std::uint32_t> fresh_;  // slots filled this sample that are not open
  std::vector<Open> open_;
  std::vector<RemovalEvent> events_;
};

}  // namespace kerf::saw
