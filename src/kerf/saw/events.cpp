#include "kerf/saw/events.hpp"

#include <algorithm>
#include <stdexcept>

namespace kerf::saw {

namespace {
// splitmix64 finaliser: spreads grain ids and partition numbers over the table.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

EventDetector::EventDetector(double startForce, double releaseForce)
    : start_(startForce), release_(releaseForce), slots_(16) {
  if (!(releaseForce >= 0.0) || !(startForce >= releaseForce))
    throw std::invalid_argument("EventDetector: need 0 <= release force <= start force");
  reserve(512, 1024);
}

void EventDetector::reserve(std::size_t pairs, std::size_t events) {
  while (slots_.size() < 2 * pairs) grow();  // load factor <= 1/2
  live_.reserve(slots_.size() / 2 + 1);
  fresh_.reserve(slots_.size() / 2 + 1);
  open_.reserve(slots_.size() / 2 + 1);
  events_.reserve(events);
}

std::uint32_t EventDetector::findOrInsert(std::uint64_t key) {
  if (2 * (live_.size() + 1) > slots_.size()) grow();
  const std::size_t mask = slots_.size() - 1;
  std::size_t i = mix(key) & mask;
  // Linear probing; every live slot was inserted in this generation, so a stale slot ends
  // the probe chain exactly like an empty one.
  while (slots_[i].generation == generation_) {
    if (slots_[i].key == key) return static_cast<std::uint32_t>(i);
    i = (i + 1) & mask;
  }
  Slot& s = slots_[i];
  s.key = key;
  s.generation = generation_;
  s.force = 0.0;
  s.forceAlong = 0.0;
  live_.push_back(static_cast<std::uint32_t>(i));
  return static_cast<std::uint32_t>(i);
}

void EventDetector::grow() {
  // Rehash the live slots into a table twice the size (allocates: only while warming up).
  std::vector<Slot> old;
  old.swap(slots_);
  std::vector<std::uint32_t> oldLive;
  oldLive.swap(live_);
  std::vector<std::uint32_t> oldFresh;
  oldFresh.swap(fresh_);
  slots_.assign(old.size() * 2, Slot{});
  live_.reserve(slots_.size() / 2 + 1);
  fresh_.reserve(slots_.size() / 2 + 1);
  open_.reserve(slots_.size() / 2 + 1);
  std::vector<std::uint32_t> remap(old.size(), 0);
  for (const std::uint32_t s : oldLive) {
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = mix(old[s].key) & mask;
    while (slots_[i].generation == generation_) i = (i + 1) & mask;
    slots_[i] = old[s];
    live_.push_back(static_cast<std::uint32_t>(i));
    remap[s] = static_cast<std::uint32_t>(i);
  }
  for (const std::uint32_t s : oldFresh) fresh_.push_back(remap[s]);
  for (Open& o : open_) o.slot = remap[o.slot];
}

void EventDetector::newGeneration() {
  if (++generation_ == 0) {  // wrapped after 2^32 samples: really clear once
    for (Slot& s : slots_) s.generation = 0;
    generation_ = 1;
  }
  live_.clear();
  fresh_.clear();
}

void EventDetector::beginSample(double time) {
  time_ = time;
  inSample_ = true;
  newGeneration();
  // Open pairs take part in every sample: absent this sample means force 0 and a close.
  for (std::size_t i = 0; i < open_.size(); ++i) {
    const std::uint32_t s = findOrInsert(open_[i].key);
    open_[i].slot = s;
  }
}

void EventDetector::addForce(std::uint32_t grain, int partition, double normalForce, double along) {
  const std::size_t before = live_.size();
  const std::uint32_t s = findOrInsert(makeKey(grain, partition));
  if (live_.size() != before) fresh_.push_back(s);
  slots_[s].force += normalForce;
  slots_[s].forceAlong += normalForce * along;
}

namespace {
double meanAlong(double force, double forceAlong) {
  return force > 0.0 ? std::clamp(forceAlong / force, 0.0, 1.0) : 0.5;
}
}  // namespace

std::vector<OpenEvent> EventDetector::openEvents() const {
  std::vector<OpenEvent> out;
  out.reserve(open_.size());
  for (const Open& o : open_) out.push_back({o.key, o.startTime, o.peakTime, o.maxForce, o.along});
  return out;
}

void EventDetector::restoreOpen(const std::vector<OpenEvent>& open) {
  open_.clear();
  for (const OpenEvent& o : open)
    open_.push_back(Open{o.key, o.startTime, o.peakTime, o.maxForce, o.along, 0});
}

void EventDetector::emit(const Open& o, double endTime) {
  RemovalEvent e;
  e.step = step_;
  e.startTime = o.startTime;
  e.peakTime = o.peakTime;
  e.endTime = endTime;
  e.partition = static_cast<int>(static_cast<std::uint32_t>(o.key & 0xffffffffULL));
  e.grain = static_cast<std::uint32_t>(o.key >> 32);
  e.maxForce = o.maxForce;
  e.along = o.along;
  events_.push_back(e);
}

void EventDetector::sortEmitted(std::size_t from) {
  // Keys are unique among the events of one sample, so the order is total.
  std::sort(events_.begin() + static_cast<std::ptrdiff_t>(from), events_.end(),
            [](const RemovalEvent& a, const RemovalEvent& b) {
              return a.grain != b.grain ? a.grain < b.grain : a.partition < b.partition;
            });
}

void EventDetector::endSample() {
  if (!inSample_) return;  // no sample to evaluate
  const std::size_t firstEmitted = events_.size();
  // Open events: update the maximum or close (stable compaction keeps open_ ordered).
  std::size_t kept = 0;
  for (std::size_t i = 0; i < open_.size(); ++i) {
    Open o = open_[i];
    const double f = slots_[o.slot].force;
    if (f < release_) {
      emit(o, time_);
      continue;
    }
    if (f > o.maxForce) {
      o.maxForce = f;
      o.peakTime = time_;
      o.along = meanAlong(f, slots_[o.slot].forceAlong);
    }
    open_[kept++] = o;
  }
  open_.resize(kept);
  // New pairs: open when above the start force (it exceeds release, so it cannot also close).
  for (const std::uint32_t s : fresh_) {
    const double f = slots_[s].force;
    if (f > start_)
      open_.push_back(Open{slots_[s].key, time_, time_, f, meanAlong(f, slots_[s].forceAlong), s});
  }
  sortEmitted(firstEmitted);
  inSample_ = false;
}

void EventDetector::closeAll(double time) {
  if (inSample_) endSample();
  const std::size_t firstEmitted = events_.size();
  for (const Open& o : open_) emit(o, time);
  open_.clear();
  sortEmitted(firstEmitted);
}

}  // namespace kerf::saw
