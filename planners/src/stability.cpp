#include "capbench/planners/stability.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace capbench {

std::vector<double> tipover_angles(const std::array<Eigen::Vector3d, 4>& p, const Eigen::Vector3d& com,
                                   const Eigen::Vector3d& gravity) {
  assert(gravity.norm() > 0.0);
  const Eigen::Vector3d f = gravity.normalized();
  // The polygon's winding decides which side of an edge is "inside"; compare it with
  // gravity so that either winding gives the same signs.
  const Eigen::Vector3d winding = (p[1] - p[0]).cross(p[2] - p[1]) + (p[3] - p[2]).cross(p[0] - p[3]);
  const double orient = winding.dot(-f) >= 0.0 ? 1.0 : -1.0;
  std::vector<double> out(4);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& a = p[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& b = p[static_cast<std::size_t>((i + 1) % 4)];
    const Eigen::Vector3d t = (b - a).normalized();
    // Eq. 1: the tip-over axis normal from the CoM, perpendicular to the edge.
    const Eigen::Vector3d l = (Eigen::Matrix3d::Identity() - t * t.transpose()) * (b - com);
    const Eigen::Vector3d lh = l.normalized();
    const double angle = std::acos(std::clamp(f.dot(lh), -1.0, 1.0));
    const double side = lh.cross(f).dot(t) * orient;
    out[static_cast<std::size_t>(i)] = side >= 0.0 ? angle : -angle;
  }
  return out;
}

double stability_margin(const std::array<Eigen::Vector3d, 4>& contacts, const Eigen::Vector3d& com,
                        const Eigen::Vector3d& gravity) {
  const auto a = tipover_angles(contacts, com, gravity);
  return *std::min_element(a.begin(), a.end());
}

double stability_margin(const Eigen::Vector3d& ground_normal, double yaw, const RobotModel& m) {
  const Eigen::Vector3d bz = ground_normal.normalized();
  const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0));
  const Eigen::Vector3d bx = left.cross(bz).normalized();
  const Eigen::Vector3d by = bz.cross(bx);
  const std::array<Eigen::Vector3d, 4> c = {0.5 * m.l * bx + 0.5 * m.w * by, -0.5 * m.l * bx + 0.5 * m.w * by,
                                            -0.5 * m.l * bx - 0.5 * m.w * by, 0.5 * m.l * bx - 0.5 * m.w * by};
  return stability_margin(c, m.h * bz, -Eigen::Vector3d::UnitZ());
}

}  // namespace capbench
