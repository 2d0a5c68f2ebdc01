#pragma once
// A conservative proof that a task can be driven, independent of every planner under
// test (the benchmark suite's route check): a shortest-path search over a coarse grid
// of the terrain where a cell is passable only if every map sample within the robot's
// footprint radius is below a slope limit well under the tip angles and clear of
// obstacle samples by a margin. A route found is one a careful driver could take; a
// task without one is not put in a suite. Also the task's difficulty measures.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

struct RouteCheckConfig {
  double max_slope_deg = 20.0;      // every sample under the footprint below this
  double footprint_radius_m = 0.6;  // the Scout's half-diagonal (0.93 x 0.70 m body) rounded up
  double clearance_m = 0.3;         // beyond the footprint, from every obstacle sample
  double cell_m = 0.2;              // the search grid (8-connected)
};

struct RouteCheck {
  bool found = false;
  std::string why;              // when not found: which end is blocked, or no route
  double length_m = 0.0;        // the route over the search grid
  double straight_m = 0.0;      // start to goal
  double detour_ratio = 0.0;    // length_m / straight_m (1 for a straight route)
  double straight_max_slope_deg = 0.0;  // steepest map sample slope on the straight line
  double obstacle_density = 0.0;        // fraction of map samples that are obstacles
  double passable_fraction = 0.0;       // of the search grid's cells
  std::vector<Eigen::Vector2d> route;   // start, cell centres, goal
};

// The passability grid is built once per map; each check is then one search, so a
// suite can try many candidate tasks on a world cheaply.
class RouteChecker {
 public:
  explicit RouteChecker(const TerrainMap& map, const RouteCheckConfig& cfg = {});
  RouteCheck check(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) const;
  // Whether the footprint at p is passable: ground the robot can stand and hold on.
  bool passable(const Eigen::Vector2d& p) const;
  double obstacle_density() const { return obstacle_density_; }
  double passable_fraction() const { return passable_fraction_; }

 private:
  bool cell_of(const Eigen::Vector2d& p, int* a, int* b) const;
  Eigen::Vector2d centre(int a, int b) const;
  const TerrainMap& map_;
  RouteCheckConfig cfg_;
  int cx_ = 0, cy_ = 0;
  std::vector<char> passable_;
  double obstacle_density_ = 0.0, passable_fraction_ = 0.0;
};

RouteCheck check_route(const TerrainMap& map, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                       const RouteCheckConfig& cfg = {});

}  // namespace capbench
