#pragma once
// Grain orientation relative to the wire axis (paper Fig. 17: prolate grains align
// perpendicular to the wire). Axes are lines, so only |cos| matters.
#include <Eigen/Core>
#include <span>
#include <vector>

namespace kerf::analysis {

struct OrientationStats {
  int count = 0;
  double meanAbsCos = 0.0;  // <|cos angle|>: 1 aligned, 1/2 isotropic, 0 perpendicular
  double order = 0.0;       // nematic S = <(3 cos^2 - 1)/2>: 1 aligned, 0 isotropic, -1/2 perp.
  double binWidthDeg = 0.0;
  std::vector<double> histogram;  // fraction of grains per angle bin, [0, 90] deg
};

/// Statistics of the angle between each axis (normalised here) and `wireAxis` (the wire is
/// along z: MODEL.md 4), with `bins` equal bins over 0-90 deg.
OrientationStats orientationStats(std::span<const Eigen::Vector3d> axes,
                                  const Eigen::Vector3d& wireAxis = Eigen::Vector3d::UnitZ(),
                                  int bins = 9);

/// The long principal axis of a body from its inertia tensor (any frame): the eigenvector of
/// the smallest principal moment, unit length.
Eigen::Vector3d longAxis(const Eigen::Matrix3d& inertia);

}  // namespace kerf::analysis
