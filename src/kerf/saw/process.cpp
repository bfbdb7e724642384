#include "kerf/saw/process.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "kerf/analysis/stationarity.hpp"
#include "kerf/dem/contact_law.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace kerf::saw {
namespace {
constexpr double kUm = 1e-6;
// Gap kept between a placed grain's bounding sphere and the walls: more than the sag of
// the front chords (R0 (1 - cos(pi/50)) ~ 0.2 um for the paper's kerf).
constexpr double kPlacementMargin = 0.3e-6;

// Inside the kerf: the polygon of the profile closed by its bottom chord.
bool insideKerf(const Vec2& p, std::span<const Vec2> v) {
  bool inside = false;
  const std::size_t n = v.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    if (((v[i].y() > p.y()) != (v[j].y() > p.y())) &&
        (p.x() < (v[j].x() - v[i].x()) * (p.y() - v[i].y()) / (v[j].y() - v[i].y()) + v[i].x()))
      inside = !inside;
  }
  return inside;
}

double polygonArea(std::span<const Vec2> v) {
  double a = 0.0;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
    a += v[j].x() * v[i].y() - v[i].x() * v[j].y();
  return 0.5 * std::abs(a);
}

double maxEffectiveModulus(int material, const dem::PairTable& t) {
  double e = 0.0;
  for (int m = 0; m < dem::kMaterialCount; ++m) e = std::max(e, t(material, m).effectiveModulus);
  return e;
}
}  // namespace

SawingProcess::SawingProcess(const Config& config, int threads)
    : config_(config),
      removal_(config.removal),
      rng_(config.grains.seed),
      detector_(removal_.criticalForce, removal_.releaseForce) {
#ifdef _OPENMP
  if (threads > 0) omp_set_num_threads(threads);
#else
  (void)threads;
#endif
  const double L = config_.domain.length_mm * 1e-3;
  const double rw = 0.5 * config_.wire.diameter_um * kUm;
  dem::WorldParams wp;
  wp.periodLength = L;
  wp.skin = config_.contact.skin_um * kUm;
  wp.overlapAbortFraction = config_.contact.overlap_abort_fraction;
  wp.pairs = dem::PairTable(config_.contact.stiffness_scale, config_.contact.friction,
                            config_.contact.restitution);
  wp.normalLaw = dem::parseNormalLaw(config_.contact.law);
  wp.damping = dem::parseDampingModel(config_.contact.damping);
  wp.tangential = dem::parseTangentialModel(config_.contact.tangential);
  radialUpdate_ = config_.ingot.update != "normal";
  elasticEventForce_ = config_.removal.event_force != "total";
  prestonWire_ = config_.wire.ingot_removal == "preston";
  world_ = std::make_unique<dem::World>(wp);

  slurry::SlurryParams sp;
  sp.viscosity = config_.slurry.viscosity_Pa_s;
  sp.wireRadius = rw;
  sp.literalShearTorque = config_.slurry.literal_shear_torque;
  slurry_ = std::make_unique<slurry::SlurryField>(sp);
  world_->setFluid(slurry_.get());

  profile_ =
      IngotProfile::initialKerf(Vec2::Zero(), rw, config_.ingot.initial_gap_um * kUm,
                                config_.ingot.flank_partitions, config_.ingot.front_partitions);
  initialProfile_ = profile_;
  const int np = profile_.partitionCount();
  area_.resize(np);
  arcStart_.assign(static_cast<std::size_t>(np) + 1, 0.0);
  wireImpulse_.assign(static_cast<std::size_t>(np), 0.0);
  sumV0_.assign(np, 0.0);
  stepMaxForce_.assign(np, 0.0);
  stepEvents_.assign(np, 0);

  buildGrains();

  // The wire (MODEL.md 2.2): one prism spanning the period (it is invariant along z).
  const double wireHalf = 0.5 * L + zMargin_;
  const std::uint32_t wireShape =
      world_->addShape(geom::ConvexPolyhedron::prism(config_.wire.sides, rw, wireHalf));
  dem::Piece wirePiece;
  wirePiece.shape = wireShape;
  wirePiece.material = dem::kSteel;
  wirePiece.kind = dem::PieceKind::Wire;
  wirePiece.pose.position = Vec3::Zero();  // relative to the wire centre (z = L/2)
  wirePiece.spansZ = true;
  world_->pieces().push_back(wirePiece);
  dem::WireState& w = world_->wire();
  w.mass = dem::kMaterials[dem::kSteel].density * M_PI * rw * rw * L;
  w.damping = w.mass / config_.wire.damping_time_s;
  w.position = Vec3(0, 0, 0.5 * L);
  w.velocity = Vec3(0, 0, config_.wire.speed_m_s);
  // F_L = p d_w L towards the front (+y).
  w.appliedForce = Vec3(0, config_.wire.pressure_MPa * 1e6 * config_.wire.diameter_um * kUm * L, 0);
  setup_.wireMass = w.mass;
  setup_.lappingForce = w.appliedForce.y();

  elementsAlongWire_ = config_.ingot.elements_along_wire;
  buildIngotPieces(true);

  // Place the grains (needs the ingot for the gap test).
  // Random order first (each grain's spot is independent of its size); where that jams
  // before all grains fit, start again from the same random state with the largest grains
  // first, which packs far denser (the small ones fill the holes between the large).
  std::vector<std::size_t> all(templates_.size());
  std::iota(all.begin(), all.end(), 0);
  const auto rngStart = rng_.state();
  std::size_t placed = placeGrains(all);
  if (placed < all.size()) {
    world_->grains().compact(std::vector<std::uint8_t>(world_->grains().size(), 0));
    rng_.setState(rngStart);
    std::stable_sort(all.begin(), all.end(), [this](std::size_t a, std::size_t b) {
      return templates_[a].dEq > templates_[b].dEq;
    });
    setup_.placement = "largest first";
    placed = placeGrains(all);
  }
  if (placed < all.size())
    throw std::runtime_error(
        "could not place grain " + std::to_string(placed + 1) + " of " +
        std::to_string(all.size()) +
        " without overlap in the initial gap, even largest first: too many grains for "
        "ingot.initial_gap_um / domain.length_mm (a wider gap or fewer grains)");

  // Gap volume: kerf polygon minus the wire cross-section, times L.
  const double wireArea =
      0.5 * config_.wire.sides * rw * rw * std::sin(2 * M_PI / config_.wire.sides);
  setup_.gapVolume = (polygonArea(profile_.vertices()) - wireArea) * L;
  setup_.initialVolumeFraction = (setup_.sicVolume + setup_.debrisVolume) / setup_.gapVolume;

  // Time step (MODEL.md 3): C min sqrt(m / k_ref) with the law's reference stiffness
  // (E* L_c for the volumetric law), or set; a whole number per period.
  const dem::GrainStore& g = world_->grains();
  double dt = config_.contact.dt_s;
  if (dt <= 0.0) {
    dt = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < g.size(); ++i)
      dt = std::min(dt, dem::contactTimeStep(wp.normalLaw, g.mass[i],
                                             maxEffectiveModulus(g.material[i], wp.pairs), g.lc[i],
                                             config_.contact.dt_safety));
  }
  const double period = config_.process.period_us * kUm;
  // Checked before the conversion to int (which overflowed into nonsense step counts).
  const double perPeriod = period / dt;
  if (!(dt > 0.0) || !std::isfinite(dt) || !(perPeriod <= kMaxDemStepsPerPeriod)) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "the DEM time step dt = %.3g s (%s, contact.stiffness_scale = %.3g) gives "
                  "%.3g DEM steps per process step of process.period_us = %.6g; allowed: a "
                  "finite dt > 0 and at most %.0e DEM steps per process step (dt ~ "
                  "1/sqrt(contact.stiffness_scale); or set contact.dt_s)",
                  dt, config_.contact.dt_s > 0.0 ? "contact.dt_s" : "from contact.dt_safety",
                  config_.contact.stiffness_scale, perPeriod, config_.process.period_us,
                  kMaxDemStepsPerPeriod);
    throw SetupError(buf);
  }
  setup_.demStepsPerPeriod = std::max(1, static_cast<int>(std::ceil(perPeriod - 1e-9)));
  setup_.timeStep = period / setup_.demStepsPerPeriod;
  world_->setTimeStep(setup_.timeStep);
  forceSamples_.reserve(static_cast<std::size_t>(config_.output.force_samples));
}

