#pragma once
// Pairwise overlap of the grains of a world (periodic in z): the placement tests' check.
#include <cmath>
#include <cstddef>

#include "kerf/dem/world.hpp"
#include "kerf/geom/intersection.hpp"

namespace kerf::testing {

struct GrainOverlaps {
  int close = 0;                       // pairs whose bounding spheres overlap (the exact test ran)
  int overlapping = 0;                 // pairs whose polyhedra overlap with a positive volume
  std::size_t firstI = 0, firstJ = 0;  // the first overlapping pair, for the message
};

/// Every pair of grains, with the nearest periodic image along z of period `L` [m].
inline GrainOverlaps grainOverlaps(const dem::World& w, double L) {
  GrainOverlaps out;
  const dem::GrainStore& g = w.grains();
  for (std::size_t i = 0; i < g.size(); ++i)
    for (std::size_t j = i + 1; j < g.size(); ++j) {
      Vec3 d = g.pos[j] - g.pos[i];
      d.z() -= L * std::round(d.z() / L);
      if (d.norm() >= g.radius[i] + g.radius[j]) continue;
      ++out.close;
      const Pose a{g.pos[i], g.rot[i]}, b{g.pos[i] + d, g.rot[j]};
      const geom::ContactGeometry cg =
          geom::intersect(w.shapes()[g.shape[i]], a, w.shapes()[g.shape[j]], b);
      if (cg.overlapping && cg.volume > 0.0 && out.overlapping++ == 0) {
        out.firstI = i;
        out.firstJ = j;
      }
    }
  return out;
}

}  // namespace kerf::testing
