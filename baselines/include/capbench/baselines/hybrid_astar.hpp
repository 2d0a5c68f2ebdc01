#pragma once
// Hybrid A* (Dolgov et al. 2008) for the diff-drive Scout over a whole world's
// heightfield, as Uneven-Planner's front end: a search over SE(2) with the continuous
// pose kept inside each (x, y, heading) bin, forward motion primitives (straight and
// arcs) plus turns on the spot at a cost, a footprint check against obstacle cells
// and against cells steeper than a limit, a per-step terrain cost (slope and
// roughness), an admissible heuristic and an analytic expansion to the goal along a
// Reeds-Shepp curve (OMPL's ReedsSheppStateSpace) or, with analytic_curve = dubins, a
// Dubins curve (dubins.hpp; Uneven-Planner's shot).
//
// Reverse gear: a Reeds-Shepp curve may contain reverse segments; a diff-drive robot
// would rather turn on the spot, and the path handed to the local planner should be
// driven forwards, so by default such curves are rejected and the search goes on
// (`analytic_allow_reverse`). The goal has no heading; the expansion tries the
// bearing from the node to the goal and that bearing +-`analytic_heading_offsets_deg`.
//
// Two presets (`preset`, applied before any other key):
//   capbench  the defaults below: 72 headings, 0.4 m steps, slope block and per-metre
//             slope and roughness cost, an inflated grid heuristic, a long analytic shot;
//   uneven    Uneven-Planner's front end (front_end/src/kino_astar.cpp with the values
//             of plan_manager/params/run_*.yaml, kino_astar and uneven_map): 2 heading
//             bins (yaw_resolution 3.15 rad), 0.05 m bins, forward arcs of 0.15 m at
//             curvatures 0, +-1.05, +-2.1 1/m (its bicycle: wheel base 0.26 m, steer
//             0.25 and 0.5 rad, turning radius 0.476 m), no turns on the spot; a sample
//             is blocked where the PCA footprint at ANY heading fails cos(xi) >= 0.8 or
//             sigma <= 0.05 (its XY occupancy layer), checked at the centre every 0.06 m;
//             cost per primitive: its arc + 0.5 |steer| arc + 10 sigma(end pose), no
//             slope cost; heuristic 1.0001 x the Euclidean distance (lambda_heu 1 times
//             its tie breaker); the analytic shot tried at every node within 1 m of the
//             goal. Trees, which the original sees as points of its cloud, stay blocked
//             through the footprint circles.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "capbench/baselines/terrain_pca.hpp"
#include "capbench/planners/types.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/settings.hpp"

namespace capbench {

// What makes a map sample untraversable for the robot's centre besides an obstacle:
// kSlope, a plane fit over slope_window_m steeper than max_slope_deg (the same for every
// heading); kPca, the PCA footprint (terrain_pca) at any of block_headings headings
// tilted beyond block_cos_xi_min or rougher than block_sigma_max (Uneven-Planner's).
enum class TerrainBlock { kSlope, kPca };
const std::vector<std::pair<TerrainBlock, std::string>>& terrain_block_names();  // "slope", "pca"

// The cost-to-go estimate: kGrid, max(Euclid, a 2D Dijkstra over the free grid), a lower
// bound that sees walls; kEuclidean, the straight-line distance only (Uneven-Planner's).
enum class HeuristicForm { kGrid, kEuclidean };
const std::vector<std::pair<HeuristicForm, std::string>>& heuristic_form_names();  // "grid", "euclidean"

// The curve of the analytic expansion: kReedsSheppForward, OMPL's shortest Reeds-Shepp
// curve, rejected when it reverses (unless analytic_allow_reverse); kDubins, the
// shortest forward-only curve (dubins.hpp), which exists for every goal pose.
enum class AnalyticCurve { kReedsSheppForward, kDubins };
const std::vector<std::pair<AnalyticCurve, std::string>>& analytic_curve_names();  // "reeds_shepp_forward", "dubins"

struct HybridAStarConfig {
  // The preset this config started from (a field, so that the saved config names it;
  // set() of "preset" replaces the whole config by preset(value)).
  std::string preset_name = "capbench";
  int heading_bins = 72;               // bins over 2 pi (5 deg each)
  double xy_resolution_m = 0.2;        // [m] bin size in x and y
  double step_m = 0.4;                 // [m] arc length of one forward primitive
  double min_turn_radius_m = 1.0;      // [m] tightest primitive arc; also the Reeds-Shepp radius
  int arcs_per_side = 2;               // arcs of curvature k/arcs_per_side / min_turn_radius, k = 1..n
  bool turn_in_place = true;           // add +-turn_in_place_step_deg rotations on the spot
  double turn_in_place_step_deg = 15.0;  // [deg]
  double turn_in_place_cost_m_per_rad = 0.6;  // [m/rad] path-length equivalent of rotating
  double arc_cost_factor = 0.05;       // extra cost per metre of arc at the tightest radius
  // [deg] with terrain_block = slope, cells steeper than this (plane fit over
  // slope_window_m) are untraversable: the Scout's static pitch tip-over angle,
  // atan(0.249 / 0.35). Lower limits fail on the built-in worlds: at 33 or 30 deg
  // forest's south_north start is infeasible (ground steeper than that within the
  // footprint). Hilliness's > 40 deg faces stay blocked.
  double max_slope_deg = 35.0;
  double slope_window_m = 0.3;         // [m] half-width of the plane fit for slope and roughness
  double w_slope = 2.0;                // cost per metre times (slope / max_slope)^2
  double w_roughness = 1.0;            // cost per metre times roughness / roughness_ref_m
  double roughness_ref_m = 0.05;       // [m] RMS plane-fit residual that costs w_roughness per metre
  TerrainBlock terrain_block = TerrainBlock::kSlope;
  double block_cos_xi_min = 0.8;       // kPca: a heading with cos(xi) below this blocks the sample
  double block_sigma_max = 0.05;       // kPca: ... or with the PCA's sigma above this (pca.sigma_form)
  // kPca: headings k pi / block_headings, k = 0..n-1, tried per sample (the footprint is
  // centred, so yaw and yaw + pi see the same ground; the original's 0.1 rad grid has
  // about 31 over pi).
  int block_headings = 32;
  double w_sigma_step = 0.0;           // cost per primitive times the PCA's sigma at its end pose
  TerrainPcaConfig pca;                // footprint and sigma form of the PCA (kPca, w_sigma_step)
  double collision_margin_m = 0.05;    // [m] added to the footprint's covering circles
  double collision_step_m = 0.1;       // [m] spacing of footprint checks along a primitive
  double heuristic_resolution_m = 0.2; // [m] grid of the 2D Dijkstra heuristic
  // The heuristic max(Euclid, grid Dijkstra / 1.0824 - cell diagonal) - goal_tolerance_m
  // is admissible: every step costs at least its length, and the grid's free cells are a
  // relaxation of the footprint check. This weight INFLATES it (weighted A*), a stated
  // option: the returned path costs at most heuristic_weight times the optimum of the
  // search graph; set 1 for the optimal search. Measured on hilliness's default task:
  // weight 3 expands 321 nodes (path cost 32.7), weight 2 19k nodes (cost 32.4, 1 %
  // cheaper), weight 1 runs past 300k expansions (6 s), even with w_slope = w_roughness
  // = 0 it needs 85k: the terrain cost and the heading are invisible to a 2D distance
  // heuristic, so an exact search floods the 72-heading state space.
  double heuristic_weight = 3.0;
  HeuristicForm heuristic = HeuristicForm::kGrid;
  double analytic_distance_m = 6.0;    // [m] try the Reeds-Shepp expansion within this distance of the goal
  int analytic_interval = 4;           // ... on every n-th expansion
  std::vector<double> analytic_heading_offsets_deg = {0.0, 30.0, -30.0, 60.0, -60.0};
  bool analytic_allow_reverse = false; // accept Reeds-Shepp curves with reverse segments
  AnalyticCurve analytic_curve = AnalyticCurve::kReedsSheppForward;  // both presets
  double goal_tolerance_m = 0.3;       // [m] a node this close to the goal position ends the search
  int max_expansions = 300000;         // bound on popped nodes: no_solution when exhausted
  double path_spacing_m = 0.1;         // [m] spacing of the returned poses

