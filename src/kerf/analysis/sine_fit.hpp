#pragma once
// Least-squares sine over the front partitions (MODEL.md 3, paper Sec. 2): the partition
// rates r(theta) ~ a sin(theta) + b cos(theta) + c; the sawing rate is the fitted maximum.
#include <cmath>
#include <span>

namespace kerf::analysis {

struct SineFit {
  double a = 0.0, b = 0.0, c = 0.0;  // r = a sin(theta) + b cos(theta) + c
  double maximum = 0.0;              // c + sqrt(a^2 + b^2): the sawing rate (MODEL.md 3)
  double thetaAtMax = 0.0;           // atan2(a, b): where the fitted sine peaks [rad]
  double rms = 0.0;                  // root-mean-square residual of the fit
};

/// Least squares by Householder QR of the n x 3 design matrix (better conditioned than the
/// normal equations when theta covers only part of a period, as on the front [0, pi]).
/// Throws std::invalid_argument unless theta and r have the same size >= 3.
SineFit fitSine(std::span<const double> theta, std::span<const double> r);

/// Evaluates a fitted sine at theta.
inline double evaluate(const SineFit& f, double theta) {
  return f.a * std::sin(theta) + f.b * std::cos(theta) + f.c;
}

}  // namespace kerf::analysis
