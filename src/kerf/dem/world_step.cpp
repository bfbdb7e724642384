// The velocity-Verlet step of the World (one OpenMP parallel region per step) and the
// integration kernels' loops over the grains and the wire.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <string>

#include "kerf/dem/integrator.hpp"
#include "kerf/dem/periodic.hpp"
#include "kerf/dem/world.hpp"

namespace kerf::dem {
namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The half kick h of the grains, shared by the step's two passes over them (World::kickAndDrift
// and World::closingKick): each grain's force plus its external force, where there is one.
struct GrainKick {
  GrainStore& g;
  bool external;
  double h;
  // The half kick of grain i; writes the body components of its new L to lBody.
  [[gnu::always_inline]] void one(std::size_t i, const Vec3& invI, Vec3& lBody, Vec3* omega) const {
    const Vec3 f = external ? Vec3(g.force[i] + g.externalForce[i]) : g.force[i];
    kickLinearInPlace(g.vel[i], f, g.invMass[i], g.dragLin[i], g.fluidVel[i], h);
    kickAngularBody(g.angMom[i], g.rot[i], invI, g.torque[i], g.dragRot[i], g.fluidRot[i], h,
                    g.angMom[i], lBody, omega);
  }
  // Two grains' kicks in the two lanes of a register (kickGrainPair): the bits of two kicks.
  // total holds each grain's force plus its external force, where there is one. The two
  // KickRefs are built here, side by side: through a helper returning one they cost 1 401
  // instead of 1 326 instructions per grain-step (callgrind, channel; bench/README.md).
  [[gnu::always_inline]] void two(std::size_t i, std::size_t j, const Vec3& invIi,
                                  const Vec3& invIj, Vec3& lBodyI, Vec3& lBodyJ, Vec3* omegaI,
                                  Vec3* omegaJ) const {
    Vec3 totalI, totalJ;
    const Vec3* fi = &g.force[i];
    const Vec3* fj = &g.force[j];
    if (external) {
      totalI = g.force[i] + g.externalForce[i];
      totalJ = g.force[j] + g.externalForce[j];
      fi = &totalI;
      fj = &totalJ;
    }
    const KickRefs a{&g.vel[i],      fi,        g.invMass[i], g.dragLin[i], &g.fluidVel[i],
                     &g.angMom[i],   &g.rot[i], &invIi,       &g.torque[i], g.dragRot[i],
                     &g.fluidRot[i], &lBodyI,   omegaI};
    const KickRefs b{&g.vel[j],      fj,        g.invMass[j], g.dragLin[j], &g.fluidVel[j],
                     &g.angMom[j],   &g.rot[j], &invIj,       &g.torque[j], g.dragRot[j],
                     &g.fluidRot[j], &lBodyJ,   omegaJ};
    kickGrainPair(a, b, h);
  }
};
}  // namespace

void World::closingKick(double h) {
  // Orphaned worksharing: the team of World::step()'s region shares the grains. Each grain
  // only reads and writes its own entries, so the bytes do not depend on the thread count.
  // The grains in the static partition that also summed their forces (accumulateByOwner):
  // it reads them without waiting. A static schedule gives each thread one run of
  // consecutive grains, taken two at a time (a grain left over alone).
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(grains_.size());
  const GrainKick kick{grains_, !grains_.externalForce.empty(), h};
  std::ptrdiff_t pending = -1;
  Vec3 lBody[2];
  const bool flights = flightCount_ > 0;  // grains on a long step are not kicked
#pragma omp for schedule(static) nowait
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    if (flights && inFlight_[static_cast<std::size_t>(ii)]) continue;
    // With grains on a long step skipped, the next active grain of this thread's run pairs
    // with the pending one wherever it lies.
    if (pending >= 0 && (flights || ii == pending + 1)) {
      const auto i = static_cast<std::size_t>(pending), j = static_cast<std::size_t>(ii);
      kick.two(i, j, invInertia_[i], invInertia_[j], lBody[0], lBody[1], &grains_.omega[i],
               &grains_.omega[j]);
      pending = -1;
      continue;
    }
    if (pending >= 0) {  // not consecutive (never with a static schedule): alone
      const auto i = static_cast<std::size_t>(pending);
      kick.one(i, invInertia_[i], lBody[0], &grains_.omega[i]);
    }
    pending = ii;
  }
  if (pending >= 0) {
    const auto i = static_cast<std::size_t>(pending);
    kick.one(i, invInertia_[i], lBody[0], &grains_.omega[i]);
  }
}

