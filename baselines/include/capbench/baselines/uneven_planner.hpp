#pragma once
// Uneven-Planner-like (Xu et al., "An Efficient Trajectory Planner for Car-like Robots
// on Uneven Terrain", IROS 2023), for the diff-drive Scout instead of its car model.
//
// Map: SE(2) -> (z, sigma, n) by PCA of the ground under the footprint (terrain_pca).
// Front end: the given global path (its part inside the local map), or, target only,
// its own Hybrid A* with terrain cost (the shared HybridAStar, whose step cost grows
// with slope and plane-fit roughness) from the robot to the goal, clamped into the map.
// Back end: a smooth time-parameterised trajectory, here a timed elastic band (the
// shared TEB core) initialised on the front-end path and attracted to it by via
// points, plus this planner's terms through the core's hook:
//   cos(xi) >= cos_xi_min          hinge on the PCA normal's z under the footprint
//   sigma   <= sigma_max           hinge on the PCA roughness
//   |v|     <= v_max cos(pitch)    speed along the plane, not its ground projection,
//   |a|     <= a_max cos(pitch)      stays inside the robot's limits: the projected
//   |omega| <= omega_max cos(xi)     bounds shrink with the tilt (pitch of the heading
//                                    for v and a; tilt for the yaw rate about world z)
// with pitch and xi taken per pose (the smaller factor of a segment's two ends) and
// held fixed during each LM run, refreshed every outer iteration. The terrain hinges
// are differentiated numerically (central differences of the continuous PCA map).
//
// Planned once per goal, no replanning (as the original): later plan() calls return
// the stored trajectory re-timed from the current time. A goal outside the local map
// is reached through sub-goals: the stored plan ends at the map edge, and a new plan
// (for the next sub-goal) is made once the robot comes within `subgoal_reach_m` of
// that end or the stored trajectory has run out.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "capbench/baselines/hybrid_astar.hpp"
#include "capbench/baselines/terrain_pca.hpp"
#include "capbench/planners/teb_core.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/planners/types.hpp"
#include "capbench/worlds/robot.hpp"

namespace capbench {

struct UnevenConfig {
  TebConfig teb;  // band back end, under CAP's robot limits (keys without prefix, as CAP's)
  TerrainPcaConfig pca;  // footprint of the PCA (keys pca_length_m, ...)
  double cos_xi_min = 0.8;      // Uneven-Planner's tilt bound (xi <= 36.9 deg)
  double sigma_max = 0.05;      // [m] Uneven-Planner's roughness bound
  double cos_xi_margin = 0.02;  // hinge margin: penalised from cos_xi_min + margin down
  double sigma_margin = 0.005;  // [m] penalised from sigma_max - margin up
  double w_terrain = 1000.0;    // weight of the two terrain hinges
  double goal_margin = 0.3;     // [m] goals outside the local map are clamped this far inside
  double subgoal_reach_m = 1.0; // [m] replan for the next sub-goal this close to a clamped end
  // [m] target only: a clamped goal the front end cannot take (a tree, or ground beyond
  // cos_xi_min / sigma_max) moves to the nearest free sample within this radius
  // (baseline_util::free_goal_candidates); 0 keeps it.
  double goal_search_m = 2.0;
  HybridAStarConfig front;      // keys "front.<key>"

  // Every field, once (settings.hpp): the TebConfig fields, the PCA's, the fields
  // above, and the Hybrid A* config as the group "front".
  void fields(settings::Visitor& v);
  // KEY=VALUE without "uneven.", validated ("band_lm" is the old spelling of "solver");
  // throws InputError("<cli>", "uneven.KEY", rule).
  void set(const std::string& key, const std::string& value);
  void validate() const;  // InputError("<config>", "uneven.<field>", rule)
};

class UnevenPlanner final : public LocalPlanner {
 public:
  UnevenPlanner(const RobotSpec& robot, const UnevenConfig& config = {});
  ~UnevenPlanner() override;

  std::string name() const override { return "uneven"; }
  PlanResult plan(const PlanningProblem& problem) override;
  void reset() override;
  MotionLimits limits() const override {
    return {cfg_.teb.v_max, cfg_.teb.v_max_backwards, cfg_.teb.a_max, cfg_.teb.omega_max};
  }

  const UnevenConfig& config() const { return cfg_; }
  // The stored plan (absolute, from the time it was made) and how many plans were made.
  const TimedTrajectory& stored() const { return stored_; }
  const GlobalPath& front_path() const { return front_; }
  int plans_made() const { return plans_made_; }
  bool stored_end_is_subgoal() const { return subgoal_; }
  // Calls at which a new plan failed and the stored one, still running, was kept.
  int kept_plans() const { return kept_plans_; }

 private:
  PlanResult plan_new(const PlanningProblem& pb);
  TimedTrajectory retimed(double t) const;

  RobotSpec robot_;
  UnevenConfig cfg_;
  TebCore core_;
  std::unique_ptr<HybridAStar> astar_;
  TimedTrajectory stored_;
  GlobalPath front_;
  double t_plan_ = 0.0;
  double goal_x_ = 0.0, goal_y_ = 0.0;
  bool subgoal_ = false;
  int plans_made_ = 0, kept_plans_ = 0;
};

}  // namespace capbench
