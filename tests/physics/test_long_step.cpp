// Multi-rate integration (WorldParams::longStepRatio, docs/MODEL.md 9): a grain that touches
// nothing takes one long step of m dt under the exact linear drag of the flow held at its
// position; one that could touch within the block takes the contact step. Against the
// analytic solution of free flight in a Couette flow, and against the single-rate
// integrator where two grains meet.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "world_fixture.hpp"

using namespace kerf;
using kerf::testing::addGrain;

namespace {
constexpr double kUm = 1e-6;
constexpr double kL = 100 * kUm;

// Couette flow along the wire axis, u_z = rate * y, evaluated grain by grain (the range form
// the long step needs, as the slurry's).
class Couette : public dem::FluidField {
 public:
  explicit Couette(double rate) : rate_(rate) {}
  void evaluate(dem::GrainStore& g, const dem::WireState& w) override {
    const auto n = static_cast<std::ptrdiff_t>(g.size());
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      evaluateRange(g, w, static_cast<std::size_t>(i), static_cast<std::size_t>(i) + 1);
  }
  bool evaluatesByRange() const override {
    return true;
  }
  void evaluateRange(dem::GrainStore& g, const dem::WireState&, std::size_t begin,
                     std::size_t end) override {
    for (std::size_t i = begin; i < end; ++i) {
      g.fluidVel[i] = Vec3(0.0, 0.0, rate_ * g.pos[i].y());
      g.fluidRot[i] = Vec3(0.5 * rate_, 0.0, 0.0);  // half the vorticity of u_z(y)
    }
  }

 private:
  double rate_;
};

// A 5 um SiC cube with Stokes-like drag in a Couette flow, alone in the world (no pair can
// form: it touches nothing at any time).
struct LoneGrain {
  Couette flow;
  dem::World world;
  double drag = 0.0, mass = 0.0;
  LoneGrain(int ratio, double rate, const Vec3& v0)
      : flow(rate), world([ratio] {
          dem::WorldParams p = kerf::testing::params(kL, 1e-10, 0.5, 0.3, 1 * kUm);
          p.longStepRatio = ratio;
          return p;
        }()) {
    addGrain(world, geom::ConvexPolyhedron::box(Vec3::Constant(2.5 * kUm)), dem::kSiliconCarbide,
             Vec3(0.0, 10 * kUm, 0.5 * kL), v0, Quat::Identity(), Vec3(2e5, -1e5, 3e5));
    dem::GrainStore& g = world.grains();
    mass = g.mass[0];
    drag = 6.0 * M_PI * 0.1 * 2.5 * kUm;  // 6 pi eta R, eta = 0.1 Pa s (the paper's slurry)
    g.dragLin[0] = drag;
    g.dragRot[0] = 8.0 * M_PI * 0.1 * std::pow(2.5 * kUm, 3);
    world.wire().free = false;
    world.setFluid(&flow);
    world.prepare();
  }
};
}  // namespace

