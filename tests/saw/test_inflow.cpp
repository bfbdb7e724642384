// The geometry of grains.inflow_fill (saw/inflow.hpp): the ray to the profile, the sectors
// ahead of the wire, and the gap and grain volumes per sector, against the initial kerf's
// exact geometry (a semicircle of 25 chords on a circle of R0 about the wire's centre).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "kerf/dem/materials.hpp"
#include "kerf/saw/inflow.hpp"
#include "kerf/saw/ingot_profile.hpp"

namespace kerf::saw {
namespace {

constexpr double kRw = 70e-6, kGap = 22e-6, kR0 = kRw + kGap;
constexpr int kFront = 25;

IngotProfile kerf() {
  return IngotProfile::initialKerf(Vec2(0, 0), kRw, kGap, 8, kFront);
}

TEST(InflowGeometry, RayMeetsTheFrontChordsAndTheFlanks) {
  const IngotProfile p = kerf();
  const auto v = p.vertices();
  // Towards a front vertex (angle pi - k pi/25): exactly R0; mid-chord: R0 cos(pi/50).
  // 1e-12 m against 92e-6 m: the round-off of the intersection's few products and of the
  // vertices' own cos/sin (1e-8 relative leaves a wide margin above the ~1e-15 expected).
  for (int k = 0; k <= kFront; ++k) {
    const double theta = M_PI - k * M_PI / kFront;
    EXPECT_NEAR(rayToProfile(v, Vec2(0, 0), theta), kR0, 1e-12) << k;
  }
  for (int k = 0; k < kFront; ++k) {
    const double theta = M_PI - (k + 0.5) * M_PI / kFront;
    EXPECT_NEAR(rayToProfile(v, Vec2(0, 0), theta), kR0 * std::cos(M_PI / (2 * kFront)), 1e-12)
        << k;
  }
  // From off the centre, sideways below the front: the flank at x = R0.
  EXPECT_NEAR(rayToProfile(v, Vec2(10e-6, -20e-6), 0.0), kR0 - 10e-6, 1e-12);
  // Straight down the open kerf: no crossing.
  EXPECT_EQ(rayToProfile(v, Vec2(0, 0), -M_PI / 2), std::numeric_limits<double>::infinity());
}

TEST(InflowGeometry, SectorsSplitTheHalfPlaneAheadOfTheWire) {
  const Vec2 c(1e-6, 2e-6);
  auto at = [&](double deg) -> Vec2 {
    return c + 50e-6 * Vec2(std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180));
  };
  EXPECT_EQ(inflowSector(at(10), c), 0);
  EXPECT_EQ(inflowSector(at(30), c), 1);
  EXPECT_EQ(inflowSector(at(89), c), 3);
  EXPECT_EQ(inflowSector(at(91), c), 4);
  EXPECT_EQ(inflowSector(at(170), c), 7);
  EXPECT_EQ(inflowSector(at(180), c), 7);  // on the line through the centre: ahead
  EXPECT_EQ(inflowSector(at(-5), c), -1);
  EXPECT_EQ(inflowSector(at(-90), c), -1);
}

TEST(InflowGeometry, GapVolumeIsTheHalfAnnulusUnderTheChords) {
  // The front half of the kerf polygon (25 triangles of the chords, R0^2 sin(pi/25) / 2
  // each) less the wire's half circle, times L. The midpoint rule in the angle over
  // 32 samples a sector integrates (r(theta)^2 - rw^2)/2 with r = R0 cos(pi/50) / cos(phi)
  // on each chord, smooth within a chord: a relative error below 1e-4 (measured 2e-5).
  const IngotProfile p = kerf();
  const double L = 100e-6;
  dem::GrainStore none;
  const SectorFill f = sectorFill(p.vertices(), Vec2(0, 0), kRw, L, none);
  double sum = 0.0;
  for (int s = 0; s < kInflowSectors; ++s) {
    sum += f.gap[s];
    EXPECT_EQ(f.grains[s], 0.0);
    // Mirror symmetry about the apex (the layout is symmetric; the mirrored sample angles
    // and vertices differ in the last bits of pi - theta, far below 1e-6 relative).
    EXPECT_NEAR(f.gap[s], f.gap[kInflowSectors - 1 - s], 1e-6 * f.gap[s]);
  }
  const double exact =
      (kFront * 0.5 * kR0 * kR0 * std::sin(M_PI / kFront) - 0.5 * M_PI * kRw * kRw) * L;
  EXPECT_NEAR(sum, exact, 1e-4 * exact);
}

TEST(InflowGeometry, GrainsCountInTheSectorOfTheirCentre) {
  const IngotProfile p = kerf();
  dem::GrainStore g;
  const double rho = dem::kMaterials[dem::kSiliconCarbide].density;
  auto put = [&](double deg, double volume) {
    const double r = 80e-6;
    const Vec3 pos(r * std::cos(deg * M_PI / 180), r * std::sin(deg * M_PI / 180), 0);
    g.add(static_cast<std::uint32_t>(g.size()), 0, dem::kSiliconCarbide, 0, rho * volume, 3e-6,
          2e-6, Vec3(1, 1, 1), pos, Quat::Identity());
  };
  put(100, 2e-16);  // sector 4
  put(110, 3e-16);  // sector 4
  put(5, 1e-16);    // sector 0
  put(-30, 7e-16);  // behind: no sector
  const SectorFill f = sectorFill(p.vertices(), Vec2(0, 0), kRw, 100e-6, g);
  // Volumes of ~1e-16 m^3 through mass = rho V and back: 1e-28 is 1e-12 relative, a few
  // thousand ulps, only round-off.
  EXPECT_NEAR(f.grains[4], 5e-16, 1e-28);
  EXPECT_NEAR(f.grains[0], 1e-16, 1e-28);
  double rest = 0.0;
  for (int s = 0; s < kInflowSectors; ++s) rest += (s == 0 || s == 4) ? 0.0 : f.grains[s];
  EXPECT_EQ(rest, 0.0);
  EXPECT_NEAR(grainVolume(g, 3), 7e-16, 1e-28);
}

TEST(InflowGeometry, OneSectorPerFrontPartition) {
  // grains.inflow_sectors = 25 on the 25-partition front: the same half annulus, now one
  // sector per chord; on a chord r(theta) = R0 cos(pi/50) / cos(phi), so a sector's widest
  // sample gap is at its ends (phi = +-pi/50 less half a sample step) and its narrowest
  // near the middle, R0 cos(pi/50) - rw.
  const IngotProfile p = kerf();
  const double L = 100e-6;
  dem::GrainStore none;
  const SectorFill f = sectorFill(p.vertices(), Vec2(0, 0), kRw, L, none, kFront);
  ASSERT_EQ(f.gap.size(), static_cast<std::size_t>(kFront));
  double sum = 0.0;
  for (int s = 0; s < kFront; ++s) {
    sum += f.gap[s];
    const double halfChord = M_PI / (2 * kFront), halfStep = halfChord / 32.0;
    const double widest = kR0 * std::cos(halfChord) / std::cos(halfChord - halfStep) - kRw;
    EXPECT_NEAR(f.widest[s], widest, 1e-12) << "sector " << s;  // round-off of the ray
  }
  const double exact =
      (kFront * 0.5 * kR0 * kR0 * std::sin(M_PI / kFront) - 0.5 * M_PI * kRw * kRw) * L;
  EXPECT_NEAR(sum, exact, 1e-4 * exact);  // as for the 8 sectors above
  EXPECT_EQ(inflowSector(Vec2(80e-6 * std::cos(0.5), 80e-6 * std::sin(0.5)), Vec2(0, 0), kFront),
            static_cast<int>(0.5 / (M_PI / kFront)));
}

}  // namespace
}  // namespace kerf::saw
