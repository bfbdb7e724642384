#include "kerf/saw/process.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "kerf/saw/inflow.hpp"
#include "kerf/saw/inflow_fill.hpp"

namespace kerf::saw {

SawingProcess::SawingProcess(const Config& config)
    : config_(config),
      params_(config),
      removal_(params_.removal),
      rng_(params_.seed),
      detector_(removal_.criticalForce, removal_.releaseForce) {
  world_ = std::make_unique<dem::World>(params_.world);
  slurry_ = std::make_unique<slurry::SlurryField>(params_.slurry);
  world_->setFluid(slurry_.get());

  profile_ = IngotProfile::initialKerf(Vec2::Zero(), params_.wireRadius, params_.initialGap,
                                       params_.flankPartitions, params_.frontPartitions,
                                       params_.initialSideGap);
  initialProfile_ = profile_;
  const auto np = static_cast<std::size_t>(profile_.partitionCount());
  arcStart_.assign(np + 1, 0.0);
  wireImpulse_.assign(np, 0.0);
  sumV0_.assign(np, 0.0);
  stepMaxForce_.assign(np, 0.0);
  stepEvents_.assign(np, 0);

  // The shapes in this order: grains, wire, ingot elements; then the grains are placed
  // (the gap test needs the wire and the ingot).
  double maxRadius = 0.0;
  templates_ = drawGrains(params_.grains, rng_, *world_, setup_, maxRadius);
  zMargin_ = 2.0 * maxRadius + params_.world.skin;
  addWire(params_, zMargin_, *world_, setup_);
  ingot_.build(profile_, params_, zMargin_, *world_);
  placeInitialGrains(*world_, profile_, params_, templates_, rng_, setup_);
  slurry_->assignDragCoefficients(world_->grains());

  setup_.gapVolume = gapVolume(profile_, params_);
  setup_.initialVolumeFraction = (setup_.sicVolume + setup_.debrisVolume) / setup_.gapVolume;
  {
    // grains.inflow_fill's target, from the initial placement (recomputed on resume, as the
    // constructor places the grains before a checkpoint replaces them).
    const dem::WireState& w = world_->wire();
    const SectorFill f =
        sectorFill(profile_.vertices(), Vec2(w.position.x(), w.position.y()), params_.wireRadius,
                   params_.periodLength, world_->grains(), params_.inflowSectors);
    double gap = 0.0, grains = 0.0;
    for (std::size_t k = 0; k < f.gap.size(); ++k) {
      gap += f.gap[k];
      grains += f.grains[k];
    }
    setup_.inflowVolumeFraction = gap > 0.0 ? grains / gap : 0.0;
  }
  chooseTimeStep(*world_, params_, setup_);
  world_->setTimeStep(setup_.timeStep);
  forceSamples_.reserve(static_cast<std::size_t>(params_.forceSamples));
}

void SawingProcess::startPeriod() {
  const auto& w = world_->wire();
  slurry_->setProfile(profile_.vertices(), Vec2(w.position.x(), w.position.y()));
  world_->prepare();
}

IngotProfile SawingProcess::crackProfile(std::span<const double> maxForce) const {
  std::vector<double> depth(maxForce.size());
  for (std::size_t k = 0; k < maxForce.size(); ++k)
    depth[k] = maxForce[k] > 0.0 ? removal_.crackDepth(maxForce[k]) : 0.0;
  return movedCopy(depth);
}

IngotProfile SawingProcess::movedCopy(std::span<const double> du) const {
  const dem::WireState& w = world_->wire();
  return params_.update == ProfileUpdate::Radial
             ? profile_.moveRadialFromCopy(du, Vec2(w.position.x(), w.position.y()))
             : profile_.offsetCopy(du);
}

void SawingProcess::advanceDem(int n) {
  if (!benchPrepared_) startPeriod();
  benchPrepared_ = true;
  for (int s = 0; s < n; ++s) world_->step();
}

const StepRecord& SawingProcess::runStep() {
  const auto wall0 = std::chrono::steady_clock::now();
  const int step = stepsDone() + 1;
  startPeriod();
  detector_.clearEvents();
  detector_.setStep(step);
  forceSamples_.clear();
  const int n = setup_.demStepsPerPeriod;
  const int sampleStride = std::max(1, n / 400);
  PeriodSums sums;
  std::fill(wireImpulse_.begin(), wireImpulse_.end(), 0.0);
  for (int s = 0; s < n; ++s) {
    if (cancel_ != nullptr && (s & 63) == 0 && cancel_->load(std::memory_order_relaxed))
      throw Interrupted();
    world_->step();
    collectIngotContacts((s % sampleStride) == 0, sums);
    if (demObserver_ && (s + 1) % demObserverEvery_ == 0 && s + 1 < n) demObserver_(s + 1, n);
  }
  demSteps_ += static_cast<std::uint64_t>(n);
  // Events still open run on into the next period (MODEL.md 2): no closeAll here, so the
  // removal does not depend on where the period ends.

  StepRecord rec;
  rec.step = step;
  rec.time = world_->time();
  rec.wireLoadShare = setup_.lappingForce > 0.0 ? sums.wireLoad / n / setup_.lappingForce : 0.0;
  rec.grainImpulse = sums.grainImpulse;
  endPeriod(rec);
  rec.demSteps = demSteps_;
  rec.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  steps_.push_back(rec);
  return steps_.back();
}

void SawingProcess::collectIngotContacts(bool sample, PeriodSums& sums) {
  // Read-only, through a const World: its mutable views would forget the separations the
  // narrow phase proved (World::grains()), once per DEM step.
  const dem::World& world = *world_;
  const auto& pieces = world.pieces();
  const auto verts = profile_.vertices();
  const double dt = world.params().dt;
  detector_.beginSample(world.time());
  const auto pairs = world.largePairs();
  const auto results = world.largeResults();
  const auto touching = world.largeTouching();
  const auto& ids = world.grains().id;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if (!touching[p]) continue;
    const dem::Piece& pc = pieces[pairs[p].b];
    if (pc.kind != dem::PieceKind::Ingot) continue;
    // The event force (MODEL.md 2): the elastic normal force, without the dashpot.
    const double f =
        params_.eventForce == EventForce::Elastic ? results[p].elastic : results[p].normal;
    // Where along the partition it acts (for the footprint): the contact point projected
    // onto the partition's segment.
    const Vec2 a = verts[pc.partition], b = verts[pc.partition + 1];
    const Vec2 ab = b - a;
    const double l2 = ab.squaredNorm();
    const Vec2 q(results[p].point.x(), results[p].point.y());
    const double along = l2 > 0.0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.5;
    detector_.addForce(ids[pairs[p].a], pc.partition, f, along);
    sums.grainImpulse += results[p].elastic * dt;
    if (sample && forceSamples_.size() < forceSamples_.capacity())
      forceSamples_.push_back({world_->time(), ids[pairs[p].a], pc.partition, f});
  }
  detector_.endSample();
  const Vec3& fw = world_->wireIngotForce();
  sums.wireLoad += std::hypot(fw.x(), fw.y());
  if (fw.x() != 0.0 || fw.y() != 0.0) {
    const auto wn = world_->wireIngotNormal();
    for (std::size_t k = 0; k < wn.size(); ++k)
      if (wn[k] > 0.0) wireImpulse_[static_cast<std::size_t>(pieces[k].partition)] += wn[k] * dt;
  }
}

