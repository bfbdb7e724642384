// Determinism at a size where every OpenMP loop of the DEM step runs in parallel (as Box2D's
// determinism test does): 400 randomly turned SiC boxes in a walled, z-periodic channel
// with a sheared test flow, run on 1, 2 and 4 threads. The bytes of the state are hashed
// and compared with a golden value (since the leaner integrator of kerf 0.3.0), so a change
// that moves any bit of the dynamics (or makes it depend on the thread count) fails here.
//
// Regenerate (only when the dynamics is meant to change, and say so in the commit): run
//   build/release/tests/test_physics --gtest_filter='DeterminismGolden.*'
// and copy the hash it prints on failure into kGoldenHash. The value holds for this
// compiler and libm (x86-64, GCC 12, glibc 2.36, no -march): another libm may round the
// scene's sin/cos/sqrt differently.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <span>

#include "kerf/dem/state_hash.hpp"
#include "kerf/geom/random.hpp"
#include "world_fixture.hpp"

using namespace kerf;

namespace {
constexpr double kUm = 1e-6;
constexpr std::uint64_t kGoldenHash = 0xa1137c153d3f5beeULL;  // the lean integrator

// A uniform shear flow along the wire axis, u_z = rate * y, shared among the team like the
// slurry's (orphaned `omp for`); it records the largest team it ran in.
// With byRange, the step evaluates it inside the drift pass, range by range (as the
// slurry), instead of after a barrier: the flow is the same, and so must be every bit.
class ShearFlow : public dem::FluidField {
 public:
  int largestTeam = 0;
  bool byRange = false;
  void evaluate(dem::GrainStore& g, const dem::WireState&) override {
    const auto n = static_cast<std::ptrdiff_t>(g.size());
#pragma omp single
    largestTeam = std::max(largestTeam, omp_get_num_threads());
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) at(g, static_cast<std::size_t>(i));
  }
  bool evaluatesByRange() const override {
    return byRange;
  }
  void evaluateRange(dem::GrainStore& g, const dem::WireState&, std::size_t begin,
                     std::size_t end) override {
    for (std::size_t i = begin; i < end; ++i) at(g, i);
  }

 private:
  static void at(dem::GrainStore& g, std::size_t i) {
    g.fluidVel[i] = Vec3(0.0, 0.0, 2e5 * g.pos[i].y());
    g.fluidRot[i] = Vec3(1e5, 0.0, 0.0);
  }
};

struct SceneRun {
  std::uint64_t hash = 0;
  int largestTeam = 0;
  std::size_t grains = 0, pairs = 0, contacts = 0;
  std::uint64_t separationTests = 0, separationSkips = 0;
  double wireVelocityY = 0.0;
  std::uint64_t longGrainSteps = 0, recalls = 0;
  std::uint64_t exactContacts = 0, carriedContacts = 0;
};

