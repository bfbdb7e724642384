#include "kerf/slurry/stokes.hpp"

#include <numbers>

namespace kerf::slurry {

double dragCoefficient(double eta, double R) {
  return 6.0 * std::numbers::pi * eta * R;
}

double rotationalDragCoefficient(double eta, double R) {
  return 8.0 * std::numbers::pi * eta * R * R * R;
}

}  // namespace kerf::slurry
