#pragma once
// Where a local planner aims within its local map. Shared by CAP and the baselines so
// that every planner aims at the same kind of local goal.
//
// Two modes (LocalGoalConfig::mode):
//  - "line": a goal beyond the map becomes the point where the line robot -> goal
//    leaves it, `margin` [m] inside the edge (the planner's own heading free).
//  - "path" (with a global path; teb_local_planner's rule): the point of the global
//    path `lookahead_m` of arc length ahead of the path point nearest the robot, or
//    where the path leaves the map (`margin` inside its edge), whichever comes first;
//    its heading is the mean direction of the next three path segments (TEB's
//    estimateLocalGoalOrientation), held fixed; `way` holds the path's points up to
//    it, along which the band is initialised. At the path's end the goal is the task's
//    own, with the task's heading if it has one, else the path's final direction.
//    Without a path, "path" falls back to "line".
//
// Either way a goal that is not the task's own must lie on ground the robot can stand
// on (standable()): otherwise it moves back along the way towards the robot, in steps
// of the map resolution, to the first standable point. Without that, a goal clamped
// onto a steep cone or face makes the planner drive at it.
#include <optional>
#include <string>
#include <vector>

#include "capbench/planners/robot_model.hpp"
#include "capbench/planners/types.hpp"
#include "capbench/worlds/settings.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

struct LocalGoal {
  Pose2 goal;                 // yaw: see heading_fixed
  bool clamped = false;       // not the task's goal: the map edge or the lookahead decided it
  bool heading_fixed = false; // goal.yaw is to be held (the task's goal_yaw, or the path's direction)
  bool moved_to_stand = false;  // the clamped point was not standable and the goal moved back
  bool standable = true;      // false: no standable point on the way; goal is the clamped point
  std::vector<Pose2> way;     // path mode: path points after the robot, before the goal
};

struct LocalGoalConfig {
  std::string mode = "path";  // "path" | "line"
  double lookahead_m = 3.0;   // [m] teb_local_planner's max_global_plan_lookahead_dist
  double margin = 0.3;        // [m] inside the map edge

  // mode, lookahead_m, goal_margin (the key every planner had before the modes).
  void fields(settings::Visitor& v);
};

// True where `m` stands statically whatever its heading: inside the map, not an
// obstacle sample, and the tilt of its contact plane (Eq. 9, on the map's heights)
// below Eq. 8's all-headings limit
// atan(min(w, l) / 2h) (no margin: the static truth, not a planner's reserve).
bool standable(const TerrainMap& map, const RobotModel& m, double x, double y);

// The local goal of `pb` (its map, robot pose, goal and global path) under `cfg`, for
// a robot of model `m`.
LocalGoal choose_local_goal(const PlanningProblem& pb, const LocalGoalConfig& cfg, const RobotModel& m);

// Line mode alone (the clamp along robot -> goal, then the standable walk back); the
// baselines with a front end of their own call it directly.
LocalGoal clamp_goal_to_map(const TerrainMap& map, const Pose2& robot, double goal_x, double goal_y,
                            std::optional<double> goal_yaw, double margin, const RobotModel& m = RobotModel{});

// Why a problem cannot be planned (no map, non-finite state, robot off the map: status
// infeasible_start; goal not finite: no_solution); nullopt when it can. Every local
// planner checks its input with this before planning.
std::optional<PlanResult> check_problem(const PlanningProblem& pb);

}  // namespace capbench