// `movingWire` adds a free wire prism that starts 0.1 um above the top boxes at 20 m/s
// downwards (no damping, no load: only contacts slow it), so the wire's motion bound is
// exercised too; the golden scene has a fixed wire and no wire piece.
// `longStepRatio` > 1: the multi-rate integrator (the flow then evaluated by range, which it
// needs) on a looser packing: the same boxes on every other site of a lattice twice as long
// along z (period 100 um), so that most of them start apart. `refreshSteps` > 1: contact
// geometry carried between exact evaluations (at most that many steps apart).
SceneRun runScene(int threads, bool skipSeparations = true, bool movingWire = false,
                  bool fluidByRange = false, int longStepRatio = 1, int refreshSteps = 1) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  const bool loose = longStepRatio > 1;
  const double L = (loose ? 100 : 50) * kUm;
  // Softened contacts (E* x 0.01) for a time step at which the boxes meet within the run.
  dem::WorldParams p = kerf::testing::params(L, 5e-10, 0.5, 0.3, 0.5e-6);
  p.pairs = dem::PairTable(0.01, 0.3, 0.5);
  p.longStepRatio = longStepRatio;
  p.geometryRefreshSteps = refreshSteps;
  dem::World w(p);
  kerf::testing::addBrick(w, Vec3(-30 * kUm, -10 * kUm, 0.0), Vec3(30 * kUm, 0.0, L));
  kerf::testing::addBrick(w, Vec3(-30 * kUm, 0.0, 0.0), Vec3(-20 * kUm, 30 * kUm, L), true, 1);
  kerf::testing::addBrick(w, Vec3(20 * kUm, 0.0, 0.0), Vec3(30 * kUm, 30 * kUm, L), true, 2);
  geom::Rng rng(13);
  for (int ix = 0; ix < 8; ++ix)
    for (int iy = 0; iy < 5; ++iy)
      for (int iz = 0; iz < (loose ? 20 : 10); ++iz) {
        if (loose && (ix + iy + iz) % 2 != 0) continue;
        const Vec3 half(rng.uniform(1.6, 2.1) * kUm, rng.uniform(1.6, 2.1) * kUm,
                        rng.uniform(1.6, 2.1) * kUm);
        const Vec3 pos((-17.5 + 5.0 * ix) * kUm, (2.6 + 4.8 * iy) * kUm, (2.5 + 5.0 * iz) * kUm);
        const std::size_t i =
            kerf::testing::addGrain(w, geom::ConvexPolyhedron::box(half), dem::kSiliconCarbide, pos,
                                    2.0 * rng.unitVector(), rng.rotation(), 1e5 * rng.unitVector());
        w.grains().dragLin[i] = 1e-9;  // Stokes-like coefficients: the flow acts
        w.grains().dragRot[i] = 1e-20;
      }
  auto& g = w.grains();
  g.externalForce.assign(g.size(), Vec3::Zero());
  for (std::size_t i = 0; i < g.size(); ++i) g.externalForce[i] = Vec3(0.0, -1e4 * g.mass[i], 0.0);
  w.wire().free = false;
  if (movingWire) {
    const double rw = 4 * kUm;
    dem::Piece wire;
    wire.shape = w.addShape(geom::ConvexPolyhedron::prism(16, rw, 0.5 * L + kUm));
    wire.material = dem::kSteel;
    wire.kind = dem::PieceKind::Wire;
    wire.spansZ = true;
    w.pieces().push_back(wire);
    dem::WireState& ws = w.wire();
    ws.free = true;
    ws.mass = 1e3 * dem::kMaterials[dem::kSteel].density * rw * rw * L;  // a few boxes' worth
    ws.position = Vec3(0.0, 28.0 * kUm, 0.5 * L);
    ws.velocity = Vec3(0.0, -20.0, 5.0);
  }
  ShearFlow flow;
  flow.byRange = fluidByRange || longStepRatio > 1;
  w.setFluid(&flow);
  w.setSeparationSkipping(skipSeparations);
  w.prepare();
  for (int s = 0; s < 150; ++s) w.step();
  w.landLongSteps();  // the grains on a long step at their state now (none when m is 1)
  SceneRun r;
  r.grains = g.size();
  r.pairs = w.grainPairs().size() + w.largePairs().size();
  r.contacts = w.stats().contacts;
  r.largestTeam = flow.largestTeam;
  r.separationTests = w.stats().separationTests;
  r.separationSkips = w.stats().separationSkips;
  r.wireVelocityY = w.wire().velocity.y();
  r.longGrainSteps = w.stats().longGrainSteps;
  r.recalls = w.stats().longStepRecalls;
  r.exactContacts = w.stats().exactContacts;
  r.carriedContacts = w.stats().carriedContacts;
  dem::StateHash h;
  h.add(std::span<const Vec3>(g.pos));
  h.add(std::span<const Vec3>(g.vel));
  h.add(std::span<const Vec3>(g.angMom));
  h.add(std::span<const Quat>(g.rot));
  h.add(std::span<const Vec3>(g.force));
  h.add(std::span<const Vec3>(g.torque));
  for (const auto& ps : w.grainPairs()) h.add(std::span<const Vec3>(&ps.spring, 1));
  for (const auto& ps : w.largePairs()) h.add(std::span<const Vec3>(&ps.spring, 1));
  if (movingWire) {  // (not in the golden scene's hash: its wire is fixed)
    h.add(std::span<const Vec3>(&w.wire().position, 1));
    h.add(std::span<const Vec3>(&w.wire().velocity, 1));
  }
  r.hash = h.h;
  omp_set_num_threads(before);
  return r;
}
}  // namespace

TEST(DeterminismGolden, ParallelStepsGiveTheGoldenBytesOnOneTwoAndFourThreads) {
  for (int t : {1, 2, 4}) {
    const SceneRun r = runScene(t);
    SCOPED_TRACE(t);
    // Every loop parallel: more grains and candidate pairs than the serial threshold, and
    // the step's region really ran with t threads (the flow saw the team).
    EXPECT_GT(static_cast<std::ptrdiff_t>(r.grains), dem::kParallelMin);
    EXPECT_GT(static_cast<std::ptrdiff_t>(r.pairs), dem::kParallelMin);
    EXPECT_EQ(r.largestTeam, t);
    EXPECT_GT(r.contacts, 100u);  // a dense packing: the narrow phase has real work
    char hex[32];
    std::snprintf(hex, sizeof hex, "0x%016llx", static_cast<unsigned long long>(r.hash));
    EXPECT_EQ(r.hash, kGoldenHash) << "state hash " << hex << " on " << t << " threads";
  }
}

TEST(DeterminismGolden, AFluidEvaluatedInTheDriftPassGivesTheGoldenBytes) {
  for (int t : {1, 2}) {
    SCOPED_TRACE(t);
    EXPECT_EQ(runScene(t, true, false, true).hash, kGoldenHash);
  }
}