void SawingProcess::buildGrains() {
  const geom::GritSpec* spec = geom::findGrit(config_.grains.grit);
  if (spec == nullptr) throw std::runtime_error("unknown grit '" + config_.grains.grit + "'");
  const auto mode = geom::parseShapeMode(config_.grains.shape);
  if (!mode) throw std::runtime_error("unknown grain shape '" + config_.grains.shape + "'");
  geom::ShapeParams shp;
  shp.cuts = config_.grains.cuts;
  shp.cutDepthNormal = config_.grains.cut_depth_normal;
  shp.cutDepthElongated = config_.grains.cut_depth_elongated;
  geom::GritDistribution sic(*spec);
  if (config_.grains.min_diameter_um > 0.0) sic.setLowerBound(config_.grains.min_diameter_um * kUm);
  geom::GritDistribution debris(*spec, config_.grains.debris_d50_ratio);
  if (config_.grains.debris_min_diameter_um > 0.0)
    debris.setLowerBound(config_.grains.debris_min_diameter_um * kUm);

  dem::GrainStore& g = world_->grains();
  double maxRadius = 0.0;
  auto add = [&](geom::Grain grain, std::uint8_t material) {
    const double rho = dem::kMaterials[material].density;
    const auto& mp = grain.shape.massProperties();
    GrainTemplate t;
    t.material = material;
    t.shapeClass = static_cast<std::uint8_t>(grain.shapeClass);
    t.dEq = grain.dEq;
    const double radius = grain.shape.circumradius();
    maxRadius = std::max(maxRadius, radius);
    const Vec3 inertia = rho * mp.principalMoments;
    const double mass = rho * mp.volume;
    (material == dem::kSiliconCarbide ? setup_.sicVolume : setup_.debrisVolume) += mp.volume;
    t.shape = world_->addShape(std::move(grain.shape));
    templates_.push_back(t);
    (void)inertia;
    (void)mass;
  };
  for (int i = 0; i < config_.grains.count; ++i)
    add(geom::drawGrain(*mode, sic, shp, rng_), dem::kSiliconCarbide);
  setup_.sicGrains = config_.grains.count;
  const double debrisTarget = config_.grains.debris_volume_fraction * setup_.sicVolume;
  while (setup_.debrisVolume < debrisTarget) {
    add(geom::drawGrain(geom::ShapeMode::Normal, debris, shp, rng_), dem::kSilicon);
    ++setup_.debrisGrains;
  }
  g.reserve(templates_.size());
  zMargin_ = 2.0 * maxRadius + config_.contact.skin_um * kUm;
}