void World::kickAndDrift(double h, double drift) {
  // Orphaned worksharing, as closingKick: each grain only reads and writes its own entries.
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(grains_.size());
  const GrainKick kick{grains_, !grains_.externalForce.empty(), h};
  const double L = params_.periodLength;
  // The finite check of the drifted state, fused into this pass: a NaN or infinity in any
  // entry makes the sum non-finite (finite entries cannot overflow it: positions, velocities
  // and angular momenta of grains are many orders of magnitude below 1e300).
  double finiteSum = 0.0;
  // The neighbour list's rebuild test, fused too: the largest displacement since its build.
  const bool track = neighbours_.canTrack(grains_.size());
  double maxDispSq = 0.0;
  // The half kick and the translation of grain i; returns the state the turn needs.
  struct Drifting {
    Vec3 lBody, invI, dx;
    Quat q0;
    double z;
  };
  // The translation of grain i after its kick.
  auto move = [&](std::size_t i, Drifting& d) {
    d.dx = drift * grains_.vel[i];
    grains_.pos[i] += d.dx;
    d.z = grains_.pos[i].z();
    grains_.pos[i].z() = wrapPeriodic(d.z, L);
    d.q0 = grains_.rot[i];
  };
  auto kickMove = [&](std::size_t i, Drifting& d) {
    d.invI = invInertia_[i];
    kick.one(i, d.invI, d.lBody, nullptr);
    move(i, d);
  };
  // After the turn (and omega): the motion bound and the fused checks.
  auto finish = [&](std::size_t i, const Drifting& d) {
    // The bound on how far the grain's vertices moved: |dx| plus, for the turn, the chord
    // of a point at the circumradius, at most 2 r |dq| (|dq| of the nearer sign of q);
    // 1-norms bound the 2-norms. A periodic wrap jumps by L (the pair's image changes).
    const double dq = std::min((grains_.rot[i].coeffs() - d.q0.coeffs()).lpNorm<1>(),
                               (grains_.rot[i].coeffs() + d.q0.coeffs()).lpNorm<1>());
    motion_[i] += d.dx.lpNorm<1>() + 2.0 * grains_.radius[i] * dq +
                  (grains_.pos[i].z() != d.z ? 2.0 * L : 0.0);
    finiteSum += (grains_.pos[i].sum() + grains_.vel[i].sum()) + grains_.angMom[i].sum();
    if (track) maxDispSq = std::max(maxDispSq, neighbours_.displacementSq(i, grains_.pos[i]));
  };
  const bool fluidByRange = fluid_ != nullptr && fluid_->evaluatesByRange();
  // Multi-rate: a grain on a long step is neither kicked nor drifted; its displacement since
  // the list's build is bounded by flightDispSq_. The others' motion in this block is watched
  // against the allowance (World::recallLongSteps).
  const bool flights = flightCount_ > 0;
  const double allowance = longStepAllowance();
  bool exceeded = false;
  auto watch = [&](std::size_t i) {
    if (exceeded_[i] == 0 && motion_[i] - blockMotion_[i] > allowance) {
      exceeded_[i] = 1;
      exceeded = true;
    }
  };
  // Four grains an iteration: their turns run interleaved (driftBodyQuad), each with its own
  // operations, so the bytes are those of one grain at a time.
  auto quad = [&](const std::size_t(&g)[4]) {
    Drifting d[4];
    for (std::size_t b = 0; b < 4; b += 2) {
      d[b].invI = invInertia_[g[b]];
      d[b + 1].invI = invInertia_[g[b + 1]];
      kick.two(g[b], g[b + 1], d[b].invI, d[b + 1].invI, d[b].lBody, d[b + 1].lBody, nullptr,
               nullptr);
    }
    for (std::size_t b = 0; b < 4; ++b) move(g[b], d[b]);
    Quat* const qs[4] = {&grains_.rot[g[0]], &grains_.rot[g[1]], &grains_.rot[g[2]],
                         &grains_.rot[g[3]]};
    Vec3* const ls[4] = {&d[0].lBody, &d[1].lBody, &d[2].lBody, &d[3].lBody};
    const Vec3* const is[4] = {&d[0].invI, &d[1].invI, &d[2].invI, &d[3].invI};
    driftBodyQuad(qs, ls, is, drift);
    // omega at the drifted orientation, where the forces are evaluated next.
    for (std::size_t b = 0; b < 4; b += 2)
      omegaFromBodyPair(grains_.rot[g[b]], d[b].lBody, d[b].invI, grains_.rot[g[b + 1]],
                        d[b + 1].lBody, d[b + 1].invI, grains_.omega[g[b]],
                        grains_.omega[g[b + 1]]);
    for (std::size_t b = 0; b < 4; ++b) finish(g[b], d[b]);
  };
  auto single = [&](std::size_t g) {
    Drifting a;
    kickMove(g, a);
    driftBody(grains_.rot[g], a.lBody, a.invI, drift);
    grains_.omega[g] = omegaFromBody(grains_.rot[g], a.lBody, a.invI);
    finish(g, a);
  };
  if (flights) {
    // Only the active grains (active_, in index order but for the recalled ones at its end),
    // four at a time as below; the fluid for each run of consecutive indices. The grains on
    // a long step bound their displacement by flightMaxDispSq_ (World::startBlock).
    if (track) maxDispSq = flightMaxDispSq_;
    const std::ptrdiff_t na = static_cast<std::ptrdiff_t>(active_.size());
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t m = 0; m < (na + 3) / 4; ++m) {
      const auto k = static_cast<std::size_t>(4 * m);
      const std::size_t left = std::min<std::size_t>(active_.size() - k, 4);
      std::size_t g[4];
      for (std::size_t b = 0; b < left; ++b) g[b] = active_[k + b];
      if (left == 4) {
        quad(g);
      } else {
        for (std::size_t b = 0; b < left; ++b) single(g[b]);
      }
      for (std::size_t b = 0; b < left; ++b) watch(g[b]);
      for (std::size_t b = 0; fluidByRange && b < left;) {
        std::size_t e = b + 1;
        while (e < left && g[e] == g[e - 1] + 1) ++e;
        fluid_->evaluateRange(grains_, wire_, g[b], g[e - 1] + 1);
        b = e;
      }
    }
  } else {
    const std::ptrdiff_t nQuads = (n + 3) / 4;
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t m = 0; m < nQuads; ++m) {
      const auto i = static_cast<std::size_t>(4 * m);
      const std::size_t left = grains_.size() - i;
      if (left >= 4) {
        const std::size_t g[4] = {i, i + 1, i + 2, i + 3};
        quad(g);
      } else {
        for (std::size_t b = 0; b < left; ++b) single(i + b);
      }
      // The fluid at these grains' drifted positions, by the thread that drifted them.
      if (fluidByRange)
        fluid_->evaluateRange(grains_, wire_, i, i + std::min<std::size_t>(left, 4));
    }
  }
  if (!std::isfinite(finiteSum)) {
#pragma omp atomic write
    nonFiniteGrain_ = 1;
  }
  if (exceeded) {
#pragma omp atomic write
    newlyExceeded_ = 1;
  }
  if (track) {
#pragma omp critical(kerf_drift_displacement)
    maxDisplacementSq_ = std::max(maxDisplacementSq_, maxDispSq);
  }
  // A fluid without the range form (FluidField) shares the grains by a partition of its
  // own: wait for every grain's drift first.
  if (fluid_ != nullptr && !fluidByRange) {
#pragma omp barrier
    fluid_->evaluate(grains_, wire_);
  }
  // After the drift: the barrier before the serial section that follows, which reads the
  // flags and the positions. After the closing half kick World::step waits itself, before its
  // last serial section (which reads nothing the kick writes).
