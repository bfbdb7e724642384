#include "kerf/dem/world.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

#include "kerf/dem/integrator.hpp"
#include "kerf/dem/periodic.hpp"

namespace kerf::dem {
namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
bool pairLess(const PairState& x, const PairState& y) {
  if (x.a != y.a) return x.a < y.a;
  if (x.b != y.b) return x.b < y.b;
  return x.shift < y.shift;
}
// Carries caches and springs from `old` (sorted) into the freshly listed `fresh` (sorted).
void mergeHistory(const std::vector<PairState>& old, std::vector<PairState>& fresh) {
  std::size_t j = 0;
  for (auto& p : fresh) {
    while (j < old.size() && pairLess(old[j], p)) ++j;
    if (j < old.size() && !pairLess(p, old[j])) {
      p.cache = old[j].cache;
      p.spring = old[j].spring;
      p.touching = old[j].touching;
      p.sepEpoch = old[j].sepEpoch;
      p.sepMotion = old[j].sepMotion;
    }
  }
}

// Body b of a pair as the narrow phase and the contact law see it: a grain, or a large
// piece (infinite mass and contact length; moving with the wire's velocity if it is the
// wire), at the periodic image of the pair.
struct PairBody {
  Pose pose;
  const geom::ConvexPolyhedron* shape;
  Vec3 vel, omega = Vec3::Zero(), centre;
  int material;
  double lc, mass;
};
template <bool kLarge>
PairBody pairBody(const World& w, const PairState& ps) {
  PairBody body;
  if constexpr (kLarge) {
    const Piece& pc = w.pieces()[ps.b];
    body.pose = w.piecePose(ps.b);
    body.pose.position.z() += ps.shift * w.params().periodLength;
    body.shape = &w.shapes()[pc.shape];
    body.vel = pc.kind == PieceKind::Wire ? w.wire().velocity : Vec3::Zero();
    body.centre = body.pose.position;
    body.material = pc.material;
    body.lc = std::numeric_limits<double>::infinity();
    body.mass = std::numeric_limits<double>::infinity();
  } else {
    const GrainStore& g = w.grains();
    const std::uint32_t b = ps.b;
    body.pose = {g.pos[b], g.rot[b]};
    body.pose.position.z() += ps.shift * w.params().periodLength;
    body.shape = &w.shapes()[g.shape[b]];
    body.vel = g.vel[b];
    body.omega = g.omega[b];
    body.centre = body.pose.position;
    body.material = g.material[b];
    body.lc = g.lc[b];
    body.mass = g.mass[b];
  }
  return body;
}
}  // namespace

World::World(const WorldParams& params) : params_(params) {
  neighbours_.configure(params_.skin, params_.periodLength);
}

std::uint32_t World::addShape(geom::ConvexPolyhedron shape) {
  shapes_.push_back(std::move(shape));
  return static_cast<std::uint32_t>(shapes_.size() - 1);
}

void World::replaceShape(std::uint32_t shape, geom::ConvexPolyhedron newShape) {
  shapes_.at(shape) = std::move(newShape);
  forgetSeparations();
  for (std::size_t p = 0; p < largePairs_.size(); ++p) {
    if (pieces_[largePairs_[p].b].shape != shape) continue;
    largePairs_[p].cache.valid = false;
    if (p < largeAge_.size()) largeAge_[p] = 0;  // its overlap is computed anew
  }
}

void World::resetCarried() {
  const bool carry = params_.geometryRefreshSteps > 1;
  const std::size_t ng = carry ? grainPairs_.size() : 0, nl = carry ? largePairs_.size() : 0;
  grainCarried_.resize(ng);
  largeCarried_.resize(nl);
  grainAge_.assign(ng, 0);
  largeAge_.assign(nl, 0);
  grainCheck_.assign(carry && params_.geometryCheck ? ng : 0, -1.0);
  largeCheck_.assign(carry && params_.geometryCheck ? nl : 0, -1.0);
}

