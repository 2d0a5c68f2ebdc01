#pragma once
// Least-squares plane through 3D points by SVD of the centred scatter matrix, as
// PUTN fits the ground around each tree node.
#include <Eigen/Core>
#include <vector>

namespace capbench {

struct PlaneFit {
  bool ok = false;            // false with fewer than 3 points or all points collinear
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, oriented with z >= 0
  double slope_rad = 0.0;     // angle between the normal and +z
  double rms_residual = 0.0;  // [m] RMS of the signed point-to-plane distances
  std::size_t points = 0;
};

// Total least squares: the normal is the right singular vector of the smallest
// singular value, so a vertical-ish face is fitted as well as a flat one.
PlaneFit fit_plane_svd(const std::vector<Eigen::Vector3d>& points);

}  // namespace capbench
