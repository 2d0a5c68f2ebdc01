#include "capbench/planners/local_goal.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace capbench {

LocalGoal clamp_goal_to_map(const TerrainMap& map, const Pose2& robot, double goal_x, double goal_y,
                            std::optional<double> goal_yaw, double margin) {
  const GridGeometry& g = map.geometry();
  const double m = std::min({margin, 0.5 * g.size_x() - 1e-6, 0.5 * g.size_y() - 1e-6});
  const double x0 = g.origin_x + m, x1 = g.x_max() - m, y0 = g.origin_y + m, y1 = g.y_max() - m;
  LocalGoal out;
  out.clamped = !(goal_x >= x0 && goal_x <= x1 && goal_y >= y0 && goal_y <= y1);
  out.goal = {goal_x, goal_y, goal_yaw.value_or(std::atan2(goal_y - robot.y, goal_x - robot.x))};
  if (out.clamped) {
    // The first crossing of the shrunken map edge along robot -> goal (t in [0, 1]).
    const double dx = goal_x - robot.x, dy = goal_y - robot.y;
    double t = 1.0;
    if (dx > 0) t = std::min(t, (x1 - robot.x) / dx);
    if (dx < 0) t = std::min(t, (x0 - robot.x) / dx);
    if (dy > 0) t = std::min(t, (y1 - robot.y) / dy);
    if (dy < 0) t = std::min(t, (y0 - robot.y) / dy);
    t = std::max(0.0, t);
    out.goal.x = std::clamp(robot.x + t * dx, x0, x1);
    out.goal.y = std::clamp(robot.y + t * dy, y0, y1);
  }
  return out;
}

std::optional<PlanResult> check_problem(const PlanningProblem& pb) {
  PlanResult res;
  const auto& s = pb.state;
  if (!pb.map) {
    res.status = PlanStatus::kInfeasibleStart;
    res.message = "no local map";
    return res;
  }
  if (!std::isfinite(s.pose.x) || !std::isfinite(s.pose.y) || !std::isfinite(s.pose.yaw) || !std::isfinite(s.v) ||
      !std::isfinite(s.omega)) {
    res.status = PlanStatus::kInfeasibleStart;
    res.message = "robot state is not finite";
    return res;
  }
  if (!pb.map->contains(s.pose.x, s.pose.y)) {
    std::ostringstream m;
    m << "robot (" << s.pose.x << ", " << s.pose.y << ") is outside the local map";
    res.status = PlanStatus::kInfeasibleStart;
    res.message = m.str();
    return res;
  }
  if (!std::isfinite(pb.goal_x) || !std::isfinite(pb.goal_y) || (pb.goal_yaw && !std::isfinite(*pb.goal_yaw))) {
    res.status = PlanStatus::kNoSolution;
    res.message = "goal is not finite";
    return res;
  }
  return std::nullopt;
}

}  // namespace capbench
