// `kerf bench --scene box`: grains poured into a box under gravity and settled, the scene
// other DEM codes benchmark.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "kerf/bench/scenes.hpp"
#include "kerf/dem/contact_law.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/geom/random.hpp"
#include "kerf/saw/params.hpp"

namespace kerf::bench {
namespace {

// ---------------------------------------------------------------------------------------
// box: N grains of the preset (grit, shapes, lower size bound, contact model) in a closed
// steel box of width W in x and z, a floor at y = 0, open at the top; gravity along -y as
// an external force m g on every grain. z is periodic in dem::World: a single wall slab
// across z = 0 closes both ends (its periodic image is the far wall). The grains start at
// random, non-overlapping positions and orientations (random sequential addition) at about
// kStartFraction of the box's volume up to the fill height, fall and settle during the
// warm-up. Gravity is scaled (default 1e7 m/s^2): at 9.81 m/s^2 an F800 grain needs about
// 10^8 DEM steps to fall its own height at this time step; the cost of a step depends on
// the packing (contacts per grain), not on g. No fluid: a dry packing, like other codes'.
constexpr double kSettledFraction = 0.5;  // guess for the box width (a bed about W high)
constexpr double kStartFraction = 0.35;
constexpr int kPlacementTries = 5000;

// Random sequential addition of `grains` into the box of width W (walls of thickness t,
// period L of the world) up to the fill height, which grows by 5 % whenever a grain finds
// no free spot (only in boxes too small for their grains). Returns the mean grain mass.
double placeBoxGrains(dem::World& world, std::vector<geom::Grain>& grains, geom::Rng& rng, double W,
                      double t, double& fill) {
  dem::GrainStore& g = world.grains();
  g.reserve(grains.size());
  const double L = world.params().periodLength;
  double meanMass = 0.0;
  const double rho = dem::kMaterials[dem::kSiliconCarbide].density;
  for (geom::Grain& grain : grains) {
    const std::uint32_t shape = world.addShape(std::move(grain.shape));
    const geom::ConvexPolyhedron& s = world.shapes()[shape];
    const double r = s.circumradius();
    Vec3 p;
    Quat q;
    for (int attempt = 0;; ++attempt) {
      if (attempt == kPlacementTries) {
        fill *= 1.05;
        attempt = 0;
      }
      p = Vec3(rng.uniform(r, W - r), rng.uniform(r, std::max(r, fill - r)),
               rng.uniform(t + r, L - t - r));
      q = rng.rotation();
      bool clear = true;
      for (std::size_t j = 0; j < g.size() && clear; ++j) {
        if ((g.pos[j] - p).norm() >= g.radius[j] + r) continue;
        const geom::ContactGeometry cg =
            geom::intersect(s, Pose{p, q}, world.shapes()[g.shape[j]], Pose{g.pos[j], g.rot[j]});
        clear = !(cg.overlapping && cg.volume > 0.0);
      }
      if (clear) break;
    }
    const auto& mp = s.massProperties();
    const double m = rho * mp.volume;
    g.add(static_cast<std::uint32_t>(g.size()), shape, dem::kSiliconCarbide,
          static_cast<std::uint8_t>(grain.shapeClass), m, r, 0.5 * grain.dEq,
          rho * mp.principalMoments, p, q);
    meanMass += m / static_cast<double>(grains.size());
  }
  return meanMass;
}

}  // namespace

BoxScene makeBox(const Options& o, const Config& c) {
  BoxScene b;
  const saw::ProcessParams p(c);  // the preset's grains and contact model in SI
  geom::GritDistribution sizes(*p.grains.grit);
  if (p.grains.minDiameter > 0.0) sizes.setLowerBound(p.grains.minDiameter);
  b.d50 = sizes.median();
  geom::Rng rng(p.seed);
  std::vector<geom::Grain> grains;
  double volume = 0.0, rMax = 0.0;
  for (int i = 0; i < o.grains; ++i) {
    grains.push_back(geom::drawGrain(p.grains.mode, sizes, p.grains.shape, rng));
    volume += grains.back().shape.volume();
    rMax = std::max(rMax, grains.back().shape.circumradius());
  }

  const double skin = p.contact.skin;
  const double W = std::max(std::cbrt(volume / kSettledFraction), 4.0 * rMax);
  const double t = 2.0 * rMax + skin;  // wall thickness: no pair across a wall
  // Steel walls, no wire: the contact model without the process's wire friction.
  const dem::WorldParams wp = p.worldParams(W + 2.0 * t, false);
  b.world = std::make_unique<dem::World>(wp);
  dem::World& world = *b.world;
  const double L = wp.periodLength;
  b.width = W;

  // Random sequential addition inside the box up to the fill height.
  double fill = volume / (kStartFraction * W * W);
  b.meanMass = placeBoxGrains(world, grains, rng, W, t, fill);
  const dem::GrainStore& g = world.grains();
  // Gravity m g on every grain (an Applied array: one entry per grain once in use).
  world.grains().externalForce.resize(g.size());
  for (std::size_t i = 0; i < g.size(); ++i)
    world.grains().externalForce[i] = Vec3(0.0, -g.mass[i] * o.gravity, 0.0);
  b.fillHeight = fill;
  b.height = fill + 2.0 * rMax;
  // Walls, up to above the fill: floor, two x walls (span the period along z), the z slab
  // at z = 0.
  auto wall = [&](const Vec3& lo, const Vec3& hi, bool spansZ) {
    dem::Piece pc;
    pc.shape = world.addShape(geom::ConvexPolyhedron::box(0.5 * (hi - lo)));
    pc.material = dem::kSteel;
    pc.kind = dem::PieceKind::Ingot;
    pc.pose.position = 0.5 * (lo + hi);
    pc.spansZ = spansZ;
    world.pieces().push_back(pc);
  };
  const double zLo = -t, zHi = L + t;  // beyond the period for the spanning walls
  wall(Vec3(-t, -t, zLo), Vec3(W + t, 0.0, zHi), true);
  wall(Vec3(-t, 0.0, zLo), Vec3(0.0, b.height, zHi), true);
  wall(Vec3(W, 0.0, zLo), Vec3(W + t, b.height, zHi), true);
  wall(Vec3(-t, -t, -t), Vec3(W + t, b.height, t), false);

  // Time step as the process sets it (MODEL.md 1): C min sqrt(m / k_ref) over the grains,
  // with the stiffer of the grain-grain and grain-wall moduli.
  double dt = p.dtGiven;
  if (dt <= 0.0) {
    const double e = std::max(wp.pairs(dem::kSiliconCarbide, dem::kSiliconCarbide).effectiveModulus,
                              wp.pairs(dem::kSiliconCarbide, dem::kSteel).effectiveModulus);
    dt = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < g.size(); ++i)
      dt = std::min(dt, dem::contactTimeStep(wp.normalLaw, g.mass[i], e, g.lc[i], p.dtSafety));
  }
  world.setTimeStep(dt);
  world.prepare();
  return b;
}

}  // namespace kerf::bench