bool SawingProcess::fitsInGap(const Vec3& p, double radius) const {
  // Cheap reject on the centre, then every vertex must lie in the gap (the grain is
  // small against the kerf's curvature, so its vertices decide; kPlacementMargin covers
  // the chords' sag).
  const Vec2 q(p.x(), p.y());
  const Vec2 c(world_->wire().position.x(), world_->wire().position.y());
  const double rw = 0.5 * config_.wire.diameter_um * kUm;
  if ((q - c).norm() < rw) return false;
  const auto v = profile_.vertices();
  if (!insideKerf(q, v)) return false;
  (void)radius;
  return true;
}

double SawingProcess::zoneEndY() const {
  const auto v = profile_.vertices();
  const double flankEnd = std::max(v.front().y(), v.back().y());
  const double behind = config_.grains.zone_behind_wire_um * kUm;
  if (behind <= 0.0) return flankEnd;
  return std::max(flankEnd, world_->wire().position.y() - behind);
}

static bool vertexInGap(const Vec2& q, const Vec2& wireCentre, double wireRadius,
                        std::span<const Vec2> v, double zoneEnd) {
  if ((q - wireCentre).norm() < wireRadius + kPlacementMargin) return false;
  if (!insideKerf(q, v)) return false;
  if (q.y() < zoneEnd + kPlacementMargin) return false;
  for (std::size_t k = 0; k + 1 < v.size(); ++k)
    if (pointSegmentDistance(q, v[k], v[k + 1]) < kPlacementMargin) return false;
  return true;
}