void ErrorHistogram::add(double e) {
  ++total;
  largest = std::max(largest, e);
  const double bin = std::floor((std::log10(e) - kMinExponent) * kPerDecade) + 1.0;
  // Zero and errors below the first edge give bin <= 0 (log10(0) = -inf); NaN the last bin.
  const std::size_t k = !(bin < static_cast<double>(kBins - 1)) ? kBins - 1
                        : bin < 1.0                             ? 0
                                                                : static_cast<std::size_t>(bin);
  ++counts[k];
}

ErrorHistogram ErrorHistogram::since(const ErrorHistogram& earlier) const {
  ErrorHistogram d;
  d.total = total - earlier.total;
  std::size_t top = 0;
  for (std::size_t k = 0; k < kBins; ++k) {
    d.counts[k] = counts[k] - earlier.counts[k];
    if (d.counts[k] > 0) top = k;
  }
  if (d.total == 0) return d;
  d.largest =
      largest > earlier.largest || top == kBins - 1
          ? largest
          : std::min(largest, std::pow(10.0, kMinExponent + static_cast<double>(top) / kPerDecade));
  return d;
}

double ErrorHistogram::quantile(double q) const {
  if (total == 0) return 0.0;
  const double want = q * static_cast<double>(total);
  std::uint64_t below = 0;
  for (std::size_t k = 0; k < kBins; ++k) {
    below += counts[k];
    if (static_cast<double>(below) >= want) {
      if (k == kBins - 1) return largest;
      return std::pow(10.0, kMinExponent + static_cast<double>(k) / kPerDecade);
    }
  }
  return largest;
}

Pose World::piecePose(std::size_t k) const {
  const Piece& pc = pieces_[k];
  if (pc.kind == PieceKind::Wire) return {pc.pose.position + wire_.position, pc.pose.rotation};
  return pc.pose;
}

void World::prepare() {
  // Every array already holds one entry per grain (GrainStore::add, compact, the
  // checkpoint); a state that does not is a programming error, named here.
  grains_.checkArrays();
  const std::size_t n = grains_.size();
  forgetSeparations();
  motion_.assign(n, 0.0);
  grainVolume_.resize(n);
  for (std::size_t i = 0; i < n; ++i) grainVolume_[i] = shapes_[grains_.shape[i]].volume();
  for (std::size_t i = 0; i < n; ++i)
    grains_.omega[i] = omegaWorld(grains_.rot[i], grains_.angMom[i], grains_.inertia[i]);
  rebuildNeighbours();
  // Forces at the current time without advancing the tangential springs: they were
  // already advanced by the step that reached this time.
  updateHistory_ = false;
  computeForces();
  updateHistory_ = true;
}

void World::rebuildNeighbours() {
  const auto t0 = Clock::now();
  wireRadius_ = 0.0;
  for (const Piece& pc : pieces_)
    if (pc.kind == PieceKind::Wire)
      for (const Vec3& v : shapes_[pc.shape].vertices())
        wireRadius_ = std::max(wireRadius_, std::hypot(v.x(), v.y()));
  largeBoxes_.resize(pieces_.size());
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    const Pose pose = piecePose(k);
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
    for (const Vec3& v : shapes_[pieces_[k].shape].vertices()) {
      const Vec3 w = pose.toWorld(v);
      lo = lo.cwiseMin(w);
      hi = hi.cwiseMax(w);
    }
    largeBoxes_[k] = {lo, hi, pieces_[k].spansZ};
  }
  neighbours_.build(grains_.pos, grains_.radius, largeBoxes_);
  wireAtBuild_ = wire_.position;
  ++stats_.neighbourRebuilds;

  // New candidate lists, keeping the history of pairs that stay neighbours.
  auto refill = [&](std::span<const NeighbourPair> fresh, std::vector<PairState>& state) {
    std::sort(state.begin(), state.end(), pairLess);
    scratchPairs_.resize(fresh.size());
    for (std::size_t p = 0; p < fresh.size(); ++p) {
      scratchPairs_[p] = PairState{};
      scratchPairs_[p].a = fresh[p].a;
      scratchPairs_[p].b = fresh[p].b;
      scratchPairs_[p].shift = fresh[p].shiftB;
    }
    std::sort(scratchPairs_.begin(), scratchPairs_.end(), pairLess);
    mergeHistory(state, scratchPairs_);
    state.swap(scratchPairs_);
  };
  refill(neighbours_.grainPairs(), grainPairs_);
  refill(neighbours_.largePairs(), largePairs_);
  grainResults_.resize(grainPairs_.size());
  largeResults_.resize(largePairs_.size());
  grainTouch_.assign(grainPairs_.size(), 0);
  largeTouch_.assign(largePairs_.size(), 0);
  resetCarried();
  buildIncidence();
  stats_.secondsNeighbour += seconds(t0, Clock::now());
}

