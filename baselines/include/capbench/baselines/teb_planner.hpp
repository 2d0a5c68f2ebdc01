#pragma once
// The TEB baseline (Roesmann et al., "Integrated online trajectory planning and
// optimization in distinctive topologies", RAS 2017) in 2D: the shared timed elastic
// band core (teb_core.hpp) with NO terrain term, i.e. CAP without its capsizing hook.
// Everything TEB-specific is configuration: TEB's own default weights and band
// settings, and the CAP authors' Scout settings as the preset "scout".
//
// Also home of the small helpers the three local baselines share (goal clamping to the
// local map, problem checks, the band_lm alias).
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "capbench/planners/homotopy.hpp"
#include "capbench/planners/local_goal.hpp"
#include "capbench/planners/teb_core.hpp"
#include "capbench/planners/types.hpp"

namespace capbench {

namespace baseline_util {

using capbench::check_problem;  // planners/local_goal.hpp

// The local goal of a goal beyond the map (planners/local_goal.hpp, shared with CAP).
using capbench::LocalGoal;
using capbench::clamp_goal_to_map;

// Where a clamped goal may go when the front end cannot take it (a tree or a steep
// face where the line robot -> goal leaves the map): the goal itself if `free`, then
// the map's samples at least `margin` [m] inside its edge and within `radius` [m] of
// the goal that pass `free`, nearest first (ties in grid order), at most `max_count`,
// each headed along the bearing from the robot. Empty when none is free. Without it a
// front end that rejects a blocked goal fails at every replan while the robot stands
// still, although the real goal lies beyond the map and any free point on the way
// would do.
std::vector<Pose2> free_goal_candidates(const TerrainMap& map, const Pose2& robot, const Pose2& goal, double margin,
                                        double radius, std::size_t max_count,
                                        const std::function<bool(double x, double y)>& free);

}  // namespace baseline_util

struct TebPlannerConfig {
  // TEB's defaults (teb_local_planner's teb_config): dt_ref 0.3, hysteresis 0.1,
  // 4 outer x 5 LM iterations, epsilon 0.05, weights velocity 2, omega 1, accelerations
  // 1, time 1, kinematics_nh 1000, forward drive 1, obstacle 50 (doubled per outer
  // round), via point 1, via points every 0.5 m. Limits are the robot limits CAP runs
  // under (v_max 0.8 m/s, a_max 0.5 m/s^2), for a fair comparison. Set explicitly:
  // the shared core's own defaults are CAP's (which weighs velocity and acceleration
  // 10), and at TEB's weights the optimum may overshoot v_max and a_max by 5-10 %, as
  // TEB's own soft constraints do.
  static TebConfig teb_defaults();
  TebConfig teb = teb_defaults();
  // teb_local_planner's local goal: on the global path 3 m ahead, the band initialised
  // along the path, the goal heading the path's (local_goal.hpp).
  LocalGoalConfig goal;
  // [m] a clamped goal closer to an obstacle than min_obstacle_dist moves to the nearest
  // sample clear of it within this radius (baseline_util::free_goal_candidates). A band
  // ending inside a trunk threads it, and at the trunk's centre the obstacle term has
  // no sideways gradient, so the band may stay there. With capbench's earlier obstacle
  // rule (teb.obstacle_association = nearest, no inflation, one band) TEB drove into such
  // a tree with 0 and reached the goal with 2; with teb_local_planner's association and
  // inflation term it keeps clear with 0 as well (TebPlanner.TargetOnlyFlatWorld...
  // test). Off (0) by default because CAP clamps its goal
  // the same way without moving it, and TEB is CAP without the terrain terms: the
  // comparison should differ in those terms only.
  double goal_search_m = 0.0;
  // Homotopy-class planning (homotopy.hpp), on as teb_local_planner ships it
  // (enable_homotopy_class_planning, max_number_classes 5); homotopy_classes = 1 plans
  // one band.
  HomotopyConfig homotopy;

  // "default" (above) or "scout": the CAP authors' TEB settings for the Scout
  // (max_vel_x 0.6, max_vel_theta 0.2, acc_lim 0.25 linear and angular, footprint
  // 0.93 x 0.70 with min_obstacle_dist 0.3, weight_optimaltime 80, weight_obstacle
  // 100, via points every 0.5 m). The core models the robot as a point, so the
  // footprint's clearance becomes a centre distance: 0.3 m + the inscribed radius
  // 0.35 m = 0.65 m. Throws InputError("<cli>", "teb.preset", ...) for another name.
  static TebPlannerConfig preset(const std::string& name);
  static std::vector<std::string> preset_names() { return {"default", "scout"}; }
  // The preset this config started from (a field, so the saved config names it; set()
  // of "preset" replaces the whole config by preset(value)).
  std::string preset_name = "default";

  // Every field, once (settings.hpp): preset first (so that setting the saved keys in
  // order rebuilds the config), the TebConfig fields under CAP's keys (teb.dt_ref, ...),
  // local_goal, lookahead_m, goal_margin, goal_search_m, the homotopy_* keys.
  void fields(settings::Visitor& v);
  // KEY=VALUE without "teb.", validated; "preset" replaces the config by preset(VALUE),
  // "band_lm" is the old spelling of "solver". Throws InputError("<cli>", "teb.KEY", rule).
  void set(const std::string& key, const std::string& value);
  // Throws InputError("<config>", "teb.<field>", rule).
  void validate() const;
};

class TebPlanner final : public LocalPlanner {
 public:
  // model: the robot for the local goal's standable test (local_goal.hpp).
  explicit TebPlanner(const TebPlannerConfig& config = {}, const RobotModel& model = RobotModel{});

  std::string name() const override { return "teb"; }
  PlanResult plan(const PlanningProblem& problem) override;
  void reset() override { homotopy_.reset(); }
  MotionLimits limits() const override {
    return {cfg_.teb.v_max, cfg_.teb.v_max_backwards, cfg_.teb.a_max, cfg_.teb.omega_max};
  }

  const TebPlannerConfig& config() const { return cfg_; }
  // The selected band's core, and every band of the last plan.
  const TebCore& core() const { return homotopy_.selected(); }
  const HomotopyPlanner& homotopy() const { return homotopy_; }
  const Pose2& local_goal() const { return local_goal_; }

 private:
  TebPlannerConfig cfg_;
  RobotModel model_;
  HomotopyPlanner homotopy_;
  Pose2 local_goal_;
};

}  // namespace capbench
