// Golden force data for the contact kernels (as LAMMPS keeps YAML regressions of its pair
// styles): tests/data/contact_golden.csv holds, for a few overlap geometries and
// kinematics, what contactForce gives under every combination of normal law, damping and
// tangential sub-model (and each law's reference stiffness). Its values are those of the
// kernels of main at 8562e2a, before the sub-model split, computed with that code ("none"
// damping as zeta = 0, "none" tangential as friction = 0 there; equal but for the sign of
// some zeros). A change of any kernel's arithmetic shows up here.
//
// Regenerate (only when a kernel is meant to change, and say so in the commit):
//   KERF_WRITE_GOLDEN=1 build/release/tests/test_dem --gtest_filter='ContactGolden.*'
// rewrites tests/data/contact_golden.csv from the current kernels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "kerf/dem/contact_law.hpp"

using namespace kerf;
using namespace kerf::dem;

namespace {
const std::string kFile = std::string(KERF_SOURCE_DIR) + "/tests/data/contact_golden.csv";

// One geometry and its kinematics: the inputs of a row.
struct Case {
  std::string name;
  double volume, surface, depth, area;
  Vec3 normal, relVel, spring;
  double estar, lc, meff, friction, restitution, dt;
};

// Exact spherical cap (radius R, depth d): V, S (dome + disc), depth, A_c (disc).
Case cap(std::string name, double R, double d) {
  const double a2 = 2.0 * R * d - d * d, pi = std::numbers::pi;
  Case c{std::move(name),
         pi * d * d * (3.0 * R - d) / 3.0,
         2.0 * pi * R * d + pi * a2,
         d,
         pi * a2,
         Vec3::UnitY(),
         Vec3::Zero(),
         Vec3::Zero(),
         1.6e11,
         R,
         1e-12,
         0.3,
         0.5,
         1e-10};
  return c;
}

// The cases the table is generated from (inputs only; KERF_WRITE_GOLDEN=1).
std::vector<Case> goldenCases() {
  std::vector<Case> v;
  Case c = cap("hertz_cap_approaching_stick", 5e-6, 5e-8);
  c.relVel = Vec3(1e-4, -0.05, 2e-5);
  v.push_back(c);
  c = cap("hertz_cap_separating_slide", 5e-6, 2e-7);
  c.relVel = Vec3(0.8, 0.3, -0.4);
  c.spring = Vec3(3e-9, 0.0, -1e-9);
  v.push_back(c);
  // Face on face: a slab 10 um x 10 um, 10 nm deep, tilted normal, a history out of plane
  // (turned into the tangent plane first).
  {
    const double a = 1e-10, d = 1e-8;
    Case s{"punch_slab_tilted_history",
           a * d,
           2.0 * a + 4e-5 * d,
           d,
           a,
           Vec3(1.0, 2.0, 2.0) / 3.0,
           Vec3(0.01, -0.02, 0.015),
           Vec3(2e-9, -1e-9, 5e-10),
           9.4e10,
           3.1e-6,
           4e-13,
           0.2,
           0.3,
           5e-11};
    v.push_back(s);
  }
  // One body inside the other (world.cpp's cube replacement: A = V^2/3, depth cbrt V, S 6A).
  {
    const double vol = 8e-19, area = std::pow(vol, 2.0 / 3.0);
    Case s{"inside_cube_x6",
           vol,
           6.0 * area,
           std::cbrt(vol),
           area,
           Vec3(0.0, 0.0, -1.0),
           Vec3(0.0, 0.02, 0.3),
           Vec3::Zero(),
           1.2e11,
           2e-6,
           2e-13,
           0.3,
           0.5,
           1e-10};
    v.push_back(s);
  }
  // Round-off guards: a volume with no surface or depth (the guards' lower bounds act).
  {
    Case s{"guards_zero_surface_depth",
           1e-21,
           0.0,
           0.0,
           1e-14,
           Vec3::UnitX(),
           Vec3(-0.01, 0.0, 0.001),
           Vec3::Zero(),
           1.6e11,
           1e-6,
           1e-14,
           0.3,
           0.5,
           1e-10};
    v.push_back(s);
  }
  // Fast separation of a soft (scaled) contact: the total normal force is a pull, the
  // Coulomb cap takes its absolute value.
  c = cap("soft_cap_pull", 3e-6, 2e-8);
  c.estar = 0.04 * 1.6e11;
  c.relVel = Vec3(0.2, 3.0, 0.0);
  c.spring = Vec3(1e-8, 0.0, 0.0);
  v.push_back(c);
  return v;
}

// The outputs of a row: one combination of sub-models on one case.
struct Outputs {
  double elastic, stiffness, normal, referenceStiffness;
  Vec3 force, spring;
};

Outputs evaluate(const Case& c, const ContactModel& m) {
  geom::ContactGeometry g;
  g.overlapping = true;
  g.volume = c.volume;
  g.surface = c.surface;
  g.depth = c.depth;
  g.area = c.area;
  g.normal = c.normal;
  const PairProperties pp{c.estar, c.friction, dampingRatioFromRestitution(c.restitution)};
  Vec3 spring = c.spring;
  const ContactForce f = contactForce(g, c.relVel, pp, m, c.lc, c.meff, c.dt, spring);
  return {f.elastic, f.stiffness, f.normal, referenceStiffness(m.normal, c.estar, c.lc),
          f.onB,     spring};
}

std::vector<ContactModel> everyCombination() {
  std::vector<ContactModel> all;
  for (const auto& n : kNormalModels)
    for (const auto& d : kDampingModels)
      for (const auto& t : kTangentialModels) all.push_back({n.model, d.model, t.model});
  return all;
}

const char* kHeader =
    "case,normal_law,damping,tangential,volume,surface,depth,area,nx,ny,nz,vx,vy,vz,"
    "spring_x,spring_y,spring_z,estar,lc,meff,friction,restitution,dt,"
    "elastic,stiffness,normal,reference_stiffness,fx,fy,fz,spring_out_x,spring_out_y,"
    "spring_out_z";

void writeTable(const std::string& path) {
  std::ofstream out(path);
  out << kHeader << "\n";
  auto num = [&](double x) {
    char b[40];
    std::snprintf(b, sizeof b, ",%.17g", x);  // round-trips every double
    out << b;
  };
  for (const Case& c : goldenCases())
    for (const ContactModel& m : everyCombination()) {
      out << c.name << ',' << normalLawName(m.normal) << ',' << dampingModelName(m.damping) << ','
          << tangentialModelName(m.tangential);
      for (double x :
           {c.volume, c.surface, c.depth, c.area, c.normal.x(), c.normal.y(), c.normal.z(),
            c.relVel.x(), c.relVel.y(), c.relVel.z(), c.spring.x(), c.spring.y(), c.spring.z(),
            c.estar, c.lc, c.meff, c.friction, c.restitution, c.dt})
        num(x);
      const Outputs o = evaluate(c, m);
      for (double x : {o.elastic, o.stiffness, o.normal, o.referenceStiffness, o.force.x(),
                       o.force.y(), o.force.z(), o.spring.x(), o.spring.y(), o.spring.z()})
        num(x);
      out << "\n";
    }
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream s(line);
  std::string x;
  while (std::getline(s, x, ',')) f.push_back(x);
  return f;
}
}  // namespace