template <bool kLarge>
int World::evaluatePair(std::size_t p) {
  PairState& ps = kLarge ? largePairs_[p] : grainPairs_[p];
  PairResult& res = kLarge ? largeResults_[p] : grainResults_[p];
  std::uint8_t& touch = kLarge ? largeTouch_[p] : grainTouch_[p];
  touch = 0;  // the result is meaningful only where the flag is set
  const std::uint32_t a = ps.a;
  // A grain on a long step touches nothing in its block (proved when it started, World::
  // startBlock): its pairs are not evaluated.
  if (flightCount_ > 0 && (inFlight_[a] != 0 || (!kLarge && inFlight_[ps.b] != 0))) {
    if (updateHistory_) ps.spring.setZero();
    return 0;
  }
  // The summed motion bounds of the two bodies (see separationStands). Most pairs are
  // apart: settle those before reading the second body.
  double motion = motion_[a];
  if constexpr (kLarge) {
    if (pieces_[ps.b].kind == PieceKind::Wire) motion += wireMotion_;
  } else {
    motion += motion_[ps.b];
  }
  if (!ps.touching && separationStands(ps, motion)) {
    if (updateHistory_) ps.spring.setZero();
    return 2;
  }
  res = PairResult{};
  const Pose poseA{grains_.pos[a], grains_.rot[a]};
  const geom::ConvexPolyhedron& shapeA = shapes_[grains_.shape[a]];
  const PairBody body = pairBody<kLarge>(*this, ps);
  const Pose& poseB = body.pose;
  const geom::ConvexPolyhedron* shapeB = body.shape;
  const Vec3 &velB = body.vel, &omegaB = body.omega, &centreB = body.centre;
  const int materialB = body.material;
  const double lcB = body.lc, massB = body.mass;
  if constexpr (kLarge) {
    // The wire spans the period: its bounding cylinder about the z axis rejects most
    // grains for the price of one 2D distance.
    if (pieces_[ps.b].kind == PieceKind::Wire) {
      const double dx = poseA.position.x() - poseB.position.x();
      const double dy = poseA.position.y() - poseB.position.y();
      const double reach = wireRadius_ + grains_.radius[a];
      if (dx * dx + dy * dy > reach * reach) {
        if (updateHistory_) ps.spring.setZero();
        return 0;
      }
    }
  }
  // A pair that touched at the last step almost surely still does: go straight to the
  // exact intersection (it reports no overlap as well) or carry its overlap; others try to
  // prove separation.
  int tested = 0;
  const int refresh = params_.geometryRefreshSteps;
  std::uint32_t* age = nullptr;  // the pair's carried overlap, where overlaps are carried
  geom::CarriedOverlap* carried = nullptr;
  // Not while prepare() evaluates again at the same time: a run resumed from a checkpoint
  // then carries from the same exact overlaps as the run that wrote it (setPairHistory).
  if (refresh > 1 && updateHistory_) {
    age = kLarge ? &largeAge_[p] : &grainAge_[p];
    carried = kLarge ? &largeCarried_[p] : &grainCarried_[p];
  }
  geom::ContactGeometry g;
  bool carriedNow = false;
  if (age != nullptr && ps.touching && *age > 0 && *age < static_cast<std::uint32_t>(refresh) &&
      geom::carryTo(*carried, poseA, poseB, params_.geometryTolerance, g)) {
    carriedNow = true;
    ++*age;
  }
  if (!carriedNow && !ps.touching) {
    if (geom::provablySeparated(shapeA, poseA, *shapeB, poseB, ps.cache)) {
      ps.sepEpoch = separationEpoch_;
      ps.sepMotion = motion;
      if (updateHistory_) ps.spring.setZero();
      return 1;
    }
    ps.sepEpoch = 0;
    tested = 1;
  }
  if (!carriedNow) g = geom::intersect(shapeA, poseA, *shapeB, poseB);
  // The exact overlap as the kernel gave it, for carrying (a contained body has no loop, so
  // no area vector: not carried).
  if (age != nullptr && !carriedNow) {
    *age = 0;
    if (g.overlapping && g.volume > 0.0 && g.area > 0.0) {
      *carried = geom::carryFrom(g, poseA, poseB);
      *age = 1;
    }
  }
  if (!carriedNow && g.overlapping && g.volume > 0.0 && !(g.area > 0.0)) {
    // One body inside the other: no intersection loop, so no area vector. Push the grain
    // out along the centre line (radially for the wire, which spans z) with the area of
    // a cube of the overlap volume, rather than letting it sit inside unseen. The depth
    // and surface are that cube's too (the normal was replaced, so intersect()'s depth
    // along its own normal no longer applies): Nassauer & Kuna then sees x = 6.
    Vec3 d = centreB - poseA.position;
    if constexpr (kLarge) {
      if (pieces_[ps.b].kind == PieceKind::Wire) d.z() = 0.0;
    }
    if (d.norm() > 0.0) g.normal = d.normalized();
    g.area = std::pow(g.volume, 2.0 / 3.0);
    g.depth = std::cbrt(g.volume);
    g.surface = 6.0 * g.area;
  }
  if (!g.overlapping || g.volume <= 0.0 || g.area <= 0.0) {
    if (updateHistory_) {
      ps.spring.setZero();
      ps.touching = false;
    }
    return tested;
  }
  if (updateHistory_) ps.touching = true;
  const Vec3 rA = g.centroid - grains_.pos[a];
  const Vec3 rB = g.centroid - centreB;
  const Vec3 vA = grains_.vel[a] + grains_.omega[a].cross(rA);
  const Vec3 vB = velB + omegaB.cross(rB);
  const double massA = grains_.mass[a];
  const double meff = std::isinf(massB) ? massA : massA * massB / (massA + massB);
  const double lc = std::min(grains_.lc[a], lcB);
  Vec3 springCopy = ps.spring;
  Vec3& spring = updateHistory_ ? ps.spring : springCopy;
  const ContactModel model{params_.normalLaw, params_.damping, params_.tangential};
  const PairProperties& pp = params_.pairs(grains_.material[a], materialB);
  if (params_.geometryCheck && age != nullptr) {
    // The force on the exact overlap from the same spring, against the carried one's below.
    double& err = kLarge ? largeCheck_[p] : grainCheck_[p];
    err = -1.0;
    if (carriedNow) {
      const geom::ContactGeometry e = geom::intersect(shapeA, poseA, *shapeB, poseB);
      Vec3 springExact = ps.spring, springCarried = ps.spring;
      const Vec3 rAe = e.centroid - grains_.pos[a], rBe = e.centroid - centreB;
      const Vec3 vRelE =
          (velB + omegaB.cross(rBe)) - (grains_.vel[a] + grains_.omega[a].cross(rAe));
      ContactForce fe;
      if (e.overlapping && e.area > 0.0)
        fe = contactForce(e, vRelE, pp, model, lc, meff, params_.dt, springExact);
      const Vec3 fc = contactForce(g, vB - vA, pp, model, lc, meff, params_.dt, springCarried).onB;
      // Relative to the larger of the exact force and its elastic part: where the dashpot
      // cancels the spring the whole force passes through zero. +inf where the exact
      // overlap has none.
      err = (fc - fe.onB).norm() / std::max(fe.onB.norm(), fe.elastic);
    }
  }
  const ContactForce f = contactForce(g, vB - vA, pp, model, lc, meff, params_.dt, spring);
  res.force = f.onB;
  res.point = g.centroid;
  res.normal = f.normal;
  res.elastic = f.elastic;
  res.volume = g.volume;
  touch = 1;
  return tested + (carriedNow ? kCarriedContact : kExactContact);
}