void SawingProcess::endPeriod(StepRecord& rec) {
  computeStepRemoval(rec);
  std::vector<PartitionRecord> parts = partitionRecords();
  rec.events = static_cast<int>(detector_.events().size());
  rec.maxRate = removalStep_.maxRate;
  rec.scale = removalStep_.scale;
  rec.moved = removalStep_.moved;
  rec.contacts = world_->stats().contacts;
  moveProfileAndRecentre(rec);
  removeLostGrains(rec);
  rec.wireGap = profile_.distanceTo(Vec2(world_->wire().position.x(), 0.0)) - params_.wireRadius;
  rec.kerfWidth = profile_.kerfWidth();
  rec.crackWidth = crackProfile(stepMaxForce_).kerfWidth();
  partitions_.push_back(std::move(parts));
}

void SawingProcess::computeStepRemoval(StepRecord& rec) {
  const int np = profile_.partitionCount();
  std::fill(sumV0_.begin(), sumV0_.end(), 0.0);
  std::fill(stepMaxForce_.begin(), stepMaxForce_.end(), 0.0);
  std::fill(stepEvents_.begin(), stepEvents_.end(), 0);
  for (int k = 0; k < np; ++k) arcStart_[k + 1] = arcStart_[k] + profile_.length(k);
  for (const RemovalEvent& e : detector_.events()) {
    depositEvent(e, removal_.removedVolume(e.maxForce));
    stepMaxForce_[e.partition] = std::max(stepMaxForce_[e.partition], e.maxForce);
    ++stepEvents_[e.partition];
  }
  rec.removedVolume = 0.0;
  for (int k = 0; k < np; ++k) rec.removedVolume += sumV0_[k];
  // The wire-ingot contact (wire.ingot_removal = "preston", choice; docs/MODEL.md): it
  // stands for the fines and film a real wire never stops dragging between itself and the
  // ingot, and removes per unit of normal impulse what the resolved grains have removed per
  // unit of theirs over the run so far (Preston: volume ~ load x sliding distance, the
  // coefficient calibrated in the same run, so it carries no free parameter).
  rec.wireRemovedVolume = 0.0;
  if (params_.wireRemoval == WireRemoval::Preston) {
    double v = rec.removedVolume, impulse = rec.grainImpulse;
    for (const StepRecord& s : steps_) {
      v += s.removedVolume;
      impulse += s.grainImpulse;
    }
    const double perImpulse = impulse > 0.0 ? v / impulse : 0.0;  // [m^3 / (N s)]
    for (int k = 0; k < np; ++k) {
      const double vw = perImpulse * wireImpulse_[k];
      sumV0_[k] += vw;
      rec.wireRemovedVolume += vw;
    }
  }
  computeRemoval(sumV0_, ingot_.areas(), params_.period, params_.maxDepth, removalStep_);
  // Rate memory (removal.rate_memory_steps, docs/MODEL.md 2): the depths from the mean rate
  // of this step and the ones before it; the records keep this step's own rates.
  if (params_.rateMemorySteps > 1) {
    rememberedRates(removalStep_.rate, partitions_, params_.rateMemorySteps, memoryRate_);
    depthsFromRates(memoryRate_, params_.period, params_.maxDepth, removalStep_);
  }
}

