#pragma once
// A one-dimensional impact integrated by velocity Verlet, for the restitution tests of the
// contact kernels (tests/dem): the overlap x starts at 0 with speed v0 > 0 (approaching)
// under accel(x, v); it runs until the bodies separate (x < 0 moving apart) or maxSteps.
namespace kerf::testing {

template <class Accel>
double impactRestitution(Accel accel, double v0, double dt, int maxSteps) {
  double x = 0.0, v = v0, a = accel(x, v);
  for (int s = 0; s < maxSteps && !(x < 0.0 && v < 0.0); ++s) {
    const double vh = v + 0.5 * dt * a;
    x += dt * vh;
    a = accel(x, vh);
    v = vh + 0.5 * dt * a;
  }
  return -v / v0;
}

}  // namespace kerf::testing