void World::prepareAccumulation() {
  if (!incidenceValid_) buildIncidence();
  const auto team = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
  if (tallies_.size() < team) tallies_.resize(team);  // once per team size
}

void World::computeForces() {
  prepareAccumulation();
  const std::ptrdiff_t pairs = static_cast<std::ptrdiff_t>(grainPairs_.size() + largePairs_.size());
#pragma omp parallel if (pairs > kParallelMin)
  forcesInRegion(true);
  finishAccumulation();
}

void World::forcesInRegion(bool withFluid) {
  // Every thread of the enclosing team runs this (or the one thread outside a region).
  const std::ptrdiff_t ng = static_cast<std::ptrdiff_t>(grainPairs_.size());
  const std::ptrdiff_t nl = static_cast<std::ptrdiff_t>(largePairs_.size());
#pragma omp master
  phaseStart_ = Clock::now();
  // Narrow phase: every pair writes only its own slot, so the result does not depend on
  // the thread count or the schedule.
  // Separation tests and skips, counted per thread (into its tally).
  // Guided schedules: a touching pair costs a microsecond, a skipped one nanoseconds, so the
  // pairs are shared dynamically, but every chunk taken is an atomic on a counter both
  // threads write; chunks of 32 and 8 pairs cost 9 % of the channel scene on two threads
  // (bench/README.md), guided chunks start at pairs/threads and shrink to these.
  std::uint64_t counts[kPairOutcomes] = {};
#pragma omp for schedule(guided, 32) nowait
  for (std::ptrdiff_t p = 0; p < ng; ++p)
    ++counts[evaluatePair<false>(static_cast<std::size_t>(p))];
#pragma omp for schedule(guided, 16)
  for (std::ptrdiff_t p = 0; p < nl; ++p) ++counts[evaluatePair<true>(static_cast<std::size_t>(p))];
#pragma omp master
  {
    const auto t1 = Clock::now();
    stats_.secondsNarrow += seconds(phaseStart_, t1);
    phaseStart_ = t1;
  }
  accumulateByOwner(counts);
  // The slurry shares its loop among the team (orphaned worksharing in evaluate()); its
  // closing barrier also ends the accumulation. The tallies, the wire's sum and the
  // overlap guard follow on one thread (finishAccumulation, called by the region's owner).
  // In the step (withFluid false) nothing waits here: the closing half kick reads the forces
  // of the grains its thread summed (the same static partition), and the barrier before
  // the step's last serial section ends the accumulation.
  if (withFluid) {
    if (fluid_ != nullptr) {
      fluid_->evaluate(grains_, wire_);
    } else {
#pragma omp barrier
    }
  }
#pragma omp master
  {
    const auto t2 = Clock::now();
    stats_.secondsForces += seconds(phaseStart_, t2);
    phaseStart_ = t2;
  }
}