std::vector<PartitionRecord> SawingProcess::partitionRecords() const {
  std::vector<PartitionRecord> parts(static_cast<std::size_t>(profile_.partitionCount()));
  for (std::size_t k = 0; k < parts.size(); ++k) {
    parts[k].rate = removalStep_.rate[k];
    parts[k].depth = removalStep_.depth[k];
    parts[k].events = stepEvents_[k];
    parts[k].maxForce = stepMaxForce_[k];
    parts[k].crackDepth = stepMaxForce_[k] > 0.0 ? removal_.crackDepth(stepMaxForce_[k]) : 0.0;
  }
  return parts;
}

void SawingProcess::moveProfileAndRecentre(StepRecord& rec) {
  dem::WireState& w = world_->wire();
  // Move the profile (eq. 6).
  if (removalStep_.moved) {
    if (params_.update == ProfileUpdate::Radial)
      // Radially from the wire's centre (MODEL.md 2: the partitions lie "in the
      // circumferential direction of the wire").
      profile_.moveRadialFrom(removalStep_.depth, Vec2(w.position.x(), w.position.y()));
    else
      profile_.offset(removalStep_.depth);
  }
  // Re-centre y on the wire (MODEL.md 4); the feed is accumulated separately.
  rec.wireX = w.position.x();
  rec.wireY = w.position.y();
  const double dy = w.position.y();
  feed_ += dy;
  w.position.y() = 0.0;
  for (Vec3& p : world_->grains().pos) p.y() -= dy;
  profile_.translate(Vec2(0.0, -dy));
  // The profile's window (ingot.remesh = "window", docs/MODEL.md 2): resampled on the mesh
  // attached to the wire's centre, now at (x, 0), with flanks the initial R0 long.
  if (params_.remesh == Remesh::Window)
    profile_.remeshWindow(Vec2(w.position.x(), 0.0), params_.wireRadius + params_.initialGap);
  // The ingot elements from the moved and translated profile: one rebuild per step.
  ingot_.rebuild(profile_, *world_);
  rec.feed = feed_;
}