#pragma omp barrier
}

void World::kickWire(double h) {
  if (wire_.free && wire_.mass > 0.0) {
    // M a = F_L + sum F_contact - c v in x and y (MODEL.md 6); the damping is implicit.
    Vec3 f = wire_.appliedForce + wire_.contactForce;
    f.z() = 0.0;
    const double vz = wire_.velocity.z();
    Vec3 v = wire_.velocity;
    v.z() = 0.0;
    v = kickLinear(v, f, 1.0 / wire_.mass, wire_.damping, Vec3::Zero(), h);
    wire_.velocity = {v.x(), v.y(), vz};
  }
}

void World::driftWire(double h) {
  if (wire_.free) {
    wire_.position.x() += h * wire_.velocity.x();
    wire_.position.y() += h * wire_.velocity.y();
    wireMotion_ += std::abs(h * wire_.velocity.x()) + std::abs(h * wire_.velocity.y());
  }
}

void World::checkFinite(bool grains) const {
  for (std::size_t i = 0; grains && i < grains_.size(); ++i) {
    if (!grains_.pos[i].allFinite() || !grains_.vel[i].allFinite() ||
        !grains_.angMom[i].allFinite()) {
      std::ostringstream msg;
      msg << "blow-up at DEM step " << stats_.steps << " (t = " << time_ << " s): grain "
          << grains_.id[i] << " has a non-finite position or velocity";
      throw SimulationError(msg.str());
    }
  }
  if (!wire_.position.allFinite() || !wire_.velocity.allFinite())
    throw SimulationError("blow-up at DEM step " + std::to_string(stats_.steps) +
                          ": the wire has a non-finite position or velocity");
}