void World::buildIncidence() {
  const std::size_t n = grains_.size();
  const std::size_t np = grainPairs_.size();
  incidenceStart_.assign(n + 1, 0);
  for (const PairState& ps : grainPairs_) {
    ++incidenceStart_[ps.a + 1];
    ++incidenceStart_[ps.b + 1];
  }
  for (const PairState& ps : largePairs_) ++incidenceStart_[ps.a + 1];
  for (std::size_t i = 0; i < n; ++i) incidenceStart_[i + 1] += incidenceStart_[i];
  incidence_.resize(incidenceStart_[n]);
  // Filled in increasing p, so each grain's entries come in pair order. incidenceStart_[i]
  // serves as grain i's cursor (no scratch array: this runs inside the step when the
  // neighbour list is rebuilt); afterwards it holds the start of grain i + 1, so the
  // starts are shifted back by one.
  for (std::size_t p = 0; p < np; ++p) {
    incidence_[incidenceStart_[grainPairs_[p].a]++] = 2 * p;
    incidence_[incidenceStart_[grainPairs_[p].b]++] = 2 * p + 1;
  }
  for (std::size_t p = 0; p < largePairs_.size(); ++p)
    incidence_[incidenceStart_[largePairs_[p].a]++] = 2 * (np + p);
  for (std::size_t i = n; i > 0; --i) incidenceStart_[i] = incidenceStart_[i - 1];
  incidenceStart_[0] = 0;
  incidenceValid_ = true;
}

