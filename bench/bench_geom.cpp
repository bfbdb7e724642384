// Micro-benchmarks of the geometry kernel's hot paths (bench/README.md):
// overlapping F800 grain pairs, cached rejection of separated neighbours, a grain against
// an ingot element (a 10 um x 15 um x 1 mm brick); and the whole contact kernel, intersect()
// plus the contact law, for each normal law (MODEL.md 1).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include "kerf/dem/contact_law.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/geom/intersection.hpp"

using namespace kerf;
using namespace kerf::geom;

namespace {

struct PairSet {
  std::vector<Grain> grains;
  struct Pair {
    int a, b;
    Pose pa, pb;
    SeparationCache cache;
  };
  std::vector<Pair> pairs;
};

std::vector<Grain> f800Grains(int n, std::uint64_t seed) {
  const GritDistribution dist(*findGrit("F800"));
  Rng rng(seed);
  std::vector<Grain> g;
  for (int i = 0; i < n; ++i) g.push_back(drawGrain(ShapeMode::Normal, dist, ShapeParams{}, rng));
  return g;
}

Pose randomPose(Rng& rng, const Vec3& p) {
  Pose pose;
  pose.position = p;
  pose.rotation = rng.rotation();
  return pose;
}

// Overlapping pairs as a DEM step sees them: found the first touch along a random
// direction by bisection, then pushed in by a depth up to 5 % of d (overlap volumes of
// ~0.01-1 % of a grain, the range MODEL.md 1 allows before its overlap guard warns).
const PairSet& demOverlapPairs() {
  static const PairSet set = [] {
    PairSet s;
    s.grains = f800Grains(64, 1);
    Rng rng(2);
    while (s.pairs.size() < 512) {
      const int a = static_cast<int>(rng.next() % s.grains.size());
      const int b = static_cast<int>(rng.next() % s.grains.size());
      const auto& A = s.grains[a].shape;
      const auto& B = s.grains[b].shape;
      const Pose pa = randomPose(rng, Vec3::Zero());
      const Vec3 dir = rng.unitVector();
      Pose pb = randomPose(rng, Vec3::Zero());
      const double hi =
          firstTouch(B, pb, A, pa, Vec3::Zero(), dir, 0.0, A.circumradius() + B.circumradius(), 50)
              .hi;
      pb.position = (hi - rng.uniform(0.0, 0.05) * s.grains[b].dEq) * dir;
      if (intersect(A, pa, B, pb).overlapping) s.pairs.push_back({a, b, pa, pb, {}});
    }
    return s;
  }();
  return set;
}

// Deep overlaps: centre distance 0.3-0.9 of the sum of circumradii (many planes cut).
const PairSet& deepOverlapPairs() {
  static const PairSet set = [] {
    PairSet s;
    s.grains = f800Grains(64, 1);
    Rng rng(2);
    while (s.pairs.size() < 512) {
      const int a = static_cast<int>(rng.next() % s.grains.size());
      const int b = static_cast<int>(rng.next() % s.grains.size());
      const double rs = s.grains[a].shape.circumradius() + s.grains[b].shape.circumradius();
      const Pose pa = randomPose(rng, Vec3::Zero());
      const Pose pb = randomPose(rng, rng.unitVector() * rng.uniform(0.3, 0.9) * rs);
      if (intersect(s.grains[a].shape, pa, s.grains[b].shape, pb).overlapping)
        s.pairs.push_back({a, b, pa, pb, {}});
    }
    return s;
  }();
  return set;
}

// Close neighbours that do not touch: the bounding spheres overlap, a plane separates
// them; the cache has been filled by one earlier call (the previous time step).
PairSet& separatedPairs() {
  static PairSet set = [] {
    PairSet s;
    s.grains = f800Grains(64, 3);
    Rng rng(4);
    while (s.pairs.size() < 512) {
      const int a = static_cast<int>(rng.next() % s.grains.size());
      const int b = static_cast<int>(rng.next() % s.grains.size());
      const double rs = s.grains[a].shape.circumradius() + s.grains[b].shape.circumradius();
      const Pose pa = randomPose(rng, Vec3::Zero());
      const Pose pb = randomPose(rng, rng.unitVector() * rng.uniform(0.6, 1.0) * rs);
      SeparationCache cache;
      if (provablySeparated(s.grains[a].shape, pa, s.grains[b].shape, pb, cache) && cache.valid)
        s.pairs.push_back({a, b, pa, pb, cache});
    }
    return s;
  }();
  return set;
}

void runIntersect(benchmark::State& state, const PairSet& s) {
  std::size_t i = 0;
  double vol = 0.0;
  for (auto _ : state) {
    const auto& p = s.pairs[i];
    const auto g = intersect(s.grains[p.a].shape, p.pa, s.grains[p.b].shape, p.pb);
    benchmark::DoNotOptimize(g);
    i = (i + 1) % s.pairs.size();
  }
  for (const auto& p : s.pairs)
    vol += intersect(s.grains[p.a].shape, p.pa, s.grains[p.b].shape, p.pb).volume /
           std::min(s.grains[p.a].shape.volume(), s.grains[p.b].shape.volume());
  state.counters["mean_V_over_Vgrain"] = vol / s.pairs.size();
  state.SetItemsProcessed(state.iterations());
}

void BM_IntersectOverlappingF800(benchmark::State& state) {
  runIntersect(state, demOverlapPairs());
}
BENCHMARK(BM_IntersectOverlappingF800);

void BM_IntersectDeepOverlapF800(benchmark::State& state) {
  runIntersect(state, deepOverlapPairs());
}
BENCHMARK(BM_IntersectDeepOverlapF800);

void BM_CachedRejectionF800(benchmark::State& state) {
  auto& s = separatedPairs();
  std::size_t i = 0;
  for (auto _ : state) {
    auto& p = s.pairs[i];
    benchmark::DoNotOptimize(
        provablySeparated(s.grains[p.a].shape, p.pa, s.grains[p.b].shape, p.pb, p.cache));
    i = (i + 1) % s.pairs.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CachedRejectionF800);

// The same pairs with no cached axis: what a new neighbour pair costs once.
void BM_UncachedRejectionF800(benchmark::State& state) {
  auto& s = separatedPairs();
  std::size_t i = 0;
  for (auto _ : state) {
    auto& p = s.pairs[i];
    SeparationCache fresh;
    benchmark::DoNotOptimize(
        provablySeparated(s.grains[p.a].shape, p.pa, s.grains[p.b].shape, p.pb, fresh));
    i = (i + 1) % s.pairs.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_UncachedRejectionF800);

// A grain (index into a set) at a pose, against one large body at the origin.
struct PosedGrain {
  int g;
  Pose pose;
};

void runPosed(benchmark::State& state, const std::vector<Grain>& grains,
              const std::vector<PosedGrain>& poses, const ConvexPolyhedron& body) {
  const Pose bodyPose;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = poses[i];
    benchmark::DoNotOptimize(intersect(grains[p.g].shape, p.pose, body, bodyPose));
    i = (i + 1) % poses.size();
  }
  state.SetItemsProcessed(state.iterations());
}

// Grains against the 64-sided wire (70 um, as the presets build it), in shallow contacts
// as in the channel: the first touch along the radius by bisection, then pressed in by up
// to 5 % of d. Arg 1 screens only the sides facing the grain (AxialSides), arg 0 every face.
void BM_IntersectGrainVsWire(benchmark::State& state) {
  static const auto setup = [] {
    auto wire = ConvexPolyhedron::prism(64, 70e-6, 0.5e-3);
    auto grains = f800Grains(64, 7);
    Rng rng(8);
    std::vector<PosedGrain> poses;
    while (poses.size() < 512) {
      const int g = static_cast<int>(rng.next() % grains.size());
      const double phi = rng.uniform(0.0, 6.283185307179586);
      const Vec3 dir(std::cos(phi), std::sin(phi), 0.0);
      Pose pose = randomPose(rng, Vec3::Zero());
      const double z = rng.uniform(-0.4e-3, 0.4e-3);
      const double hi = firstTouch(grains[g].shape, pose, wire, Pose{}, Vec3(0, 0, z), dir, 0.0,
                                   70e-6 + grains[g].shape.circumradius(), 50)
                            .hi;
      pose.position = (hi - rng.uniform(0.0, 0.05) * grains[g].dEq) * dir + Vec3(0, 0, z);
      if (intersect(grains[g].shape, pose, wire, Pose{}).overlapping) poses.push_back({g, pose});
    }
    auto plain = wire;
    plain.dropAxialSides();
    return std::make_tuple(std::move(wire), std::move(plain), std::move(grains), std::move(poses));
  }();
  const auto& [wire, plain, grains, poses] = setup;
  runPosed(state, grains, poses, state.range(0) != 0 ? wire : plain);
}
BENCHMARK(BM_IntersectGrainVsWire)->Arg(0)->Arg(1);

// An ingot element: a 15 um profile segment extruded 10 um outward and 1 mm along z;
// grains pressed into its inner face (y = 0) by up to a third of their size.
void BM_IntersectGrainVsBrick(benchmark::State& state) {
  static const auto setup = [] {
    const std::vector<Vec2> quad = {{0, 0}, {15e-6, 0}, {15.5e-6, 10e-6}, {-0.5e-6, 10e-6}};
    auto brick = ConvexPolyhedron::extrudedPolygon(quad, -0.5e-3, 0.5e-3);
    auto grains = f800Grains(64, 5);
    Rng rng(6);
    std::vector<PosedGrain> poses;
    while (poses.size() < 512) {
      const int g = static_cast<int>(rng.next() % grains.size());
      const double r = grains[g].shape.circumradius();
      const Pose pose = randomPose(
          rng, Vec3(rng.uniform(0, 15e-6), rng.uniform(-r, 0.3 * r), rng.uniform(-0.4e-3, 0.4e-3)));
      if (intersect(grains[g].shape, pose, brick, Pose{}).overlapping) poses.push_back({g, pose});
    }
    return std::make_tuple(std::move(brick), std::move(grains), std::move(poses));
  }();
  const auto& [brick, grains, poses] = setup;
  runPosed(state, grains, poses, brick);
}
BENCHMARK(BM_IntersectGrainVsBrick);

// The contact kernel of a DEM step for one touching grain pair: intersect() and then
// contactForce() with the given normal law (SiC on SiC, e = 0.5, mu = 0.3, a slow relative
// velocity, the pair's tangential spring kept between visits), on the DEM-like pairs.
void BM_ContactKernelF800(benchmark::State& state, dem::NormalLaw law) {
  const PairSet& s = demOverlapPairs();
  const dem::PairTable table(1.0, 0.3, 0.5);
  const dem::PairProperties& pp = table(dem::kSiliconCarbide, dem::kSiliconCarbide);
  const double rho = dem::kMaterials[dem::kSiliconCarbide].density;
  std::vector<Vec3> springs(s.pairs.size(), Vec3::Zero());
  const Vec3 relVel(0.01, -0.05, 0.02);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = s.pairs[i];
    const auto& A = s.grains[p.a];
    const auto& B = s.grains[p.b];
    const auto g = intersect(A.shape, p.pa, B.shape, p.pb);
    const double mA = rho * A.shape.volume(), mB = rho * B.shape.volume();
    const double lc = 0.5 * std::min(A.dEq, B.dEq);
    const auto f = dem::contactForce(g, relVel, pp, dem::ContactModel{law}, lc, mA * mB / (mA + mB),
                                     1e-10, springs[i]);
    benchmark::DoNotOptimize(f);
    i = (i + 1) % s.pairs.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_ContactKernelF800, nassauer_kuna, dem::NormalLaw::NassauerKuna);
BENCHMARK_CAPTURE(BM_ContactKernelF800, volumetric, dem::NormalLaw::Volumetric);

// The law alone on the same pairs' precomputed overlaps: what the normal sub-model, dashpot
// and tangential spring add to intersect().
void BM_ContactLawOnlyF800(benchmark::State& state, dem::NormalLaw law) {
  const PairSet& s = demOverlapPairs();
  std::vector<ContactGeometry> geoms;
  for (const auto& p : s.pairs)
    geoms.push_back(intersect(s.grains[p.a].shape, p.pa, s.grains[p.b].shape, p.pb));
  const dem::PairTable table(1.0, 0.3, 0.5);
  const dem::PairProperties& pp = table(dem::kSiliconCarbide, dem::kSiliconCarbide);
  std::vector<Vec3> springs(geoms.size(), Vec3::Zero());
  const Vec3 relVel(0.01, -0.05, 0.02);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto f = dem::contactForce(geoms[i], relVel, pp, dem::ContactModel{law}, 3e-6, 1e-13,
                                     1e-10, springs[i]);
    benchmark::DoNotOptimize(f);
    i = (i + 1) % geoms.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_ContactLawOnlyF800, nassauer_kuna, dem::NormalLaw::NassauerKuna);
BENCHMARK_CAPTURE(BM_ContactLawOnlyF800, volumetric, dem::NormalLaw::Volumetric);

void BM_MakeGrainF800(benchmark::State& state) {
  const GritDistribution dist(*findGrit("F800"));
  Rng rng(7);
  for (auto _ : state)
    benchmark::DoNotOptimize(drawGrain(ShapeMode::Normal, dist, ShapeParams{}, rng));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MakeGrainF800);

}  // namespace

BENCHMARK_MAIN();