void World::step() {
  // One parallel region per step: the team does the half kick and the drift,
  // the narrow phase, the slurry and the second half kick; one thread does the serial parts
  // (wire, finite check, neighbour list, accumulation) between them. Errors inside the
  // region are carried out of it and thrown after it.
  const double h = params_.dt;
  const auto t0 = Clock::now();
  const std::ptrdiff_t work = static_cast<std::ptrdiff_t>(
      std::max(grains_.size(), grainPairs_.size() + largePairs_.size()));
  prepareAccumulation();
  if (motion_.size() != grains_.size()) {  // grains added or removed without prepare()
    motion_.assign(grains_.size(), 0.0);
    forgetSeparations();
  }
  if (invInertiaEpoch_ != separationEpoch_ || invInertia_.size() != grains_.size()) {
    invInertia_.resize(grains_.size());
    for (std::size_t i = 0; i < grains_.size(); ++i)
      invInertia_[i] = inverseInertia(grains_.inertia[i]);
    invInertiaEpoch_ = separationEpoch_;
  }
  // The wire's half kick and drift first, on this thread: they read only the wire's own
  // state (its contact force is the last step's), and the fluid's table follows its centre.
  kickWire(0.5 * h);
  driftWire(h);
  if (fluid_ != nullptr) fluid_->prepareStep(wire_);
  std::exception_ptr error;
  nonFiniteGrain_ = 0;
  newlyExceeded_ = 0;
  maxDisplacementSq_ = 0.0;
  // Multi-rate: a step whose end is a multiple of m steps ends a block (startBlock).
  const bool endsBlock =
      multiRate() && (stats_.steps + 1) % static_cast<std::uint64_t>(params_.longStepRatio) == 0;
#pragma omp parallel if (work > kParallelMin)
  {
    kickAndDrift(0.5 * h, h);
#pragma omp single
    {
      try {
        checkFinite(nonFiniteGrain_ != 0);
        // Grains on a long step beside a body that used its allowance come back first (they
        // join the rebuild test below with their drifted positions).
        if (flightCount_ > 0) recallLongSteps(false);
        stats_.secondsIntegrate += secondsSince(t0);
        const double wireMoved = (wire_.position - wireAtBuild_).norm();
        const bool rebuild = neighbours_.canTrack(grains_.size())
                                 ? neighbours_.needsRebuildFrom(maxDisplacementSq_, wireMoved)
                                 : neighbours_.needsRebuild(grains_.pos, wireMoved);
        if (rebuild) {
          rebuildNeighbours();
          if (flightCount_ > 0) recallLongSteps(true);  // the new pairs, proved anew
        }
        stats_.longGrainSteps += flightCount_;
        time_ += h;
        ++stats_.steps;
      } catch (...) {
        error = std::current_exception();
      }
    }
    if (!error) forcesInRegion(false);
    if (!error) {
      closingKick(0.5 * h);
      // The accumulation's tallies and the pair results of every thread, for the guard.
#pragma omp barrier
#pragma omp single nowait
      {
        double forces = 0.0;  // the accumulation's serial end, timed with the forces
        try {
          // The wire's contact force and the overlap guard, then the wire's kick. A blown-up
          // step ends the run (the error is thrown after the region), so the grains' kick
          // before the guard changes nothing a user sees.
          const auto tf = Clock::now();
          finishAccumulation();
          forces = secondsSince(tf);
          kickWire(0.5 * h);
        } catch (...) {
          error = std::current_exception();
        }
        stats_.secondsForces += forces;
        stats_.secondsIntegrate += secondsSince(phaseStart_) - forces;
      }
      if (endsBlock) {
        // The block's end: every grain's step is done (and the guard's error, if any, known).
#pragma omp barrier
        if (!error) startBlock();
      }
    }
  }
  if (error) std::rethrow_exception(error);
}

