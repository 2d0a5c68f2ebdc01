#pragma once
// Stability pyramid (Eq. 1 of the paper): one signed tip-over angle per edge of the
// contact polygon; the robot is statically stable iff all are positive.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "capbench/planners/robot_model.hpp"

namespace capbench {

// contacts: the four wheel contacts in order around the polygon (either direction),
// com: centre of mass, gravity: the gravity vector (any length > 0). Returns, per
// edge p_i -> p_{i+1}, the angle [rad] between gravity and the tip-over axis normal
// l_i (from the CoM, perpendicular to the edge); positive when gravity points inside
// the polygon's side of that edge, negative when the robot tips about it.
std::vector<double> tipover_angles(const std::array<Eigen::Vector3d, 4>& contacts, const Eigen::Vector3d& com,
                                   const Eigen::Vector3d& gravity);

// min of tipover_angles [rad]; positive = stable.
double stability_margin(const std::array<Eigen::Vector3d, 4>& contacts, const Eigen::Vector3d& com,
                        const Eigen::Vector3d& gravity);

// For a robot of `model` standing on a plane with unit `ground_normal` (z > 0) at
// heading `yaw` [rad] (world frame), gravity -e_z.
double stability_margin(const Eigen::Vector3d& ground_normal, double yaw, const RobotModel& model);

}  // namespace capbench
