#pragma once
// SE(2) -> SE(3) (Eq. 9 of the paper): z from the terrain, b_z from the ground normal
// (SVD plane fit of the four wheel contact points, each read from the normal field),
// b_x from the yaw projected onto that plane, b_y = b_z x b_x.
#include <Eigen/Core>

#include "capbench/planners/ground_normal_field.hpp"
#include "capbench/planners/robot_model.hpp"
#include "capbench/worlds/pose.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

struct Pose3 {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // contact-plane point under the robot centre [m]
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // columns b_x, b_y, b_z
  double roll = 0.0, pitch = 0.0;                   // [rad] ZYX Euler angles of R (pitch > 0: nose down)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // b_z
};

Pose3 map_se2_to_se3(const Pose2& pose, const GroundNormalField& field, const RobotModel& model);
// The same with the contact heights read from the map (bilinear): what a robot at
// `pose` would stand on, without a normal field (the episode's traversability check,
// a global path's attitude).
Pose3 map_se2_to_se3(const Pose2& pose, const TerrainMap& map, const RobotModel& model);

}  // namespace capbench