// The long step's translation is the exact solution of m dv/dt = c (u_f - v) with u_f held at
// the grain's position at the start of each block. With no motion across the flow (v_y = 0)
// u_f is the same everywhere on the path, so the long step is exact:
//   z(t) = z0 + u t + (v_z0 - u) (1 - e^(-t/tau)) / (1/tau),  tau = m / c.
TEST(LongStep, FreeFlightInACouetteFlowFollowsTheAnalyticSolution) {
  const double rate = 2e5;  // 1 m/s across 5 um: the gap flow's order
  LoneGrain lone(100, rate, Vec3(0.3, 0.0, -0.8));
  // The first block's steps come before the first block boundary (contact steps): the
  // analytic solution starts from the state there.
  for (int s = 0; s < 100; ++s) lone.world.step();
  const dem::GrainStore& g0 = std::as_const(lone.world).grains();
  const Vec3 x0 = g0.pos[0], v0 = g0.vel[0];
  const int steps = 2000;  // 20 blocks, 0.2 us: about 3 drag times
  for (int s = 0; s < steps; ++s) lone.world.step();
  const double t = steps * 1e-10;
  const double gamma = lone.drag / lone.mass;
  const double u = rate * x0.y();
  const double decay = -std::expm1(-gamma * t);
  const dem::GrainStore g = lone.world.currentGrains();
  const double zExact = x0.z() + u * t + (v0.z() - u) * decay / gamma;
  const double xExact = x0.x() + v0.x() * decay / gamma;
  // Round-off only: 20 blocks of a few operations each on values of 1e-5 m (1e-15 m is
  // about 10 ulp of the position).
  EXPECT_NEAR(g.pos[0].z(), zExact, 1e-15);
  EXPECT_NEAR(g.pos[0].x(), xExact, 1e-15);
  EXPECT_NEAR(g.vel[0].z(), u + (v0.z() - u) * (1.0 - decay), 1e-12 * std::abs(v0.z()));
  // Every step after the first block was a long one (the first block's steps run before
  // the first block boundary, as contact steps).
  const dem::WorldStats& st = lone.world.stats();
  EXPECT_EQ(st.longGrainSteps, static_cast<std::uint64_t>(steps));
  EXPECT_EQ(st.longStepRecalls, 0u);
}

// Across the flow (v_y != 0) the held flow is the long step's one error: within a block the
// grain crosses at most |v_y| H of the shear, so u_f is off by at most rate |v_y| H, and the
// velocity error (de/dt = gamma (du - e), e(0) = 0) stays below it; the position error after t
// is then below rate |v_y| H t. The analytic solution of the true ODE (g = gamma):
//   y(t) = y_inf - (v_y0 / g) e^(-g t),  y_inf = y0 + v_y0 / g,
//   v_z(t) = rate y_inf + (v_z0 - rate y_inf) e^(-g t) - rate v_y0 t e^(-g t),
//   z(t) = z0 + rate y_inf t + (v_z0 - rate y_inf)(1 - e^(-g t)) / g
//          - rate v_y0 ((1 - e^(-g t)) / g - t e^(-g t)) / g.
// The single-rate integrator's error (backward Euler drag at each 0.1 ns step) is printed
// beside it.
TEST(LongStep, FreeFlightAcrossTheShearStaysWithinTheHeldFlowsBound) {
  const double rate = 2e5;
  const int ratio = 100, steps = 2000;
  const double dt = 1e-10, t = steps * dt, H = ratio * dt;
  LoneGrain lone(ratio, rate, Vec3(0.0, 0.5, -0.8));
  for (int s = 0; s < ratio; ++s) lone.world.step();  // up to the first block boundary
  const dem::GrainStore& g0 = std::as_const(lone.world).grains();
  const Vec3 v0 = g0.vel[0];
  const double y0 = g0.pos[0].y(), z0 = g0.pos[0].z();
  // The single-rate integrator from the same state.
  LoneGrain single(1, rate, Vec3::Zero());
  single.world.grains() = g0;
  single.world.prepare();
  for (int s = 0; s < steps; ++s) {
    lone.world.step();
    single.world.step();
  }
  const double g = lone.drag / lone.mass;
  const double e = std::exp(-g * t), d = -std::expm1(-g * t);
  // v_z' = g (rate y(t) - v_z), y(t) = y0 + (v_y0 / g)(1 - e^(-g t)): the particular solution
  // by variation of constants.
  const double yInf = y0 + v0.y() / g;
  const double vz = rate * yInf + (v0.z() - rate * yInf) * e - rate * v0.y() * t * e;
  const double zExact =
      z0 + rate * yInf * t + (v0.z() - rate * yInf) * d / g - rate * v0.y() * (d / g - t * e) / g;
  const double yExact = y0 + v0.y() * d / g;
  const dem::GrainStore lg = lone.world.currentGrains();
  EXPECT_NEAR(lg.pos[0].y(), yExact, 1e-15);  // no shear acts across: exact to round-off
  const double bound = rate * std::abs(v0.y()) * H * t;
  EXPECT_LT(std::abs(lg.pos[0].z() - zExact), bound);
  EXPECT_LT(std::abs(lg.vel[0].z() - vz), rate * std::abs(v0.y()) * H);
  const dem::GrainStore& sg = single.world.grains();
  std::printf("z error: long step %.3g m, single rate %.3g m, bound %.3g m\n",
              std::abs(lg.pos[0].z() - zExact), std::abs(sg.pos[0].z() - zExact), bound);
}