// Multi-rate integration (docs/MODEL.md 9). The steps are grouped in blocks of m
// (WorldParams::longStepRatio), ending where the step count is a multiple of m. At a block's
// start a grain takes the long step when every body it could reach is provably out of
// reach for the whole block: with D its flight's bound (freeFlightBound over H = m dt, at
// most the allowance A) and every listed pair apart by more than D plus the other body's
// allowance (A for a grain, A for the wire, 0 for the fixed ingot). Bodies outside the
// neighbour list stay beyond the skin while no grain moves skin/2 (the rebuild test sees a
// grain on a long step at its start displaced by D). An active grain or the wire that moves
// more than A within the block recalls the grains on a long step beside it; a rebuilt list
// has its new pairs proved again. A recalled grain lands at the previous step's end, where
// it provably touched nothing, and takes the step's kick and drift like the others.
FlightStart World::flightStart(std::size_t i) const {
  const Vec3 ext = grains_.externalForce.empty() ? Vec3::Zero() : grains_.externalForce[i];
  return {grains_.pos[i],      grains_.vel[i],      grains_.angMom[i],           grains_.rot[i],
          invInertia_[i],      grains_.invMass[i],  grains_.dragLin[i],          grains_.dragRot[i],
          grains_.fluidVel[i], grains_.fluidRot[i], Vec3(grains_.force[i] + ext)};
}

