#pragma once
// The records of a sawing run (SI inside; outputs convert): one per process step, one per
// partition and step, and the grain-ingot force samples. The process writes them, the
// evaluation (saw/evaluate) and output/ read them, the checkpoint stores them field by field.
#include <cstdint>

namespace kerf::saw {

/// One row of steps.csv (SI inside; outputs convert).
struct StepRecord {
  int step = 0;
  double time = 0.0;                // process time at the end of the step [s]
  double kerfWidth = 0.0;           // [m]
  double crackWidth = 0.0;          // [m], from this step's largest event forces
  double maxRate = 0.0;             // r_max [m/s]
  double scale = 0.0;               // s
  double feed = 0.0;                // accumulated wire advance along y [m]
  double wireX = 0.0, wireY = 0.0;  // wire centre at the end of the period, before re-centring [m]
  /// Shortest distance from the wire's surface to the moved profile [m]; <= 0: the wire
  /// rests on the ingot, and the lapping load no longer goes through the grains.
  double wireGap = 0.0;
  double removedVolume = 0.0;  // sum of V0 over this step's events [m^3]
  int grainsInZone = 0;
  int grainsLost = 0;  // total so far
  int events = 0;
  std::uint64_t contacts = 0;  // touching pairs at the end of the period
  bool moved = false;
  std::uint64_t demSteps = 0;  // total so far
  double wallSeconds = 0.0;    // this step
  /// Share of the lapping force carried by the wire-ingot contact, averaged over the period
  /// (|F_xy| of the wire-ingot contact / F_L): 0 when all of the load goes through grains.
  double wireLoadShare = 0.0;
  /// Normal impulse of the grains on the ingot over the period, sum of F dt [N s].
  double grainImpulse = 0.0;
  /// Volume removed by the wire-ingot contact this step (wire.ingot_removal = "preston")
  /// [m^3]; removedVolume holds the grains' share only.
  double wireRemovedVolume = 0.0;

  /// The fields in checkpoint order (output::ArchiveWriter stores them without padding).
  template <class S, class F>
  static void fields(S& s, F&& f) {
    f(s.step);
    f(s.time);
    f(s.kerfWidth);
    f(s.crackWidth);
    f(s.maxRate);
    f(s.scale);
    f(s.feed);
    f(s.wireX);
    f(s.wireY);
    f(s.wireGap);
    f(s.removedVolume);
    f(s.grainsInZone);
    f(s.grainsLost);
    f(s.events);
    f(s.contacts);
    f(s.moved);
    f(s.demSteps);
    f(s.wallSeconds);
    f(s.wireLoadShare);
    f(s.grainImpulse);
    f(s.wireRemovedVolume);
  }
};

/// One partition in one step (partitions.csv).
struct PartitionRecord {
  double rate = 0.0;   // [m/s]
  double depth = 0.0;  // moved this step [m]
  int events = 0;
  double maxForce = 0.0;    // [N]
  double crackDepth = 0.0;  // from maxForce [m]

  template <class S, class F>
  static void fields(S& s, F&& f) {
    f(s.rate);
    f(s.depth);
    f(s.events);
    f(s.maxForce);
    f(s.crackDepth);
  }
};

/// A sample of a grain-ingot normal force (forces.csv, paper Fig. 9).
struct ForceSample {
  double time;
  std::uint32_t grain;
  int partition;
  double force;  // [N], summed over the partition's elements

  /// The fields in checkpoint order (the end phase's forces.csv needs the last step's).
  template <class S, class F>
  static void fields(S& s, F&& f) {
    f(s.time);
    f(s.grain);
    f(s.partition);
    f(s.force);
  }
};

}  // namespace kerf::saw
