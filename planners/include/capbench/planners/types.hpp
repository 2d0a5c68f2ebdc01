#pragma once
// Planning types shared by CAP and every baseline. A planner sees only these: the
// local map, the robot state, the goal and optionally a global path, exactly as on a
// real robot. It never reads the simulator.
#include <optional>
#include <string>
#include <vector>

#include "capbench/worlds/pose.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

// Failure kinds are data (as OMPL's PlannerStatus), never a bool.
enum class PlanStatus { kOk, kNoSolution, kInfeasibleStart, kTimeout, kNumericalFailure };
std::string to_string(PlanStatus s);  // "ok", "no_solution", "infeasible_start", "timeout", "numerical_failure"

// What the robot's sensors report [m, rad, m/s, rad/s, s].
struct RobotState {
  Pose2 pose;
  double z = 0.0;
  double roll = 0.0, pitch = 0.0;
  double v = 0.0;      // forward body speed
  double omega = 0.0;  // yaw rate
  double t = 0.0;      // time stamp
};

// Poses s_1..s_n and time gaps dT_1..dT_{n-1}: dt[k] is the time from pose k to k+1.
struct TimedTrajectory {
  std::vector<Pose2> poses;
  std::vector<double> dt;  // [s], size poses.size() - 1 (or 0 when empty)

  bool empty() const { return poses.empty(); }
  double duration() const;  // [s]
  double length() const;    // [m] polyline length in the plane
  // Pose at time t [s] from the first pose (clamped), linear in position, shortest-arc in yaw.
  Pose2 at_time(double t) const;
};

// A global path: poses at roughly `spacing` [m] from start to goal.
struct GlobalPath {
  std::vector<Pose2> poses;
  double spacing = 0.0;
  double length() const;
};

struct PlanningProblem {
  const TerrainMap* map = nullptr;  // the local map (or the whole world); never null when planning
  RobotState state;
  double goal_x = 0.0, goal_y = 0.0;
  std::optional<double> goal_yaw;          // [rad]
  const GlobalPath* global_path = nullptr;  // null: target only
  // The whole world's mapped heights, for a planner that plans on a prior global map
  // (LocalPlanner::uses_prior_map()); null for every other planner.
  const TerrainMap* prior_map = nullptr;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoSolution;
  TimedTrajectory trajectory;
  std::string message;  // why, for any status other than ok
  int iterations = 0;
};

// The motion limits a planner plans under [m/s, m/s^2, rad/s]. The tracker takes them
// by default (mpc.limits = planner), so the robot is never driven harder than the plan
// allows.
struct MotionLimits {
  double v_max = 0.0;
  double v_max_backwards = 0.0;  // >= 0; 0: the planner never plans reverse
  double a_max = 0.0;
  double omega_max = 0.0;
};

// Every local planner: CAP, TEB, PUTN-like, Uneven-like. plan() may keep state for
// warm starts between calls; reset() forgets it (a new goal or episode).
class LocalPlanner {
 public:
  virtual ~LocalPlanner() = default;
  virtual std::string name() const = 0;
  virtual PlanResult plan(const PlanningProblem& problem) = 0;
  virtual void reset() = 0;
  // true: the episode also gives plan() the prior global map (PlanningProblem::prior_map).
  virtual bool uses_prior_map() const { return false; }
  virtual MotionLimits limits() const = 0;
};

struct GlobalPlanResult {
  PlanStatus status = PlanStatus::kNoSolution;
  GlobalPath path;
  std::string message;
};

// Every global path source: Hybrid A*, PF-RRT* (target-only is the absence of one).
class GlobalPathSource {
 public:
  virtual ~GlobalPathSource() = default;
  virtual std::string name() const = 0;
  virtual GlobalPlanResult plan(const TerrainMap& map, const Pose2& start, double goal_x, double goal_y) = 0;
};

}  // namespace capbench