template <bool kLarge>
double World::gapBound(std::size_t p) const {
  const PairState& ps = kLarge ? largePairs_[p] : grainPairs_[p];
  const std::uint32_t a = ps.a;
  const Vec3& c = grains_.pos[a];
  const double L = params_.periodLength;
  double bound = -std::numeric_limits<double>::infinity();
  Pose poseB;
  const geom::ConvexPolyhedron* shapeB = nullptr;
  bool sameImage = true;  // the pair's image of b is the nearest one
  if constexpr (kLarge) {
    const Piece& pc = pieces_[ps.b];
    poseB = piecePose(ps.b);
    poseB.position.z() += ps.shift * L;
    shapeB = &shapes_[pc.shape];
    if (pc.kind == PieceKind::Wire) {  // inside the cylinder of the wire's circumradius
      bound = std::hypot(c.x() - poseB.position.x(), c.y() - poseB.position.y()) - wireRadius_ -
              grains_.radius[a];
    } else {
      // A convex body lies inside each of its face planes: the largest signed distance of
      // the grain's centre to them bounds the distance from below.
      const Vec3 local = poseB.rotation.conjugate() * (c - poseB.position);
      double d = -std::numeric_limits<double>::infinity();
      for (const geom::Face& f : shapeB->faces()) d = std::max(d, f.plane.signedDistance(local));
      bound = d - grains_.radius[a];
    }
  } else {
    const Vec3& o = grains_.pos[ps.b];
    const double dz = minimumImage(o.z() - c.z(), L);  // the nearest image: the least gap
    bound =
        std::sqrt((o.x() - c.x()) * (o.x() - c.x()) + (o.y() - c.y()) * (o.y() - c.y()) + dz * dz) -
        grains_.radius[a] - grains_.radius[ps.b];
    poseB = {o, grains_.rot[ps.b]};
    poseB.position.z() += ps.shift * L;
    shapeB = &shapes_[grains_.shape[ps.b]];
    sameImage = std::abs((poseB.position.z() - c.z()) - dz) < 0.25 * L;
  }
  // The pair's cached separating axis n (the narrow phase's; the same whether proved
  // separations are skipped or tested again): the bodies' extents along n at their poses now
  // bound the distance from below wherever they do not overlap along it.
  if (ps.cache.valid && sameImage) {
    const Vec3& n = ps.cache.axisWorld;
    const geom::ConvexPolyhedron& shapeA = shapes_[grains_.shape[a]];
    const Vec3 nA = grains_.rot[a].conjugate() * n, nB = poseB.rotation.conjugate() * n;
    const double aMax = n.dot(c) + shapeA.maxProjection(nA),
                 aMin = n.dot(c) + shapeA.minProjection(nA);
    const double bMax = n.dot(poseB.position) + shapeB->maxProjection(nB),
                 bMin = n.dot(poseB.position) + shapeB->minProjection(nB);
    bound = std::max({bound, bMin - aMax, aMin - bMax});
  }
  return bound;
}

bool World::flightSafe(std::size_t i, bool fresh) const {
  const double allowance = longStepAllowance();
  // D, with a picometre for the round-off of the bounds' own arithmetic.
  const double bound = flightBound_[i] + 1e-12;
  const std::size_t np = grainPairs_.size();
  // What the other body may still move in this block: A at the block's start and for a
  // grain on a long step (its own D is at most A), A less what it moved for an active one,
  // nothing once it used its allowance (its motion is then unbounded: unsafe).
  auto left = [&](double moved, bool used) { return used ? -1.0 : allowance - moved; };
  for (std::uint32_t k = incidenceStart_[i]; k < incidenceStart_[i + 1]; ++k) {
    const std::size_t p = static_cast<std::size_t>(incidence_[k] >> 1);
    if (p < np) {
      const PairState& ps = grainPairs_[p];
      const std::size_t j = ps.a == i ? ps.b : ps.a;
      const double rest =
          fresh || inFlight_[j] ? allowance : left(motion_[j] - blockMotion_[j], exceeded_[j] != 0);
      if (rest < 0.0 || !(gapBound<false>(p) > bound + rest)) return false;
    } else {
      const PairState& ps = largePairs_[p - np];
      double rest = 0.0;  // an ingot element does not move within a step
      if (pieces_[ps.b].kind == PieceKind::Wire) {
        const double moved = wireMotion_ - blockWireMotion_;
        rest = fresh ? allowance : left(moved, moved > allowance);
      }
      if (rest < 0.0 || !(gapBound<true>(p - np) > bound + rest)) return false;
    }
  }
  return true;
}

bool World::landInto(GrainStore& g, std::size_t i, double tau) const {
  const FlightState f = freeFlight(flightStart(i), tau);
  g.pos[i] = f.pos;
  g.pos[i].z() = wrapPeriodic(f.pos.z(), params_.periodLength);
  g.vel[i] = f.vel;
  g.rot[i] = f.rot;
  g.angMom[i] = f.angMom;
  g.omega[i] = f.omega;
  return g.pos[i].z() != f.pos.z();
}

