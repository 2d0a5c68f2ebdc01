// A global path source as a capbench plugin: the straight line from the start to the
// goal, one pose every spacing_m, refused (no_solution) where the line crosses a tree or
// terrain steeper than max_slope_deg, so that an episode given an impassable route fails
// at its global stage, as it would with Hybrid A* finding nothing.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>

#include "capbench/experiments/plugin.hpp"

namespace {

using capbench::settings::above;

struct StraightRouteConfig {
  double spacing_m = 0.25;
  double max_slope_deg = 35.0;

  void fields(capbench::settings::Visitor& v) {
    v.number("spacing_m", spacing_m, above("m", 0, 5, "distance between the path's poses"));
    v.number("max_slope_deg", max_slope_deg, above("deg", 0, 90, "steepest terrain the line may cross"));
  }
};

class StraightRoute final : public capbench::GlobalPathSource {
 public:
  explicit StraightRoute(const StraightRouteConfig& c) : c_(c) {}
  std::string name() const override { return "straight_route"; }

  capbench::GlobalPlanResult plan(const capbench::TerrainMap& map, const capbench::Pose2& start, double goal_x,
                                  double goal_y) override {
    capbench::GlobalPlanResult r;
    r.path.spacing = c_.spacing_m;
    const double dx = goal_x - start.x, dy = goal_y - start.y, yaw = std::atan2(dy, dx);
    const int n = std::max(1, static_cast<int>(std::ceil(std::hypot(dx, dy) / c_.spacing_m)));
    for (int k = 0; k <= n; ++k) {
      const double x = start.x + dx * k / n, y = start.y + dy * k / n;
      if (map.is_obstacle(x, y) || (map.contains(x, y) && map.slope_rad(x, y) > c_.max_slope_deg * M_PI / 180)) {
        r.status = capbench::PlanStatus::kNoSolution;
        r.message = "the straight line is blocked " + std::to_string(std::hypot(x - start.x, y - start.y)) + " m ahead";
        r.path.poses.clear();
        return r;
      }
      r.path.poses.push_back({x, y, yaw});
    }
    r.status = capbench::PlanStatus::kOk;
    return r;
  }

 private:
  StraightRouteConfig c_;
};

std::unique_ptr<capbench::GlobalPathSource> make_straight_route(const StraightRouteConfig& c,
                                                                const capbench::RobotSpec&, std::uint64_t /*seed*/) {
  return std::make_unique<StraightRoute>(c);
}

}  // namespace

CAPBENCH_GLOBAL_PATH_PLUGIN("straight_route", "the straight line to the goal, refused across trees and steep slopes",
                            StraightRouteConfig, make_straight_route)