  // "capbench" (the defaults above) or "uneven" (see the top of this file). Throws
  // InputError("<cli>", prefix + ".preset", ...) for another name.
  static HybridAStarConfig preset(const std::string& name, const std::string& prefix = "hybrid_astar");
  static std::vector<std::string> preset_names() { return {"capbench", "uneven"}; }

  // Every field above, once (settings.hpp): preset first, so that setting the saved
  // keys in order rebuilds the config; the PCA's keys flat (pca_length_m, sigma_form).
  void fields(settings::Visitor& v);
  // KEY=VALUE override, not validated (call validate() after the last one, so that the
  // overrides' order does not matter, except "preset", which replaces the whole config
  // and so goes first); throws InputError("<cli>", "hybrid_astar.KEY", rule) for an
  // unknown key or a value of the wrong type.
  void set(const std::string& key, const std::string& value);
  // Throws InputError("<config>", prefix + "." + field, rule).
  void validate(const std::string& prefix = "hybrid_astar") const;
};

// The search's footprint model: circles along the body axis covering the body box.
struct FootprintCircles {
  std::vector<double> offsets_m;  // along the heading, from the centre
  double radius_m = 0.0;
  double inscribed_radius_m = 0.0;  // half the body width: inside the body for any heading
};
FootprintCircles cover_footprint(double length, double width, int circles = 3);

struct HybridAStarStats {
  int expansions = 0;
  bool analytic = false;  // the goal was reached by the analytic expansion
  double cost = 0.0;      // search cost of the path
};

class HybridAStar final : public GlobalPathSource {
 public:
  HybridAStar(const RobotSpec& robot, HybridAStarConfig cfg = {});
  ~HybridAStar() override;
  std::string name() const override { return "hybrid_astar"; }
  GlobalPlanResult plan(const TerrainMap& map, const Pose2& start, double goal_x, double goal_y) override;

  const HybridAStarConfig& config() const { return cfg_; }
  const HybridAStarStats& last_stats() const { return stats_; }

 private:
  RobotSpec robot_;
  HybridAStarConfig cfg_;
  FootprintCircles circles_;
  HybridAStarStats stats_;
};

// The shortest Reeds-Shepp curve of turning radius `radius` [m] from `from` to `to`
// (OMPL's ReedsSheppStateSpace), sampled every `step` [m], both ends included.
// `reverse_m` receives the length driven backwards [m].
struct ReedsSheppSamples {
  std::vector<Pose2> poses;
  double length_m = 0.0;
  double reverse_m = 0.0;
};
ReedsSheppSamples reeds_shepp_samples(const Pose2& from, const Pose2& to, double radius, double step);

}  // namespace capbench
