#pragma once
// grains.inflow_fill's move (docs/MODEL.md 5, "The inflow ahead of the wire"): the sectors
// ahead of the wire's centre (saw/inflow.hpp) below the inflow's volume fraction are
// filled with the waiting grains and with grains from behind the wire. A free function of
// the scene, so that a test can set any inflow fraction on any placement.
#include <cstddef>
#include <span>
#include <vector>

#include "kerf/dem/world.hpp"
#include "kerf/geom/random.hpp"
#include "kerf/saw/ingot_profile.hpp"
#include "kerf/saw/params.hpp"
#include "kerf/saw/setup.hpp"

namespace kerf::saw {

struct InflowFill {
  int movedFromBehind = 0;  // grains taken from behind the wire's centre
  int placedAhead = 0;      // grains (waiting or from behind) placed in a sector ahead
};

/// Brings each sector ahead of the wire's centre towards `inflowFraction` of its gap's
/// volume. Donors: the ids in `waiting` (grains out of the zone), then grains behind the
/// wire's centre, the farthest behind first, until the summed deficit is offered. The
/// sector with the largest deficit takes the next donor while its deficit exceeds half the
/// donor's volume; a sector where a donor does not fit takes no more. `waiting` receives
/// the donors that did not go ahead. The grains' drag coefficients are the caller's.
InflowFill fillAhead(dem::World& world, const IngotProfile& profile, const ProcessParams& p,
                     std::span<const GrainTemplate> templates, double inflowFraction,
                     std::vector<std::size_t>& waiting, geom::Rng& rng);

}  // namespace kerf::saw