std::size_t SawingProcess::placeGrains(std::span<const std::size_t> which,
                                       std::vector<std::size_t>* unplaced) {
  // Random sequential addition with bounding spheres: no overlap of the polyhedra.
  dem::GrainStore& g = world_->grains();
  const double L = config_.domain.length_mm * 1e-3;
  const auto v = profile_.vertices();
  double xmin = v[0].x(), xmax = v[0].x(), ymin = v[0].y(), ymax = v[0].y();
  for (const Vec2& p : v) {
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  const double zoneEnd = zoneEndY();
  ymin = std::max(ymin, zoneEnd);
  const int maxTries = 20000;
  std::size_t count = 0;
  for (std::size_t t : which) {
    const GrainTemplate& tp = templates_[t];
    const geom::ConvexPolyhedron& shape = world_->shapes()[tp.shape];
    const double r = shape.circumradius();
    bool placed = false;
    const Vec2 wc(world_->wire().position.x(), world_->wire().position.y());
    const double rw = 0.5 * config_.wire.diameter_um * kUm;
    Quat rot = Quat::Identity();
    Vec3 p = Vec3::Zero();
    for (int attempt = 0; attempt < maxTries && !placed; ++attempt) {
      p = Vec3(rng_.uniform(xmin, xmax), rng_.uniform(ymin, ymax), rng_.uniform(0.0, L));
      if (!fitsInGap(p, r)) continue;
      rot = rng_.rotation();
      bool inside = true;
      for (const Vec3& vb : shape.vertices()) {
        const Vec3 vw = rot * vb + p;
        if (!vertexInGap(Vec2(vw.x(), vw.y()), wc, rw, v, zoneEnd)) {
          inside = false;
          break;
        }
      }
      if (!inside) continue;
      // No overlap with the grains placed so far: bounding spheres first, then exact.
      bool clear = true;
      const Pose pose{p, rot};
      for (std::size_t j = 0; j < g.size() && clear; ++j) {
        Vec3 d = g.pos[j] - p;
        const double shift = L * std::round(d.z() / L);
        d.z() -= shift;
        if (d.norm() >= g.radius[j] + r + kPlacementMargin) continue;
        Pose other{g.pos[j], g.rot[j]};
        other.position.z() -= shift;
        const geom::ContactGeometry cg =
            geom::intersect(shape, pose, world_->shapes()[g.shape[j]], other);
        if (cg.overlapping && cg.volume > 0.0) clear = false;
        // Keep a thin gap: grow the candidate slightly and test again (cheap, rare).
        if (clear) {
          const geom::ConvexPolyhedron grown = shape.scaled(1.0 + kPlacementMargin / r);
          const geom::ContactGeometry cg2 =
              geom::intersect(grown, pose, world_->shapes()[g.shape[j]], other);
          if (cg2.overlapping && cg2.volume > 0.0) clear = false;
        }
      }
      if (!clear) continue;
      const double rho = dem::kMaterials[tp.material].density;
      const auto& mp = shape.massProperties();
      g.add(static_cast<std::uint32_t>(t), tp.shape, tp.material, tp.shapeClass, rho * mp.volume,
            r, 0.5 * tp.dEq, rho * mp.principalMoments, p, rot);
      placed = true;
    }
    if (!placed) {
      if (unplaced == nullptr) break;  // initial placement: the caller decides
      unplaced->push_back(t);          // re-insertion: the others still get their turn
      continue;
    }
    ++count;
  }
  slurry_->assignDragCoefficients(g);
  return count;
}

void SawingProcess::buildIngotPieces(bool firstTime) {
  const double L = config_.domain.length_mm * 1e-3;
  const double thickness = config_.ingot.thickness_um * kUm;
  const int np = profile_.partitionCount();
  if (firstTime) ingotPieceFirst_.resize(np);
  for (int k = 0; k < np; ++k) {
    const auto quad = profile_.element(k, thickness);
    area_[k] = profile_.length(k) * L;
    for (int e = 0; e < elementsAlongWire_; ++e) {
      const bool spans = elementsAlongWire_ == 1;
      const double z0 = spans ? -zMargin_ : L * e / elementsAlongWire_;
      const double z1 = spans ? L + zMargin_ : L * (e + 1) / elementsAlongWire_;
      auto shape = geom::ConvexPolyhedron::extrudedPolygon(quad, z0, z1);
      if (firstTime) {
        dem::Piece pc;
        pc.shape = world_->addShape(std::move(shape));
        pc.material = dem::kSilicon;
        pc.kind = dem::PieceKind::Ingot;
        pc.partition = k;
        pc.spansZ = spans;
        if (e == 0) ingotPieceFirst_[k] = static_cast<std::uint32_t>(world_->pieces().size());
        world_->pieces().push_back(pc);
      } else {
        world_->replaceShape(world_->pieces()[ingotPieceFirst_[k] + e].shape, std::move(shape));
      }
    }
  }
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
  return radialUpdate_ ? profile_.moveRadialFromCopy(du, Vec2(w.position.x(), w.position.y()))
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
  const auto& pieces = world_->pieces();
  const auto verts = profile_.vertices();
  double wireLoad = 0.0;  // sum over DEM steps of |F_xy| of the wire-ingot contact
  double grainImpulse = 0.0;
  const double dt = world_->params().dt;
  std::fill(wireImpulse_.begin(), wireImpulse_.end(), 0.0);
  for (int s = 0; s < n; ++s) {
    if (cancel_ != nullptr && (s & 63) == 0 && cancel_->load(std::memory_order_relaxed))
      throw Interrupted();
    world_->step();
    detector_.beginSample(world_->time());
    const auto pairs = world_->largePairs();
    const auto results = world_->largeResults();
    const auto& ids = world_->grains().id;
    const bool sample = (s % sampleStride) == 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      if (!results[p].touching) continue;
      const dem::Piece& pc = pieces[pairs[p].b];
      if (pc.kind != dem::PieceKind::Ingot) continue;
      // The event force (MODEL.md 5): the elastic normal force, without the dashpot.
      const double f = elasticEventForce_ ? results[p].elastic : results[p].normal;
      // Where along the partition it acts (for the footprint): the contact point projected
      // onto the partition's segment.
      const Vec2 a = verts[pc.partition], b = verts[pc.partition + 1];
      const Vec2 ab = b - a;
      const double l2 = ab.squaredNorm();
      const Vec2 q(results[p].point.x(), results[p].point.y());
      const double along = l2 > 0.0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.5;
      detector_.addForce(ids[pairs[p].a], pc.partition, f, along);
      grainImpulse += results[p].elastic * dt;
      if (sample && forceSamples_.size() < forceSamples_.capacity())
        forceSamples_.push_back({world_->time(), ids[pairs[p].a], pc.partition, f});
    }
    detector_.endSample();
    const Vec3& fw = world_->wireIngotForce();
    wireLoad += std::hypot(fw.x(), fw.y());
    if (fw.x() != 0.0 || fw.y() != 0.0) {
      const auto wn = world_->wireIngotNormal();
      for (std::size_t k = 0; k < wn.size(); ++k)
        if (wn[k] > 0.0) wireImpulse_[static_cast<std::size_t>(pieces[k].partition)] += wn[k] * dt;
    }
    if (demObserver_ && (s + 1) % demObserverEvery_ == 0 && s + 1 < n) demObserver_(s + 1, n);
  }
  demSteps_ += static_cast<std::uint64_t>(n);
  // Events still open run on into the next period (MODEL.md 5): no closeAll here, so the
  // removal does not depend on where the period ends.

  StepRecord rec;
  rec.step = step;
  rec.time = world_->time();
  rec.wireLoadShare = setup_.lappingForce > 0.0 ? wireLoad / n / setup_.lappingForce : 0.0;
  rec.grainImpulse = grainImpulse;
  endPeriod(rec);
  rec.demSteps = demSteps_;
  rec.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  steps_.push_back(rec);
  return steps_.back();
}

