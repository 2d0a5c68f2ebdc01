#pragma once
// A local planner sees only its map: a goal beyond it becomes the point where the line
// robot -> goal leaves the map, `margin` [m] inside the edge. Shared by CAP and the
// baselines so that every planner aims at the same local goal.
#include <optional>

#include "capbench/planners/types.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

struct LocalGoal {
  Pose2 goal;            // yaw: goal_yaw if given, else the bearing from the robot
  bool clamped = false;  // the goal lay outside the map (less the margin)
};

LocalGoal clamp_goal_to_map(const TerrainMap& map, const Pose2& robot, double goal_x, double goal_y,
                            std::optional<double> goal_yaw, double margin);

// Why a problem cannot be planned (no map, non-finite state, robot off the map: status
// infeasible_start; goal not finite: no_solution); nullopt when it can. Every local
// planner checks its input with this before planning.
std::optional<PlanResult> check_problem(const PlanningProblem& pb);

}  // namespace capbench