// A separation proved at an earlier step stands without a new test while the two bodies'
// motion bounds stay below its gap (World::evaluatePair). That must change no bit: the same
// scene with every pair tested at every step gives the same hash, while the skip does
// spare most of the tests (here the boxes fall, collide and tumble in a shear flow, so pairs
// approach and separate throughout the run).
TEST(DeterminismGolden, SkippingProvedSeparationsChangesNoBit) {
  const SceneRun tested = runScene(2, false);
  const SceneRun skipped = runScene(2, true);
  EXPECT_EQ(tested.hash, skipped.hash);
  EXPECT_EQ(tested.contacts, skipped.contacts);
  EXPECT_EQ(tested.separationSkips, 0U);
  EXPECT_EQ(tested.separationTests, skipped.separationTests);
  // Most neighbour pairs of a falling packing are apart by more than a step's motion.
  EXPECT_GT(skipped.separationSkips, skipped.separationTests / 2);
  std::printf("separation tests %llu, skipped %llu\n",
              static_cast<unsigned long long>(skipped.separationTests),
              static_cast<unsigned long long>(skipped.separationSkips));
}

// The same with a free wire moving into the boxes: its motion bound (the grain-wire pairs'
// skips) must keep every bit as well.
TEST(DeterminismGolden, SkippingProvedSeparationsChangesNoBitWithAMovingWire) {
  const SceneRun tested = runScene(2, false, true);
  const SceneRun skipped = runScene(2, true, true);
  EXPECT_EQ(tested.hash, skipped.hash);
  EXPECT_EQ(tested.contacts, skipped.contacts);
  EXPECT_EQ(tested.separationSkips, 0U);
  EXPECT_GT(skipped.separationSkips, skipped.separationTests / 2);
  // The wire reached the boxes: with no load and no damping only contacts change its speed
  // (-0.025 m/s by the end here; 1 mm/s is far above round-off and far below that).
  EXPECT_GT(skipped.wireVelocityY, -20.0 + 1e-3);
}

// The multi-rate integrator (integrator.long_step_ratio, blocks of 10 steps) with the moving
// wire: the boxes that touch nothing within a block take one long step, the others the
// contact step; the wire, 100 nm a block, recalls those beside it. The state is the same on 1,
// 2 and 4 threads.
TEST(DeterminismGolden, LongStepsGiveTheSameBytesOnOneTwoAndFourThreads) {
  constexpr std::uint64_t kGoldenLongStepHash = 0xb057d81184a375caULL;
  for (int t : {1, 2, 4}) {
    SCOPED_TRACE(t);
    const SceneRun r = runScene(t, true, true, true, 10);
    EXPECT_EQ(r.largestTeam, t);
    // Some grains flew and some were called back: both paths ran.
    EXPECT_GT(r.longGrainSteps, 1000u);
    EXPECT_GT(r.recalls, 0u);
    char hex[32];
    std::snprintf(hex, sizeof hex, "0x%016llx", static_cast<unsigned long long>(r.hash));
    EXPECT_EQ(r.hash, kGoldenLongStepHash) << "state hash " << hex << " on " << t << " threads";
    std::printf("%d threads: %llu long grain-steps of %zu x 150, %llu recalls, hash %s\n", t,
                static_cast<unsigned long long>(r.longGrainSteps), r.grains,
                static_cast<unsigned long long>(r.recalls), hex);
  }
}

// Contact geometry carried between exact evaluations (contact.geometry_refresh_steps 10,
// combined with the multi-rate integrator and the moving wire): the same bytes on 1, 2 and 4
// threads, and a state of its own (the carried overlaps are approximations).
TEST(DeterminismGolden, CarriedGeometryGivesTheSameBytesOnOneTwoAndFourThreads) {
  constexpr std::uint64_t kGoldenCarriedHash = 0x28eb94015b41d3e8ULL;
  const SceneRun exact = runScene(2, true, true, true, 10, 1);
  for (int t : {1, 2, 4}) {
    SCOPED_TRACE(t);
    const SceneRun r = runScene(t, true, true, true, 10, 10);
    EXPECT_EQ(r.largestTeam, t);
    // Both paths ran: contacts carried and contacts computed exactly.
    EXPECT_GT(r.carriedContacts, r.exactContacts / 4);
    EXPECT_GT(r.exactContacts, 0u);
    EXPECT_EQ(exact.carriedContacts, 0u);
    EXPECT_NE(r.hash, exact.hash);
    char hex[32];
    std::snprintf(hex, sizeof hex, "0x%016llx", static_cast<unsigned long long>(r.hash));
    EXPECT_EQ(r.hash, kGoldenCarriedHash) << "state hash " << hex << " on " << t << " threads";
    std::printf("%d threads: %llu exact and %llu carried contact evaluations, hash %s\n", t,
                static_cast<unsigned long long>(r.exactContacts),
                static_cast<unsigned long long>(r.carriedContacts), hex);
  }
}
