#include "capbench/planners/local_goal.hpp"

#include "capbench/planners/se2_to_se3.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace capbench {

namespace {

// The map less `margin` on every side.
struct Box {
  double x0, x1, y0, y1;
  bool inside(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

Box shrunk(const TerrainMap& map, double margin) {
  const GridGeometry& g = map.geometry();
  const double m = std::min({margin, 0.5 * g.size_x() - 1e-6, 0.5 * g.size_y() - 1e-6});
  return {g.origin_x + m, g.x_max() - m, g.origin_y + m, g.y_max() - m};
}

// The largest t in [0, 1] with a + t (b - a) inside `box`, given a inside it.
double exit_fraction(const Box& box, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  double t = 1.0;
  if (dx > 0) t = std::min(t, (box.x1 - ax) / dx);
  if (dx < 0) t = std::min(t, (box.x0 - ax) / dx);
  if (dy > 0) t = std::min(t, (box.y1 - ay) / dy);
  if (dy < 0) t = std::min(t, (box.y0 - ay) / dy);
  return std::max(0.0, t);
}

double bearing(double ax, double ay, double bx, double by, double fallback) {
  const double dx = bx - ax, dy = by - ay;
  return dx * dx + dy * dy > 1e-18 ? std::atan2(dy, dx) : fallback;
}

// Walks a clamped goal back along the polyline way (robot first, the goal last) to the
// first standable point, in steps of the map resolution; the heading of a moved goal
// is the polyline's direction there. The points of `lg.way` beyond it are dropped.
void stand(LocalGoal& lg, const TerrainMap& map, const RobotModel& m, const Pose2& robot) {
  if (!lg.clamped || standable(map, m, lg.goal.x, lg.goal.y)) return;
  std::vector<Pose2> pts;
  pts.push_back(robot);
  pts.insert(pts.end(), lg.way.begin(), lg.way.end());
  pts.push_back(lg.goal);
  const double step = map.geometry().resolution;
  for (std::size_t k = pts.size() - 1; k > 0; --k) {
    const Pose2& a = pts[k - 1];
    const Pose2& b = pts[k];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    // From b (excluded: already tested) back to a (included).
    for (int s = n - 1; s >= 0; --s) {
      const double f = static_cast<double>(s) / n;
      const double x = a.x + f * (b.x - a.x), y = a.y + f * (b.y - a.y);
      if (k == 1 && s == 0) break;  // the robot itself is no goal
      if (!standable(map, m, x, y)) continue;
      lg.goal = {x, y, bearing(a.x, a.y, b.x, b.y, lg.goal.yaw)};
      lg.way.resize(k - 1);
      lg.moved_to_stand = true;
      return;
    }
  }
  lg.standable = false;
}

}  // namespace

void LocalGoalConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  v.choice("local_goal", mode, {"path", "line"},
           settings::described("path: the global path's point lookahead_m ahead, band along the path, its heading "
                               "held (teb_local_planner); line: the line to the goal clamped to the map"));
  v.number("lookahead_m", lookahead_m, above("m", 0, 1000, "arc length of global path the local goal lies ahead"));
  v.number("goal_margin", margin, closed("m", 0, inf, "a local goal at the map edge stays this far inside"));
}

bool standable(const TerrainMap& map, const RobotModel& m, double x, double y) {
  if (!map.contains(x, y) || map.is_obstacle(x, y)) return false;
  // The plane of the four contacts (Eq. 9), the robot headed along x: on a plane the
  // heading does not change the tilt.
  const Eigen::Vector3d n = map_se2_to_se3({x, y, 0.0}, map, m).normal;
  if (!n.allFinite() || n.z() <= 0.0) return false;
  const double tilt = std::acos(std::clamp(n.z() / n.norm(), -1.0, 1.0));
  return tilt < std::atan(0.5 * std::min(m.w, m.l) / m.h);
}

LocalGoal clamp_goal_to_map(const TerrainMap& map, const Pose2& robot, double goal_x, double goal_y,
                            std::optional<double> goal_yaw, double margin, const RobotModel& m) {
  const Box box = shrunk(map, margin);
  LocalGoal out;
  out.clamped = !box.inside(goal_x, goal_y);
  out.goal = {goal_x, goal_y, goal_yaw.value_or(bearing(robot.x, robot.y, goal_x, goal_y, robot.yaw))};
  out.heading_fixed = goal_yaw.has_value() && !out.clamped;
  if (out.clamped) {
    const double t = exit_fraction(box, robot.x, robot.y, goal_x, goal_y);
    out.goal.x = std::clamp(robot.x + t * (goal_x - robot.x), box.x0, box.x1);
    out.goal.y = std::clamp(robot.y + t * (goal_y - robot.y), box.y0, box.y1);
    stand(out, map, m, robot);
  }
  return out;
}

LocalGoal choose_local_goal(const PlanningProblem& pb, const LocalGoalConfig& cfg, const RobotModel& m) {
  const Pose2& robot = pb.state.pose;
  const GlobalPath* path = pb.global_path;
  if (cfg.mode != "path" || !path || path->poses.size() < 2)
    return clamp_goal_to_map(*pb.map, robot, pb.goal_x, pb.goal_y, pb.goal_yaw, cfg.margin, m);

  const std::vector<Pose2>& p = path->poses;
  const Box box = shrunk(*pb.map, cfg.margin);
  // The path point nearest the robot (the first of equals), as TEB prunes its plan.
  std::size_t i0 = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = std::hypot(p[i].x - robot.x, p[i].y - robot.y);
    if (d < best) best = d, i0 = i;
  }
  LocalGoal out;
  out.clamped = true;
  // Mean direction of up to three segments from point (x, y) inside segment k onwards.
  const auto heading_from = [&](std::size_t k, double x, double y) {
    double sx = 0.0, sy = 0.0;
    double ax = x, ay = y;
    for (std::size_t j = k; j + 1 < p.size() && j < k + 3; ++j) {
      const double dx = p[j + 1].x - ax, dy = p[j + 1].y - ay, len = std::hypot(dx, dy);
      if (len > 1e-9) sx += dx / len, sy += dy / len;
      ax = p[j + 1].x, ay = p[j + 1].y;
    }
    return sx * sx + sy * sy > 1e-18 ? std::atan2(sy, sx) : p[std::min(k + 1, p.size() - 1)].yaw;
  };
  double acc = 0.0;
  bool found = false;
  if (!box.inside(p[i0].x, p[i0].y)) {
    // The nearest path point is outside the map's margin (the robot strayed from the
    // path towards the edge): aim at the line clamp of it, so the band heads back.
    LocalGoal lg = clamp_goal_to_map(*pb.map, robot, p[i0].x, p[i0].y, std::nullopt, cfg.margin, m);
    lg.clamped = true;
    return lg;
  }
  // The nearest point starts the way unless the robot has passed it already.
  if (i0 + 1 < p.size() &&
      (p[i0 + 1].x - p[i0].x) * (robot.x - p[i0].x) + (p[i0 + 1].y - p[i0].y) * (robot.y - p[i0].y) < 0.0)
    out.way.push_back(p[i0]);
  for (std::size_t k = i0; k + 1 < p.size() && !found; ++k) {
    const Pose2& a = p[k];
    const Pose2& b = p[k + 1];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double f = 1.0;
    if (acc + len >= cfg.lookahead_m) f = len > 0.0 ? (cfg.lookahead_m - acc) / len : 0.0, found = true;
    const double fe = exit_fraction(box, a.x, a.y, b.x, b.y);
    if (fe < f) f = fe, found = true;
    if (found) {
      const double x = a.x + f * (b.x - a.x), y = a.y + f * (b.y - a.y);
      out.goal = {x, y, heading_from(k, x, y)};
      break;
    }
    acc += len;
    if (k + 1 < p.size() - 1) out.way.push_back(b);
  }
  if (!found) {
    // The path ends inside the lookahead and the map: the task's own goal (the path
    // ends there), with the task's heading, else the path's final direction.
    const double yaw_end = bearing(p[p.size() - 2].x, p[p.size() - 2].y, p.back().x, p.back().y, p.back().yaw);
    if (!box.inside(pb.goal_x, pb.goal_y))
      return clamp_goal_to_map(*pb.map, robot, pb.goal_x, pb.goal_y, pb.goal_yaw, cfg.margin, m);
    out.clamped = false;
    out.goal = {pb.goal_x, pb.goal_y, pb.goal_yaw.value_or(yaw_end)};
  }
  // Points of the way behind the robot or on it add nothing to the band.
  while (!out.way.empty() && std::hypot(out.way.front().x - robot.x, out.way.front().y - robot.y) < 1e-6)
    out.way.erase(out.way.begin());
  out.heading_fixed = true;
  stand(out, *pb.map, m, robot);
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