void SawingProcess::endPeriod(StepRecord& rec) {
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
  if (prestonWire_) {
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
  const double period = config_.process.period_us * kUm;
  computeRemoval(sumV0_, area_, period, config_.process.max_depth_um * kUm, removalStep_);

  std::vector<PartitionRecord> parts(np);
  for (int k = 0; k < np; ++k) {
    parts[k].rate = removalStep_.rate[k];
    parts[k].depth = removalStep_.depth[k];
    parts[k].events = stepEvents_[k];
    parts[k].maxForce = stepMaxForce_[k];
    parts[k].crackDepth = stepMaxForce_[k] > 0.0 ? removal_.crackDepth(stepMaxForce_[k]) : 0.0;
  }
  rec.events = static_cast<int>(detector_.events().size());
  rec.maxRate = removalStep_.maxRate;
  rec.scale = removalStep_.scale;
  rec.moved = removalStep_.moved;
  rec.contacts = world_->stats().contacts;

  // Move the profile (eq. 6) and rebuild the ingot elements from it.
  if (removalStep_.moved) {
    if (radialUpdate_)
      // Radially from the wire's centre (MODEL.md 5: the partitions lie "in the
      // circumferential direction of the wire").
      profile_.moveRadialFrom(removalStep_.depth,
                              Vec2(world_->wire().position.x(), world_->wire().position.y()));
    else
      profile_.offset(removalStep_.depth);
  }
  // Re-centre y on the wire (MODEL.md 1); the feed is accumulated separately.
  dem::WireState& w = world_->wire();
  rec.wireX = w.position.x();
  rec.wireY = w.position.y();
  const double dy = w.position.y();
  feed_ += dy;
  w.position.y() = 0.0;
  for (Vec3& p : world_->grains().pos) p.y() -= dy;
  profile_.translate(Vec2(0.0, -dy));
  buildIngotPieces(false);
  rec.feed = feed_;

  removeLostGrains(rec);
  rec.wireGap =
      profile_.distanceTo(Vec2(w.position.x(), 0.0)) - 0.5 * config_.wire.diameter_um * kUm;
  rec.kerfWidth = profile_.kerfWidth();
  rec.crackWidth = crackProfile(stepMaxForce_).kerfWidth();
  partitions_.push_back(std::move(parts));
}

void SawingProcess::depositEvent(const RemovalEvent& e, double v0) {
  depositFootprint(arcStart_, e.partition, e.along,
                   config_.removal.footprint_diameters * templates_[e.grain].dEq, v0, sumV0_);
}

void SawingProcess::removeLostGrains(StepRecord& rec) {
  // Grains that left through the open flank ends, or fell further behind the wire than
  // grains.zone_behind_wire_um, or escaped the ingot, are removed and counted (MODEL.md
  // 2.3); with grains.replenish they are put back into the gap.
  dem::GrainStore& g = world_->grains();
  const auto v = profile_.vertices();
  const double yEnd = zoneEndY();
  double xmin = v[0].x(), xmax = v[0].x(), ymax = v[0].y();
  for (const Vec2& p : v) {
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    ymax = std::max(ymax, p.y());
  }
  const double t = config_.ingot.thickness_um * kUm;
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
  if (!lost.empty()) {
    grainsLost_ += static_cast<int>(lost.size());
    const std::vector<int> map = g.compact(keep);
    world_->remapGrains(map);
    if (config_.grains.replenish) pending_.insert(pending_.end(), lost.begin(), lost.end());
  }
  if (!pending_.empty()) {
    // Re-insert what has left (this step's and earlier steps' that did not fit then);
    // a grain that finds no free spot waits for the next step.
    std::vector<std::size_t> waiting;
    placeGrains(pending_, &waiting);
    pending_ = std::move(waiting);
  }
  rec.grainsLost = grainsLost_;
  rec.grainsInZone = static_cast<int>(g.size());
}

bool wireOnIngot(const StepRecord& s) {
  return s.wireGap <= 0.0 || s.wireLoadShare > kWireBearingShare;
}

StopCheck stopCheck(const Config& config, const std::vector<StepRecord>& steps) {
  StopCheck out;
  const int window = config.process.window_steps;
  const int have = static_cast<int>(steps.size());
  if (have < std::max(window, config.process.min_steps)) {
    out.reason = "fewer steps than process.window_steps and process.min_steps";
    return out;
  }
  const std::size_t first = steps.size() - static_cast<std::size_t>(window);
  // A kerf that does not move is not a stationary sawing state: at least half of the
  // window's steps must have removed material (choice).
  int moved = 0, resting = 0;
  for (std::size_t i = first; i < steps.size(); ++i) {
    moved += steps[i].moved ? 1 : 0;
    resting += wireOnIngot(steps[i]) ? 1 : 0;
  }
  if (2 * moved < window) {
    out.reason = "the profile moved in fewer than half of the window's steps";
    return out;
  }
  std::vector<double> widths(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) widths[i] = steps[i].kerfWidth;
  if (!analysis::isStationary(widths, window, config.process.stationary_tolerance)) {
    out.reason = "the kerf width changed by more than process.stationary_tolerance over the window";
    return out;
  }
  // The wire resting on the ingot is not sawing, however constant the width (MODEL.md 6).
  if (resting > config.process.max_wire_contact_fraction * window) {
    out.reason =
        "the wire rested on the ingot (ended the step on it, or carried more than half "
        "the lapping load through it) in " +
        std::to_string(resting) + " of " + std::to_string(window) +
        " window steps (process.max_wire_contact_fraction)";
    return out;
  }
  // The front must advance with the wire: the wire moved forward over the window, and the
  // wire-ingot gap (the mean over the window's first and last quarters, to average out
  // the step-to-step noise) changed by less than max_front_lag_fraction of that feed. A
  // wire still closing its initial gap, or sinking into a front that lags, fails here.
  const double feedStart = first > 0 ? steps[first - 1].feed : 0.0;
  const double feed = steps.back().feed - feedStart;
  const std::size_t quarter = std::max<std::size_t>(1, static_cast<std::size_t>(window) / 4);
  double gapStart = 0.0, gapEnd = 0.0;
  for (std::size_t i = 0; i < quarter; ++i) {
    gapStart += steps[first + i].wireGap / static_cast<double>(quarter);
    gapEnd += steps[steps.size() - 1 - i].wireGap / static_cast<double>(quarter);
  }
  const double drift = std::abs(gapEnd - gapStart);
  if (!(feed > 0.0)) {
    out.reason = "the wire did not advance over the window";
    return out;
  }
  if (!(drift < config.process.max_front_lag_fraction * feed)) {
    out.reason =
        "the front did not advance with the wire (the wire-ingot gap changed by more than "
        "process.max_front_lag_fraction of the window's feed)";
    return out;
  }
  out.stationary = true;
  out.reason = "stationary_sawing";
  return out;
}

bool kerfStationary(const Config& config, const std::vector<StepRecord>& steps) {
  return stopCheck(config, steps).stationary;
}

bool SawingProcess::converged() const {
  return kerfStationary(config_, steps_);
}

bool SawingProcess::finished() const {
  return converged() || stepsDone() >= config_.process.max_steps;
}

Results evaluateRun(const Config& config, const std::vector<StepRecord>& steps,
                    const std::vector<std::vector<PartitionRecord>>& partitions,
                    const IngotProfile& finalProfile, std::span<const Vec3> longAxes,
                    std::span<const std::uint8_t> shapeClass, int grainsLost) {
  Results r;
  const RemovalModel removal(config.removal);
  const int np = finalProfile.partitionCount();
  r.steps = static_cast<int>(steps.size());
  {
    const StopCheck stop = stopCheck(config, steps);
    r.converged = stop.stationary;
    if (stop.stationary) {
      r.stopReason = "stationary_sawing";
      r.stopDetail =
          "kerf width stationary over the window, the profile moving, the wire off the "
          "ingot and the front advancing with it";
    } else if (r.steps >= config.process.max_steps) {
      r.stopReason = "max_steps";
      r.stopDetail = "process.max_steps reached; not stationary sawing: " + stop.reason;
    } else {
      r.stopReason = "running";
      r.stopDetail = stop.reason;
    }
  }
  r.grainsLost = grainsLost;
  const int window = std::min(config.process.window_steps, r.steps);
  r.windowSteps = window;
  r.meanRate.assign(np, 0.0);
  r.windowMaxForce.assign(np, 0.0);
  std::vector<double> windowDepth(static_cast<std::size_t>(np), 0.0);
  double wireV = 0.0, grainV = 0.0;
  const double period = config.process.period_us * 1e-6;
  for (int s = r.steps - window; s < r.steps; ++s) {
    r.windowProcessTime += steps[s].scale * period;
    r.windowWireLoadShare += steps[s].wireLoadShare / window;
    wireV += steps[s].wireRemovedVolume;
    grainV += steps[s].removedVolume;
    for (int k = 0; k < np; ++k) {
      windowDepth[k] += partitions[s][k].depth;
      r.meanRate[k] += partitions[s][k].rate / window;
      r.windowMaxForce[k] = std::max(r.windowMaxForce[k], partitions[s][k].maxForce);
      r.windowEvents += partitions[s][k].events;
    }
    r.meanKerfWidth += steps[s].kerfWidth / window;
    r.windowWireContactSteps += steps[s].wireGap <= 0.0 ? 1 : 0;
    r.windowWireBearingSteps += wireOnIngot(steps[s]) ? 1 : 0;
    r.windowRemovalRate += steps[s].removedVolume;
  }
  for (int k = 0; k < np; ++k) r.maxEventForce = std::max(r.maxEventForce, r.windowMaxForce[k]);
  r.windowWireRemovalShare = wireV + grainV > 0.0 ? wireV / (wireV + grainV) : 0.0;
  for (const StepRecord& s : steps) r.removedVolume += s.removedVolume;
  if (r.steps > 0) {
    const double t0 = r.steps > window ? steps[r.steps - window - 1].time : 0.0;
    const double tw = steps.back().time - t0;
    r.windowRemovalRate = tw > 0.0 ? r.windowRemovalRate / tw : 0.0;
    r.runRemovalRate = steps.back().time > 0.0 ? r.removedVolume / steps.back().time : 0.0;
  }
  r.crackDepth.assign(np, 0.0);
  for (int k = 0; k < np; ++k)
    r.crackDepth[k] = r.windowMaxForce[k] > 0.0 ? removal.crackDepth(r.windowMaxForce[k]) : 0.0;
  // Sine over the front partitions (paper: 9 to 33), theta = the partition's nominal angle
  // in the layout (MODEL.md 6), not the direction its element faces after many updates.
  std::vector<double> theta, rate, timeRate;
  const int frontFirst = config.ingot.flank_partitions;
  const int frontCount = config.ingot.front_partitions;
  for (int j = 0; j < frontCount && frontFirst + j < np; ++j) {
    const int k = frontFirst + j;
    theta.push_back(IngotProfile::nominalFrontAngle(j, frontCount));
    rate.push_back(r.meanRate[k]);
    timeRate.push_back(r.windowProcessTime > 0.0 ? windowDepth[k] / r.windowProcessTime : 0.0);
    r.frontMeanRate += r.meanRate[k];
  }
  if (!rate.empty()) r.frontMeanRate /= static_cast<double>(rate.size());
  if (window > 0 && rate.size() >= 3) {
    r.fit = analysis::fitSine(theta, rate);
    r.sawingRate = r.fit.maximum;
    r.timeWeightedSawingRate = analysis::fitSine(theta, timeRate).maximum;
  }
  if (r.steps > 0 && r.windowProcessTime > 0.0) {
    const int first = r.steps - window;
    const double feedStart = first > 0 ? steps[first - 1].feed : 0.0;
    r.feedRate = (steps.back().feed - feedStart) / r.windowProcessTime;
  }
  r.ratePerWireSpeed = r.sawingRate / config.wire.speed_m_s;
  r.kerfWidth = finalProfile.kerfWidth();
  r.crackWidth = (config.ingot.update == "normal"
                      ? finalProfile.offsetCopy(r.crackDepth)
                      : finalProfile.moveRadialFromCopy(
                            r.crackDepth, Vec2(steps.empty() ? 0.0 : steps.back().wireX, 0.0)))
                     .kerfWidth();

  // Orientation of the long axes relative to the wire axis (paper Fig. 17).
  std::vector<Vec3> prolate;
  for (std::size_t i = 0; i < longAxes.size(); ++i)
    if (shapeClass[i] == static_cast<std::uint8_t>(geom::ShapeClass::Prolate))
      prolate.push_back(longAxes[i]);
  r.orientationAll = analysis::orientationStats(longAxes, Vec3::UnitZ());
  r.orientationProlate = analysis::orientationStats(prolate, Vec3::UnitZ());
  r.prolateCount = static_cast<int>(prolate.size());
  return r;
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
  return evaluateRun(config_, steps_, partitions_, profile_, axes, classes, grainsLost_);
}

void SawingProcess::checkRestored(int step) const {
  // Messages name the field, the value and what is allowed (saw/ has no fmt).
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  auto fail = [](const std::string& what) { throw std::runtime_error(what); };
  auto range = [&](const std::string& field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))  // NaN fails too
      fail(field + " = " + num(v) + " is impossible; allowed: " + num(lo) + " to " + num(hi));
  };
  auto finite = [&](const std::string& field, double v) {
    if (!std::isfinite(v)) fail(field + " = " + num(v) + " is not a finite number");
  };
  auto finite3 = [&](const std::string& field, const Vec3& v) {
    for (int k = 0; k < 3; ++k) finite(field, v[k]);
  };
  const double templates = static_cast<double>(templates_.size());
  range("step", step, 0, std::numeric_limits<int>::max());
  if (step != stepsDone())
    fail("step = " + std::to_string(step) + ", but the checkpoint holds " +
         std::to_string(stepsDone()) + " step records");

  // Grains: one entry per grain in every array, each a template's grain at most once.
  const dem::GrainStore& g = world_->grains();
  const std::size_t n = g.size();
  range("grain count", static_cast<double>(n), 0, templates);
  const std::size_t sizes[] = {g.shape.size(),   g.material.size(), g.shapeClass.size(),
                               g.mass.size(),    g.invMass.size(),  g.radius.size(),
                               g.lc.size(),      g.dragLin.size(),  g.dragRot.size(),
                               g.inertia.size(), g.pos.size(),      g.vel.size(),
                               g.angMom.size(),  g.omega.size(),    g.rot.size(),
                               g.force.size(),   g.torque.size(),   g.fluidVel.size(),
                               g.fluidRot.size()};
  for (const std::size_t k : sizes)
    if (k != n)
      fail("grain arrays of " + std::to_string(n) + " and " + std::to_string(k) +
           " entries (one per grain expected)");
  std::vector<std::uint8_t> seen(templates_.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string grain = "grain " + std::to_string(i);
    range(grain + " id", g.id[i], 0, templates - 1);
    const GrainTemplate& t = templates_[g.id[i]];
    if (seen[g.id[i]]++) fail("grain id " + std::to_string(g.id[i]) + " appears twice");
    if (g.shape[i] != t.shape || g.material[i] != t.material || g.shapeClass[i] != t.shapeClass)
      fail(grain + " (id " + std::to_string(g.id[i]) +
           "): shape, material or class differ from the grain of that id");
    for (const double v :
         {g.mass[i], g.invMass[i], g.radius[i], g.lc[i], g.dragLin[i], g.dragRot[i]})
      if (!(v > 0.0) || !std::isfinite(v))
        fail(grain + ": mass, radius or drag coefficient " + num(v) +
             " (positive and finite expected)");
    for (const auto* arr : {&g.inertia, &g.pos, &g.vel, &g.angMom, &g.omega, &g.force, &g.torque,
                            &g.fluidVel, &g.fluidRot})
      finite3(grain + " vector", (*arr)[i]);
    // A unit quaternion up to round-off accumulated over many rotations (1e-6 is far
    // above that and far below any damage).
    if (!g.rot[i].coeffs().allFinite() || std::abs(g.rot[i].norm() - 1.0) > 1e-6)
      fail(grain + ": orientation is not a unit quaternion");
  }
  for (const std::size_t id : pending_) {
    range("waiting grain id", static_cast<double>(id), 0, templates - 1);
    if (seen[id]++) fail("waiting grain id " + std::to_string(id) + " is also in the zone or twice");
  }

  // Contact histories: grain pairs a < b, grain-piece pairs b a piece, images -1..1.
  const double grains = static_cast<double>(n), pieces = static_cast<double>(world_->pieces().size());
  for (const auto& p : world_->grainPairs()) {
    range("grain pair: first grain", p.a, 0, grains - 1);
    range("grain pair: second grain", p.b, p.a + 1.0, grains - 1);
    range("grain pair: periodic image", p.shift, -1, 1);
  }
  for (const auto& p : world_->largePairs()) {
    range("grain-piece pair: grain", p.a, 0, grains - 1);
    range("grain-piece pair: piece", p.b, 0, pieces - 1);
    range("grain-piece pair: periodic image", p.shift, -1, 1);
  }

  // Wire, clock, profile, random state.
  const dem::WireState& w = world_->wire();
  finite3("wire position", w.position);
  finite3("wire velocity", w.velocity);
  finite3("wire contact force", w.contactForce);
  range("DEM time", world_->time(), 0, std::numeric_limits<double>::max());
  for (const Vec2& v : profile_.vertices())
    if (!v.allFinite()) fail("a profile vertex is not finite");
  const auto rs = rng_.state();
  if ((rs[0] | rs[1] | rs[2] | rs[3]) == 0) fail("the random generator's state is all zero");

  // Step records: steps 1, 2, ... in order, finite, one record per partition each.
  const int np = profile_.partitionCount();
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    const StepRecord& r = steps_[i];
    const std::string rec = "step record " + std::to_string(i + 1);
    if (r.step != static_cast<int>(i) + 1) fail(rec + " holds step " + std::to_string(r.step));
    for (const double v : {r.time, r.kerfWidth, r.crackWidth, r.maxRate, r.scale, r.feed, r.wireX,
                           r.wireY, r.wireGap, r.removedVolume, r.wallSeconds, r.wireLoadShare,
                           r.grainImpulse, r.wireRemovedVolume})
      finite(rec + " value", v);
    range(rec + " grains_lost", r.grainsLost, 0, templates);
    range(rec + " grains_in_zone", r.grainsInZone, 0, templates);
    range(rec + " events", r.events, 0, std::numeric_limits<int>::max());
    if (partitions_[i].size() != static_cast<std::size_t>(np))
      fail(rec + ": " + std::to_string(partitions_[i].size()) + " partition records for " +
           std::to_string(np) + " partitions");
    for (const PartitionRecord& p : partitions_[i]) {
      for (const double v : {p.rate, p.depth, p.maxForce, p.crackDepth})
        finite(rec + " partition value", v);
      range(rec + " partition events", p.events, 0, std::numeric_limits<int>::max());
    }
  }
  finite("feed", feed_);
  range("grains lost", grainsLost_, 0, templates);
  if (!steps_.empty() && steps_.back().grainsLost != grainsLost_)
    fail("grains lost = " + std::to_string(grainsLost_) + ", but the last step record says " +
         std::to_string(steps_.back().grainsLost));
  for (const OpenEvent& e : detector_.openEvents()) {
    range("open event: partition", static_cast<double>(e.key & 0xffffffffULL), 0, np - 1.0);
    range("open event: grain id", static_cast<double>(e.key >> 32), 0, templates - 1);
    for (const double v : {e.startTime, e.peakTime, e.maxForce, e.along})
      finite("open event value", v);
  }
}

void SawingProcess::restoreForceSamples(std::span<const ForceSample> samples) {
  // Checked as checkRestored() checks the state; assign() stays within the reserved
  // capacity, at which the sampling in runStep() stops.
  if (samples.size() > forceSamples_.capacity())
    throw std::runtime_error(std::to_string(samples.size()) + " force samples; allowed: at most " +
                             std::to_string(forceSamples_.capacity()) + " (output.force_samples)");
  const int np = profile_.partitionCount();
  for (const ForceSample& f : samples)
    if (!std::isfinite(f.time) || !std::isfinite(f.force) || f.partition < 0 ||
        f.partition >= np || f.grain >= templates_.size())
      throw std::runtime_error("a force sample of grain " + std::to_string(f.grain) +
                               " on partition " + std::to_string(f.partition) +
                               " is impossible (grain or partition out of range, or not finite)");
  forceSamples_.assign(samples.begin(), samples.end());
}

void SawingProcess::restored() {
  buildIngotPieces(false);
  slurry_->assignDragCoefficients(world_->grains());
}

}  // namespace kerf::saw