void SawingProcess::depositEvent(const RemovalEvent& e, double v0) {
  depositFootprint(arcStart_, e.partition, e.along,
                   params_.footprintDiameters * templates_[e.grain].dEq, v0, sumV0_);
}

void SawingProcess::removeLostGrains(StepRecord& rec) {
  // Grains that left through the open flank ends, or fell further behind the wire than
  // grains.zone_behind_wire_um, or escaped the ingot, are removed and counted (MODEL.md
  // 5); with grains.replenish they are put back into the gap.
  dem::GrainStore& g = world_->grains();
  const auto v = profile_.vertices();
  const double yEnd = zoneEndY(profile_, world_->wire().position.y(), params_.zoneBehindWire);
  double xmin = v[0].x(), xmax = v[0].x(), ymax = v[0].y();
  for (const Vec2& p : v) {
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    ymax = std::max(ymax, p.y());
  }
  const double t = params_.ingotThickness;
  std::vector<std::uint8_t> keep(g.size(), 1);
  std::vector<std::size_t> lost;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Vec3& p = g.pos[i];
    const bool out =
        p.y() < yEnd - g.radius[i] || p.x() < xmin - t || p.x() > xmax + t || p.y() > ymax + t;
    if (out) {
      keep[i] = 0;
      lost.push_back(g.id[i]);
    }
  }
  if (params_.replenish) pending_.insert(pending_.end(), lost.begin(), lost.end());
  // grains.renewal_fraction (docs/MODEL.md 5): of the grains that stay, this many, drawn
  // at random (a partial Fisher-Yates over their indices), leave with the slurry and are
  // put back below, in the order drawn.
  std::vector<std::size_t> stay;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (keep[i] != 0) stay.push_back(i);
  const auto renew = static_cast<std::size_t>(
      std::llround(params_.renewalFraction * static_cast<double>(stay.size())));
  for (std::size_t k = 0; k < renew; ++k) {
    const std::size_t j = k + static_cast<std::size_t>(rng_.uniform() * double(stay.size() - k));
    std::swap(stay[k], stay[j]);  // uniform() < 1, so j < stay.size()
    keep[stay[k]] = 0;
    pending_.push_back(g.id[stay[k]]);
  }
  if (!lost.empty() || renew > 0) {
    grainsLost_ += static_cast<int>(lost.size());
    const std::vector<int> map = g.compact(keep);
    world_->remapGrains(map);
  }
  if (params_.inflowFill) fillFromBehind();
  if (!pending_.empty()) {
    // Re-insert what has left (this step's and earlier steps' that did not fit then);
    // a grain that finds no free spot waits for the next step.
    std::vector<std::size_t> waiting;
    placeGrains(*world_, profile_, params_, templates_, pending_, rng_, &waiting);
    slurry_->assignDragCoefficients(g);
    pending_ = std::move(waiting);
  }
  rec.grainsLost = grainsLost_;
  rec.grainsInZone = static_cast<int>(g.size());
}

void SawingProcess::fillFromBehind() {
  const InflowFill f = fillAhead(*world_, profile_, params_, templates_,
                                 setup_.inflowVolumeFraction, pending_, rng_);
  grainsLost_ += f.movedFromBehind;  // they left with the slurry; the same grains enter ahead
  if (f.placedAhead > 0) slurry_->assignDragCoefficients(world_->grains());
}

bool SawingProcess::converged() const {
  return kerfStationary(params_, steps_, partitions_);
}

bool SawingProcess::finished() const {
  return converged() || stepsDone() >= params_.stop.maxSteps;
}

Results SawingProcess::results() const {
  const dem::GrainStore& g = world_->grains();
  std::vector<Vec3> axes;
  std::vector<std::uint8_t> classes;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.material[i] != dem::kSiliconCarbide) continue;
    axes.push_back(g.rot[i] * Vec3::UnitX());  // smallest principal moment: the long axis
    classes.push_back(g.shapeClass[i]);
  }
  return evaluateRun(params_, steps_, partitions_, profile_, axes, classes, grainsLost_);
}

}  // namespace kerf::saw