void World::accumulateByOwner(const std::uint64_t (&counts)[kPairOutcomes]) {
  // Each grain sums its own pairs in pair order: the same additions, in the same order, as
  // one thread walking the pairs, so the bytes do not depend on the thread count. The
  // touching flags (one byte a pair) are scanned; only touching pairs' results are read.
  // Each pair is tallied once, at its first grain: integer sums, and the worst overlap with
  // the lowest pair index among equals, so the tallies do not depend on the sharing either.
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(grains_.size());
  const std::size_t np = grainPairs_.size();
  const double L = params_.periodLength;
  const double warn = params_.overlapWarnFraction;
  Tally tally;
  for (int c = 0; c < kPairOutcomes; ++c) {
    const std::uint64_t k = counts[c];
    const int test = c % kExactContact, contact = c / kExactContact;
    if (test != 0) tally.tests += k;
    if (test == 2) tally.skips += k;
    if (contact == 1) tally.exact += k;
    if (contact == 2) tally.carried += k;
  }
  const auto note = [&tally, warn](double frac, std::size_t q) {
    ++tally.contacts;
    if (frac > warn) ++tally.warnings;
    if (frac > tally.worst || (frac == tally.worst && frac > 0.0 && q < tally.worstIndex)) {
      tally.worst = frac;
      tally.worstIndex = q;
    }
  };
#pragma omp for schedule(static) nowait
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (std::uint32_t k = incidenceStart_[i]; k < incidenceStart_[i + 1]; ++k) {
      const std::uint64_t e = incidence_[k];
      const std::size_t p = static_cast<std::size_t>(e >> 1);
      if (p < np) {
        if (!grainTouch_[p]) continue;
        const PairResult& r = grainResults_[p];
        if ((e & 1U) == 0) {  // i is the pair's first grain
          f -= r.force;
          t -= (r.point - grains_.pos[i]).cross(r.force);
          const double v = std::min(grainVolume_[i], grainVolume_[grainPairs_[p].b]);
          note(r.volume / v, p);
        } else {
          Vec3 centre = grains_.pos[i];
          centre.z() += grainPairs_[p].shift * L;
          f += r.force;
          t += (r.point - centre).cross(r.force);
        }
      } else {
        if (!largeTouch_[p - np]) continue;
        const PairResult& r = largeResults_[p - np];
        f -= r.force;
        t -= (r.point - grains_.pos[i]).cross(r.force);
        note(r.volume / grainVolume_[i], p);
      }
    }
    grains_.force[i] = f;
    grains_.torque[i] = t;
  }
  tallies_[static_cast<std::size_t>(omp_get_thread_num())] = tally;
#pragma omp master
  tallyTeam_ = static_cast<std::size_t>(omp_get_num_threads());
}