void World::landGrain(std::size_t i, double tau) {
  // The motion bound grows by the move from the start, as a drift's (|dx|_1 + 2 r |dq|_1,
  // and 2 L for a periodic wrap, which changes the pairs' image): nothing reads it during
  // the flight (the grain's pairs are not evaluated and no allowance is watched for it).
  const Vec3 x0 = grains_.pos[i];
  const Quat q0 = grains_.rot[i];
  const bool wrapped = landInto(grains_, i, tau);
  Vec3 dx = grains_.pos[i] - x0;
  dx.z() = minimumImage(dx.z(), params_.periodLength);
  const double dq = std::min((grains_.rot[i].coeffs() - q0.coeffs()).lpNorm<1>(),
                             (grains_.rot[i].coeffs() + q0.coeffs()).lpNorm<1>());
  motion_[i] +=
      dx.lpNorm<1>() + 2.0 * grains_.radius[i] * dq + (wrapped ? 2.0 * params_.periodLength : 0.0);
  inFlight_[i] = 0;
}

GrainStore World::currentGrains() const {
  GrainStore g = grains_;
  const double tau = static_cast<double>(stats_.steps - blockStartStep_) * params_.dt;
  for (std::size_t i = 0; flightCount_ > 0 && i < inFlight_.size(); ++i)
    if (inFlight_[i]) landInto(g, i, tau);
  return g;
}

void World::fluidAt(std::size_t i) {
  if (fluid_ != nullptr) fluid_->evaluateRange(grains_, wire_, i, i + 1);
}

void World::landLongSteps() {
  if (flightCount_ == 0) return;
  const double tau = static_cast<double>(stats_.steps - blockStartStep_) * params_.dt;
  for (std::size_t i = 0; i < inFlight_.size(); ++i) {
    if (!inFlight_[i]) continue;
    landGrain(i, tau);
    fluidAt(i);
  }
  flightCount_ = 0;
}

void World::kickDriftOne(std::size_t i, double h) {
  // The step's first half kick and drift of one grain (kickAndDrift's single-grain path).
  const Vec3 invI = invInertia_[i];
  const Vec3 f = grains_.externalForce.empty() ? grains_.force[i]
                                               : Vec3(grains_.force[i] + grains_.externalForce[i]);
  Vec3 lBody;
  kickLinearInPlace(grains_.vel[i], f, grains_.invMass[i], grains_.dragLin[i], grains_.fluidVel[i],
                    0.5 * h);
  kickAngularBody(grains_.angMom[i], grains_.rot[i], invI, grains_.torque[i], grains_.dragRot[i],
                  grains_.fluidRot[i], 0.5 * h, grains_.angMom[i], lBody, nullptr);
  const Vec3 dx = h * grains_.vel[i];
  const double L = params_.periodLength;
  grains_.pos[i] += dx;
  const double z = grains_.pos[i].z();
  grains_.pos[i].z() = wrapPeriodic(z, L);
  const Quat q0 = grains_.rot[i];
  driftBody(grains_.rot[i], lBody, invI, h);
  grains_.omega[i] = omegaFromBody(grains_.rot[i], lBody, invI);
  const double dq = std::min((grains_.rot[i].coeffs() - q0.coeffs()).lpNorm<1>(),
                             (grains_.rot[i].coeffs() + q0.coeffs()).lpNorm<1>());
  motion_[i] +=
      dx.lpNorm<1>() + 2.0 * grains_.radius[i] * dq + (grains_.pos[i].z() != z ? 2.0 * L : 0.0);
  if (neighbours_.canTrack(grains_.size()))
    maxDisplacementSq_ =
        std::max(maxDisplacementSq_, neighbours_.displacementSq(i, grains_.pos[i]));
}

