#include "capbench/planners/se2_to_se3.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace capbench {

namespace {

// Eq. 9 with the terrain height at (x, y) from `height`.
template <typename Height>
Pose3 from_contacts(const Pose2& pose, const Height& height, const RobotModel& m) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const Eigen::Vector2d fwd(c, s), left(-s, c);
  std::array<Eigen::Vector3d, 4> pts;
  int k = 0;
  for (double a : {0.5, -0.5}) {
    for (double b : {0.5, -0.5}) {
      const Eigen::Vector2d q = Eigen::Vector2d(pose.x, pose.y) + a * m.l * fwd + b * m.w * left;
      pts[static_cast<std::size_t>(k++)] = Eigen::Vector3d(q.x(), q.y(), height(q.x(), q.y()));
    }
  }
  // SVD plane fit of the contact points: the normal is the direction of least spread.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= 4.0;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Vector3d bz = es.eigenvectors().col(0).normalized();
  if (bz.z() < 0.0) bz = -bz;
  if (bz.z() < 1e-3) {
    bz.z() = 1e-3;
    bz.normalize();
  }
  const Eigen::Vector3d b_yaw(c, s, 0.0);
  const Eigen::Vector3d bx = (Eigen::Vector3d::UnitZ().cross(b_yaw)).cross(bz).normalized();
  const Eigen::Vector3d by = bz.cross(bx);
  Pose3 out;
  out.p = Eigen::Vector3d(pose.x, pose.y, height(pose.x, pose.y));
  out.R.col(0) = bx;
  out.R.col(1) = by;
  out.R.col(2) = bz;
  out.normal = bz;
  out.pitch = std::asin(std::clamp(-out.R(2, 0), -1.0, 1.0));
  out.roll = std::atan2(out.R(2, 1), out.R(2, 2));
  return out;
}

}  // namespace

Pose3 map_se2_to_se3(const Pose2& pose, const GroundNormalField& field, const RobotModel& m) {
  return from_contacts(pose, [&](double x, double y) { return field.at(x, y).z; }, m);
}

Pose3 map_se2_to_se3(const Pose2& pose, const TerrainMap& map, const RobotModel& m) {
  return from_contacts(pose, [&](double x, double y) { return map.height(x, y); }, m);
}

}  // namespace capbench