TEST(ContactGolden, EveryKernelCombinationReproducesTheStoredForces) {
  if (std::getenv("KERF_WRITE_GOLDEN") != nullptr) {
    writeTable(kFile);
    GTEST_SKIP() << "wrote " << kFile;
  }
  std::ifstream in(kFile);
  ASSERT_TRUE(in) << kFile;
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, kHeader);
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    ASSERT_EQ(f.size(), 33u) << line;
    SCOPED_TRACE(f[0] + " " + f[1] + " " + f[2] + " " + f[3]);
    std::vector<double> x;
    for (std::size_t i = 4; i < f.size(); ++i) x.push_back(std::stod(f[i]));
    const Case c{f[0],
                 x[0],
                 x[1],
                 x[2],
                 x[3],
                 Vec3(x[4], x[5], x[6]),
                 Vec3(x[7], x[8], x[9]),
                 Vec3(x[10], x[11], x[12]),
                 x[13],
                 x[14],
                 x[15],
                 x[16],
                 x[17],
                 x[18]};
    const ContactModel m{parseNormalLaw(f[1]), parseDampingModel(f[2]), parseTangentialModel(f[3])};
    const Outputs o = evaluate(c, m);
    // 1e-12 relative (to the scalar, or to the vector's length for a component, which may
    // cancel to near zero): the table is the same arithmetic, so only a compiler's
    // different rounding (contraction into FMA, another libm) may move the last digits.
    auto near = [](double got, double want, double scale) {
      EXPECT_NEAR(got, want, 1e-12 * std::abs(scale)) << "want " << want;
    };
    near(o.elastic, x[19], x[19]);
    near(o.stiffness, x[20], x[20]);
    near(o.normal, x[21], x[21]);
    near(o.referenceStiffness, x[22], x[22]);
    const Vec3 force(x[23], x[24], x[25]), spring(x[26], x[27], x[28]);
    for (int i = 0; i < 3; ++i) {
      near(o.force[i], force[i], force.norm());
      near(o.spring[i], spring[i], spring.norm());
    }
    ++rows;
  }
  EXPECT_EQ(rows, goldenCases().size() * everyCombination().size());
}

TEST(ContactGolden, TheTableCoversEveryCaseAndSubModel) {
  // The stored table is not stale: it has a row for every generated case and every
  // combination of the models in the tables (a new model needs a regenerated table).
  std::ifstream in(kFile);
  ASSERT_TRUE(in) << kFile;
  std::string line;
  std::getline(in, line);
  std::vector<std::string> keys;
  while (std::getline(in, line)) {
    const auto f = split(line);
    keys.push_back(f.at(0) + "/" + f.at(1) + "/" + f.at(2) + "/" + f.at(3));
  }
  std::vector<std::string> want;
  for (const Case& c : goldenCases())
    for (const ContactModel& m : everyCombination())
      want.push_back(c.name + "/" + std::string(normalLawName(m.normal)) + "/" +
                     std::string(dampingModelName(m.damping)) + "/" +
                     std::string(tangentialModelName(m.tangential)));
  EXPECT_EQ(keys, want);
}
