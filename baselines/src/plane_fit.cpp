#include "capbench/baselines/plane_fit.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace capbench {

PlaneFit fit_plane_svd(const std::vector<Eigen::Vector3d>& points) {
  PlaneFit f;
  f.points = points.size();
  if (points.size() < 3) return f;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  c /= static_cast<double>(points.size());
  // The 3x3 scatter matrix has the same right singular vectors as the N x 3 matrix
  // of centred points, at a fraction of the cost.
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - c;
    s.noalias() += d * d.transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(s, Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  // Collinear (or coincident) points span no plane: the two smallest vanish.
  if (!(sv(1) > 1e-12 * std::max(1.0, sv(0)))) return f;
  Eigen::Vector3d n = svd.matrixV().col(2).normalized();
  if (n.z() < 0) n = -n;
  double ss = 0.0;
  for (const auto& p : points) {
    const double r = n.dot(p - c);
    ss += r * r;
  }
  f.ok = true;
  f.centroid = c;
  f.normal = n;
  f.slope_rad = std::acos(std::clamp(n.z(), -1.0, 1.0));
  f.rms_residual = std::sqrt(ss / static_cast<double>(points.size()));
  return f;
}

}  // namespace capbench
