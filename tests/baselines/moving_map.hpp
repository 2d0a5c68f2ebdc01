#pragma once
// Target-only runs of a local planner as the episode loop makes them: the local map
// is re-cut around the robot at every replan, so a goal beyond it is clamped to its
// edge, wherever that falls (on a tree, too). The robot follows each plan's first
// 0.1 s kinematically, as a perfect tracker would.
#include <cmath>
#include <vector>

#include "capbench/planners/types.hpp"
#include "capbench/worlds/heightfield.hpp"
#include "capbench/worlds/terrain_map.hpp"
#include "local_world.hpp"

namespace capbench::testing {

// Flat ground of side `size` [m] from (0, 0) with trees burnt in as 5 m tall samples.
inline Heightfield flat_forest(double size, const std::vector<TestTree>& trees) {
  GridGeometry g;
  g.resolution = 0.1;
  g.nx = g.ny = static_cast<int>(std::lround(size / 0.1)) + 1;
  std::vector<double> h;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      double z = 0.0;
      for (const auto& t : trees)
        if (std::hypot(g.x_of(i) - t.x, g.y_of(j) - t.y) <= t.r) z += 5.0;
      h.push_back(z);
    }
  return Heightfield(g, std::move(h), "<test>");
}

struct MovingRun {
  std::vector<Pose2> visited;
  int failures = 0;          // plans that did not return ok
  PlanStatus first_status = PlanStatus::kOk;
  bool reached = false;      // within 0.3 m of the goal
};

inline MovingRun roll_out_moving(LocalPlanner& planner, const Heightfield& world, Pose2 start, double gx, double gy,
                                 int steps, double map_size = 8.0) {
  MovingRun run;
  run.visited.push_back(start);
  PlanningProblem pb;
  pb.state.pose = start;
  pb.goal_x = gx;
  pb.goal_y = gy;
  for (int i = 0; i < steps; ++i) {
    const TerrainMap local(world.crop(pb.state.pose.x, pb.state.pose.y, map_size, map_size));
    pb.map = &local;
    const PlanResult r = planner.plan(pb);
    if (i == 0) run.first_status = r.status;
    if (r.status != PlanStatus::kOk) {
      ++run.failures;
      pb.state.v = pb.state.omega = 0.0;
      pb.state.t += 0.1;
      continue;
    }
    const Pose2 next = r.trajectory.at_time(0.1);
    const Pose2 prev = pb.state.pose;
    pb.state.v = std::hypot(next.x - prev.x, next.y - prev.y) / 0.1;
    pb.state.omega = wrap_angle(next.yaw - prev.yaw) / 0.1;
    pb.state.pose = next;
    pb.state.t += 0.1;
    run.visited.push_back(next);
    if (std::hypot(next.x - gx, next.y - gy) < 0.3) {
      run.reached = true;
      break;
    }
  }
  return run;
}

// Trees scattered over a 16 m flat square around the line y = 8 from (1, 8) to (15, 8);
// the first one stands where that line leaves the robot's first 8 m local map (its
// edge at x = 5 less the 0.3 m goal margin), so the first clamped goal is inside it.
inline std::vector<TestTree> trees_on_the_clamp_point() {
  return {{4.7, 8.0, 0.2}, {7.5, 7.2, 0.2}, {9.0, 8.6, 0.2}, {11.5, 7.7, 0.2}, {13.0, 8.4, 0.2},
          {6.0, 10.0, 0.2}, {8.0, 5.5, 0.2}, {10.5, 10.5, 0.2}, {12.0, 5.0, 0.2}, {3.0, 6.0, 0.2}};
}

}  // namespace capbench::testing