namespace {
// Two 4 um SiC cubes on the y axis, b flying at a (at rest) along -y through a quiescent
// slurry, so they meet face on within the run (4 um apart: 1 us at 4 m/s); skin 0.2 um
// (allowance 50 nm), blocks of 1000 steps (40 ns: b moves 160 nm in one, so it never takes
// the long step). The contact force on a at each step and the first step with a contact.
struct Approach {
  std::vector<double> force;
  int onset = -1;
  std::uint64_t longSteps = 0, recalls = 0;
};
Approach approach(int ratio, double speed) {
  dem::WorldParams p = kerf::testing::params(kL, 4e-11, 0.5, 0.3, 0.2 * kUm);
  p.pairs = dem::PairTable(0.05, 0.3, 0.5);
  p.longStepRatio = ratio;
  dem::World w(p);
  const auto cube = geom::ConvexPolyhedron::box(Vec3::Constant(2 * kUm));
  addGrain(w, cube, dem::kSiliconCarbide, Vec3(0.0, 0.0, 0.5 * kL));
  addGrain(w, cube, dem::kSiliconCarbide, Vec3(0.0, 8 * kUm, 0.5 * kL), Vec3(0.0, -speed, 0.0));
  Couette still(0.0);
  for (std::size_t i = 0; i < 2; ++i) w.grains().dragLin[i] = 1e-10;  // weak: m / c = 2 ms
  w.wire().free = false;
  w.setFluid(&still);
  w.prepare();
  Approach r;
  const int steps = 27000;  // the contact at about step 25000 lasts some 200 steps
  for (int s = 0; s < steps; ++s) {
    w.step();
    r.force.push_back(std::as_const(w).grains().force[0].y());  // const: no landing
    if (r.onset < 0 && w.stats().contacts > 0) r.onset = s;
  }
  r.longSteps = w.stats().longGrainSteps;
  r.recalls = w.stats().longStepRecalls;
  return r;
}
}  // namespace

// The grain at rest takes long steps while the other is far; the other, moving more than
// the allowance within a block, recalls it before they can touch. The contact then starts
// at the same step and gives the same force history as with every grain on the contact
// step: the grain at rest stays at rest on its long steps (no flow, no force), and the
// moving one takes the contact step throughout.
TEST(LongStep, AGrainApproachingAnotherSwitchesBackBeforeContact) {
  const double speed = 4.0;
  const Approach multi = approach(1000, speed);
  const Approach single = approach(1, speed);
  ASSERT_GE(single.onset, 0);
  EXPECT_EQ(multi.onset, single.onset);
  EXPECT_GT(multi.longSteps, 1000u);  // the grain at rest flew
  EXPECT_GT(multi.recalls, 0u);       // and was called back by its approaching neighbour
  double peak = 0.0, worst = 0.0;
  for (std::size_t s = 0; s < single.force.size(); ++s) {
    peak = std::max(peak, std::abs(single.force[s]));
    worst = std::max(worst, std::abs(multi.force[s] - single.force[s]));
  }
  ASSERT_GT(peak, 0.0);
  // The force of a contact is a smooth function of the overlap; positions that agree to
  // round-off give forces that agree to far better than a millionth of the peak.
  EXPECT_LT(worst, 1e-6 * peak);
  std::printf(
      "onset step %d, peak %.3g N, largest force difference %.3g N, %llu long grain-steps, "
      "%llu recalls\n",
      single.onset, peak, worst, static_cast<unsigned long long>(multi.longSteps),
      static_cast<unsigned long long>(multi.recalls));
}
