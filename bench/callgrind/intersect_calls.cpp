// A fixed workload of intersect() calls for instruction counts (bench/README.md, "A vertex
// tip's first cut"): 512 shallow contacts of each kind the DEM step sees, F800 grain on
// grain, on an ingot element (a 15 um x 10 um x 1 mm brick) and on the wire (a 64-sided
// prism of radius 70 um), each found by bisection along a random direction and pressed in
// by 10^U(-4, -1.3) of the grain's diameter. Each kind runs in its own function, so that
//   valgrind --tool=callgrind --toggle-collect='*runSet*' build/release/bench/kerf_intersect_calls
// counts the instructions of each kind's calls alone (inclusive cost / calls).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "kerf/geom/grains.hpp"
#include "kerf/geom/intersection.hpp"

using namespace kerf;        // NOLINT(google-build-using-namespace): a tool, not a library
using namespace kerf::geom;  // NOLINT(google-build-using-namespace)

namespace {

struct Press {
  const ConvexPolyhedron* a;
  const ConvexPolyhedron* b;
  Pose pa, pb;
};

struct Bodies {
  std::vector<Grain> grains;
  ConvexPolyhedron brick, wire;
};

enum class Kind { kGrain = 0, kBrick = 1, kWire = 2 };

std::vector<Press> shallowPresses(const Bodies& s, Kind kind) {
  Rng rng(7 + static_cast<int>(kind));
  std::vector<Press> out;
  while (out.size() < 512) {
    const Grain& g = s.grains[rng.next() % s.grains.size()];
    const ConvexPolyhedron* other = &s.wire;
    if (kind == Kind::kGrain) other = &s.grains[rng.next() % s.grains.size()].shape;
    if (kind == Kind::kBrick) other = &s.brick;
    Pose po;
    if (kind == Kind::kGrain) {
      po.position = Vec3(1e-6, -2e-6, 3e-6);
      po.rotation = rng.rotation();
    }
    Vec3 target = po.position;
    Vec3 dir = rng.unitVector();
    const double rg = g.shape.circumradius();
    double lo = 0.0, hi = rg + other->circumradius();
    if (kind == Kind::kBrick) {  // into the brick's inner face y = 0 from below
      target = Vec3(rng.uniform(0.0, 15e-6), 0.0, rng.uniform(-4e-4, 4e-4));
      dir = Vec3(rng.uniform(-0.3, 0.3), -1.0, rng.uniform(-0.3, 0.3)).normalized();
      lo = -rg;
      hi = rg;
    } else if (kind == Kind::kWire) {  // onto the wire from outside, radially
      const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
      dir = Vec3(std::cos(phi), std::sin(phi), 0.0);
      target = Vec3(0.0, 0.0, rng.uniform(-4e-4, 4e-4));
      hi = 70e-6 + rg;
    }
    Pose pg;
    pg.rotation = rng.rotation();
    hi = firstTouch(g.shape, pg, *other, po, target, dir, lo, hi, 60).hi;
    pg.position = target + (hi - std::pow(10.0, rng.uniform(-4.0, -1.3)) * g.dEq) * dir;
    if (intersect(g.shape, pg, *other, po).overlapping) out.push_back({&g.shape, other, pg, po});
  }
  return out;
}

volatile double sink;

double runSet(const std::vector<Press>& v, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const Press& p = v[static_cast<std::size_t>(i) % v.size()];
    s += intersect(*p.a, p.pa, *p.b, p.pb).volume;
  }
  return s;
}
// One function per kind (not inlined, not merged as identical code), for callgrind's
// --toggle-collect.
__attribute__((noinline, noipa)) double runSetGrainGrain(const std::vector<Press>& v, int n) {
  return runSet(v, n);
}
__attribute__((noinline, noipa)) double runSetGrainBrick(const std::vector<Press>& v, int n) {
  return runSet(v, n);
}
__attribute__((noinline, noipa)) double runSetGrainWire(const std::vector<Press>& v, int n) {
  return runSet(v, n);
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 10240;
  if (n < 1) {
    std::fprintf(stderr, "usage: kerf_intersect_calls [CALLS_PER_KIND >= 1]\n");
    return 2;
  }
  Bodies s;
  const GritDistribution dist(*findGrit("F800"));
  Rng rng(1);
  for (int i = 0; i < 64; ++i)
    s.grains.push_back(drawGrain(ShapeMode::Normal, dist, ShapeParams{}, rng));
  const std::vector<Vec2> quad = {{0, 0}, {15e-6, 0}, {15.5e-6, 10e-6}, {-0.5e-6, 10e-6}};
  s.brick = ConvexPolyhedron::extrudedPolygon(quad, -0.5e-3, 0.5e-3);
  s.wire = ConvexPolyhedron::prism(64, 70e-6, 0.5e-3);
  const auto gg = shallowPresses(s, Kind::kGrain);
  const auto gb = shallowPresses(s, Kind::kBrick);
  const auto gw = shallowPresses(s, Kind::kWire);
  const double v = runSetGrainGrain(gg, n) + runSetGrainBrick(gb, n) + runSetGrainWire(gw, n);
  sink = v;
  std::printf("%d calls per kind; summed overlap volume %.17g m^3\n", n, v);
  return 0;
}