void World::finishAccumulation() {
  const std::size_t np = grainPairs_.size();
  wire_.contactForce.setZero();
  for (std::size_t p = 0; p < largePairs_.size(); ++p)
    if (largeTouch_[p] && pieces_[largePairs_[p].b].kind == PieceKind::Wire)
      wire_.contactForce += largeResults_[p].force;
  std::size_t contacts = 0;
  double worst = 0.0;
  std::size_t worstIndex = 0;
  for (std::size_t k = 0; k < tallyTeam_; ++k) {
    const Tally& t = tallies_[k];
    contacts += t.contacts;
    stats_.overlapWarnings += t.warnings;
    stats_.separationTests += t.tests;
    stats_.separationSkips += t.skips;
    stats_.exactContacts += t.exact;
    stats_.carriedContacts += t.carried;
    if (t.worst > worst || (t.worst == worst && t.worst > 0.0 && t.worstIndex < worstIndex)) {
      worst = t.worst;
      worstIndex = t.worstIndex;
    }
  }
  contacts += wireIngotContacts();
  stats_.contacts = contacts;
  // The force errors of the carried contacts, in pair order.
  for (std::size_t p = 0; p < grainCheck_.size(); ++p)
    if (grainTouch_[p] && grainCheck_[p] >= 0.0) stats_.carriedForceError.add(grainCheck_[p]);
  for (std::size_t p = 0; p < largeCheck_.size(); ++p)
    if (largeTouch_[p] && largeCheck_[p] >= 0.0) stats_.carriedForceError.add(largeCheck_[p]);
  stats_.maxOverlapFraction = worst;
  if (worst > params_.overlapAbortFraction) {
    const bool worstLarge = worstIndex >= np;
    std::ostringstream msg;
    const PairState& ps = worstLarge ? largePairs_[worstIndex - np] : grainPairs_[worstIndex];
    msg << "blow-up at DEM step " << stats_.steps << " (t = " << time_ << " s): grain "
        << grains_.id[ps.a] << " overlaps ";
    if (worstLarge) {
      const Piece& pc = pieces_[ps.b];
      msg << (pc.kind == PieceKind::Wire ? "the wire" : "ingot partition ")
          << (pc.kind == PieceKind::Wire ? "" : std::to_string(pc.partition + 1));
    } else {
      msg << "grain " << grains_.id[ps.b];
    }
    msg << " by " << 100.0 * worst << " % of its volume (limit "
        << 100.0 * params_.overlapAbortFraction << " %); the time step " << params_.dt
        << " s is too large for these forces";
    throw SimulationError(msg.str());
  }
}

std::size_t World::wireIngotContacts() {
  // Wire against ingot elements: a plain contact (no removal, MODEL.md), normal
  // force and damping only: the wire's axial motion is prescribed and its lateral sliding
  // is resisted by its damping, so it is frictionless (tangential model "none", always).
  wireIngotForce_.setZero();
  wireIngotNormal_.assign(pieces_.size(), 0.0);  // no allocation once sized
  if (!wire_.free) return 0;
  std::size_t touching = 0;
  const Vec2 wc(wire_.position.x(), wire_.position.y());
  for (std::size_t w = 0; w < pieces_.size(); ++w) {
    if (pieces_[w].kind != PieceKind::Wire) continue;
    const Pose pw = piecePose(w);
    const geom::ConvexPolyhedron& sw = shapes_[pieces_[w].shape];
    for (std::size_t k = 0; k < pieces_.size(); ++k) {
      const Piece& pk = pieces_[k];
      if (pk.kind != PieceKind::Ingot) continue;
      const LargeBody& box = largeBoxes_[k];
      const double dx = std::max({box.aabbMin.x() - wc.x(), 0.0, wc.x() - box.aabbMax.x()});
      const double dy = std::max({box.aabbMin.y() - wc.y(), 0.0, wc.y() - box.aabbMax.y()});
      if (dx * dx + dy * dy > wireRadius_ * wireRadius_) continue;
      const geom::ConvexPolyhedron& sk = shapes_[pk.shape];
      const geom::ContactGeometry g = geom::intersect(sw, pw, sk, pk.pose);
      if (!g.overlapping || g.volume <= 0.0 || g.area <= 0.0) continue;
      ++touching;
      const double lc = std::min(0.5 * sw.equivalentDiameter(), 0.5 * sk.equivalentDiameter());
      const PairProperties& pp = params_.pairs(pieces_[w].material, pk.material);
      const ContactModel model{params_.normalLaw, params_.damping, TangentialModel::None};
      Vec3 spring = Vec3::Zero();
      Vec3 vRel = -wire_.velocity;  // ingot minus wire
      vRel.z() = 0.0;
      const ContactForce f = contactForce(g, vRel, pp, model, lc, wire_.mass, params_.dt, spring);
      wireIngotForce_ -= f.onB;  // the wire is body A
      wireIngotNormal_[k] += f.elastic;
    }
  }
  wire_.contactForce += wireIngotForce_;
  return touching;
}

}  // namespace kerf::dem