void World::recallLongSteps(bool rebuilt) {
  // One thread. tau: the previous step's end (the step count is not yet advanced).
  const double h = params_.dt;
  const double tau = static_cast<double>(stats_.steps - blockStartStep_) * h;
  const std::size_t n = grains_.size();
  auto recall = [&](std::size_t i) {
    landGrain(i, tau);
    fluidAt(i);  // the flow at the landed position, for the kick
    kickDriftOne(i, h);
    fluidAt(i);  // and at the drifted one, for the closing kick
    --flightCount_;
    ++stats_.longStepRecalls;
    active_.push_back(static_cast<std::uint32_t>(i));
  };
  if (rebuilt) {
    // The list was built at the positions of the grains on a long step: their displacement
    // since is D at most. Every pair of theirs is proved again.
    flightMaxDispSq_ = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!inFlight_[i]) continue;
      flightDispSq_[i] = flightBound_[i] * flightBound_[i];
      if (!flightSafe(i, false))
        recall(i);
      else
        flightMaxDispSq_ = std::max(flightMaxDispSq_, flightDispSq_[i]);
    }
    return;
  }
  const double allowance = longStepAllowance();
  if (wireMotion_ - blockWireMotion_ > allowance) {
    for (std::size_t p = 0; p < largePairs_.size(); ++p) {
      const PairState& ps = largePairs_[p];
      if (inFlight_[ps.a] && pieces_[ps.b].kind == PieceKind::Wire) recall(ps.a);
    }
  }
  if (newlyExceeded_ == 0) return;
  const std::size_t np = grainPairs_.size();
  for (std::size_t j = 0; j < n; ++j) {
    if (exceeded_[j] != 1) continue;
    exceeded_[j] = 2;
    for (std::uint32_t k = incidenceStart_[j]; k < incidenceStart_[j + 1]; ++k) {
      const std::size_t p = static_cast<std::size_t>(incidence_[k] >> 1);
      if (p >= np) continue;
      const std::size_t i = grainPairs_[p].a == j ? grainPairs_[p].b : grainPairs_[p].a;
      if (inFlight_[i]) recall(i);
    }
  }
}

void World::startBlock() {
  // Every thread of the step's region, after its last barrier.
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(grains_.size());
#pragma omp single
  {
    const auto un = static_cast<std::size_t>(n);
    landTau_ = static_cast<double>(stats_.steps - blockStartStep_) * params_.dt;
    landing_ = flightCount_ > 0 && inFlight_.size() == un;
    inFlight_.resize(un, 0);
    exceeded_.resize(un, 0);
    flightBound_.resize(un, 0.0);
    flightDispSq_.resize(un, 0.0);
    blockMotion_.resize(un, 0.0);
    blockStartStep_ = stats_.steps;
    blockWireMotion_ = wireMotion_;
    flightCount_ = 0;
  }
  // The grains on the long step land at its end, with the flow at their new position; each
  // grain's allowance starts from its motion bound now.
#pragma omp for schedule(static)
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (landing_ && inFlight_[i]) {
      landGrain(i, landTau_);
      fluidAt(i);
    }
    inFlight_[i] = 0;
    exceeded_[i] = 0;
    blockMotion_[i] = motion_[i];
  }
  // The next block's long steps: each grain reads the others' positions and writes only
  // its own entries.
  const double H = static_cast<double>(params_.longStepRatio) * params_.dt;
  const double allowance = longStepAllowance();
  const bool track = neighbours_.canTrack(grains_.size());
  std::size_t count = 0;
#pragma omp for schedule(static) nowait
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double bound = freeFlightBound(flightStart(i), grains_.radius[i], H);
    if (!(bound <= allowance)) continue;
    flightBound_[i] = bound;
    if (!flightSafe(i, true)) continue;
    inFlight_[i] = 1;
    const double moved = track ? std::sqrt(neighbours_.displacementSq(i, grains_.pos[i])) : 0.0;
    flightDispSq_[i] = (moved + bound) * (moved + bound);
    ++count;
  }
#pragma omp atomic
  flightCount_ += count;
#pragma omp barrier
  // The active grains in index order, and the largest displacement bound of those on a long
  // step, for the drift pass.
#pragma omp single nowait
  {
    active_.clear();
    flightMaxDispSq_ = 0.0;
    for (std::size_t i = 0; i < inFlight_.size(); ++i) {
      if (inFlight_[i])
        flightMaxDispSq_ = std::max(flightMaxDispSq_, flightDispSq_[i]);
      else
        active_.push_back(static_cast<std::uint32_t>(i));
    }
  }
  // The region's end is the barrier that closes this pass.
}

double World::kineticEnergy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < grains_.size(); ++i) {
    e += 0.5 * grains_.mass[i] * grains_.vel[i].squaredNorm();
    e += 0.5 * grains_.angMom[i].dot(grains_.omega[i]);
  }
  return e;
}

}  // namespace kerf::dem
