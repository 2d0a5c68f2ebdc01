#pragma once
// Uneven-Planner-like (Xu et al., "An Efficient Trajectory Planner for Car-like Robots
// on Uneven Terrain", IROS 2023), for the diff-drive Scout instead of its car model.
//
// Map: SE(2) -> (z, sigma, n) by PCA of the ground under the footprint (terrain_pca).
// Front end: the given global path (its part inside the local map), or, target only,
// its own Hybrid A* with terrain cost (the shared HybridAStar: capbench's search by
// default, or the original's kino A* with front.preset = uneven) from the robot to the
// goal, clamped into the map. sigma is the original's 3 lambda_min / sum(lambda) by
// default (sigma_form; terrain_pca.hpp).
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
// And the original's own dynamic bounds (back_end/src/alm_traj_opt.cpp, with the
// attitude of terrain_pca.hpp's TerrainAttitude), each switchable:
//   |a_lon / cos(varphi_x) + g sin(phi_x)| <= a_lon_max   at each inner pose (gravity_acc_bounds)
//   |a_lat / cos(varphi_y) + g sin(phi_y)| <= a_lat_max   at each segment's midpoint
//   |omega / cos(xi)| / sqrt((v / cos(varphi_x))^2 + curvature_delta) <= curvature_max
//                                                         at each segment's midpoint (curvature_bound)
// with a_lon = 2 (v2 - v1) / (dt1 + dt2) between two segments and a_lat = v omega on one;
// these follow the terrain under the pose as it moves (the PCA through central
// differences, the band's kinematics through automatic differentiation). At rest the
// first bound allows at most asin(a_lon_max / g) of pitch along the heading (30.6 deg
// at the original's 5 m/s^2 and 9.81 m/s^2); the band's own a_max (the robot's limit)
// still applies on top. The original's ALM drives these to feasibility; here, by
// default, they are hinges like the others, weighted w_dynamics, so they bend the band
// without holding it to the bound everywhere (constraint_method = alm: the original's
// augmented Lagrangian over the band's outer iterations). w_roughness_cost adds the
// original's roughness cost rho_ter * integral of sigma^2 dt (off by default).
//
// Planned once per goal, no replanning (as the original): later plan() calls return
// the stored trajectory re-timed from the current time. A goal outside the local map
// is reached through sub-goals: the stored plan ends at the map edge, and a new plan
// (for the next sub-goal) is made once the robot comes within `subgoal_reach_m` of
// that end or the stored trajectory has run out.
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "capbench/baselines/hybrid_astar.hpp"
#include "capbench/baselines/terrain_pca.hpp"
#include "capbench/planners/teb_core.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/planners/types.hpp"
#include "capbench/worlds/robot.hpp"

namespace ceres {
class CostFunction;
}

namespace capbench {

// How the original's bounds (gravity-augmented accelerations, curvature, tilt,
// roughness) enter the band: kPenalty, hinges weighted w_dynamics / w_terrain with
// margins (capbench's); kAlm, the original's PHR augmented Lagrangian
// (alm_traj_opt): per-constraint multipliers mu <- max(0, mu + rho g) updated at every
// outer iteration, residual sqrt(rho) max(0, g + mu / rho), rho starting at the term's
// weight and growing by 1 + alm_gamma up to alm_beta times that, g measured from the
// hinges' margins (bound - penalty_epsilon, cos_xi_min + cos_xi_margin, sigma_max -
// sigma_margin): ALM settles on its bound, so the margin keeps that inside the
// original's. The band's own speed and acceleration limits stay penalties in both.
enum class ConstraintMethod { kPenalty, kAlm };
const std::vector<std::pair<ConstraintMethod, std::string>>& constraint_method_names();  // "penalty", "alm"

struct UnevenConfig {
  TebConfig teb;  // band back end, under CAP's robot limits (keys without prefix, as CAP's)
  TerrainPcaConfig pca;  // footprint and sigma form of the PCA (keys pca_length_m, ..., sigma_form)
  double cos_xi_min = 0.8;      // Uneven-Planner's tilt bound (xi <= 36.9 deg)
  // Uneven-Planner's roughness bound (max_sig), in the unit of pca.sigma_form: none for
  // the ratio, [m] for rms.
  double sigma_max = 0.05;
  double cos_xi_margin = 0.02;  // hinge margin: penalised from cos_xi_min + margin down
  double sigma_margin = 0.005;  // penalised from sigma_max - margin up (sigma's unit)
  double w_terrain = 1000.0;    // weight of the two terrain hinges
  bool gravity_acc_bounds = true;  // the two gravity-augmented acceleration bounds (the original's)
  double a_lon_max = 5.0;          // [m/s^2] max_acc_lon
  double a_lat_max = 10.0;         // [m/s^2] max_acc_lat
  double gravity = 9.81;           // [m/s^2] the original's
  bool curvature_bound = true;     // the curvature bound (the original's)
  double curvature_max = 2.1;      // [1/m] max_kap
  double curvature_delta = 0.01;   // [m^2/s^2] delta_sigl: keeps the bound finite at rest
  // Weight of the acceleration and curvature hinges: that of the robot's own velocity and
  // acceleration limits (TebConfig w_velocity, w_acceleration). A stiffer weight
  // enforced the gravity bound no better on steep planes after the band's few LM
  // iterations and let the soft speed limit slip further where the bounds compete.
  double w_dynamics = 10.0;
  // [1/s] The original's roughness cost rho_ter * integral of sigma^2 dt (rho_ter 10 in
  // its configs); 0 leaves it out (capbench's default).
  double w_roughness_cost = 0.0;
  ConstraintMethod constraint_method = ConstraintMethod::kPenalty;
  double alm_gamma = 1.0;    // the original's gamma: rho doubles per outer iteration
  double alm_beta = 1000.0;  // the original's beta / rho (1000 / 1): the cap on rho's growth
  double goal_margin = 0.3;     // [m] goals outside the local map are clamped this far inside
  double subgoal_reach_m = 1.0; // [m] replan for the next sub-goal this close to a clamped end
  // [m] target only: a clamped goal the front end cannot take (a tree, or ground beyond
  // cos_xi_min / sigma_max) moves to the nearest free sample within this radius
  // (baseline_util::free_goal_candidates); 0 keeps it.
  double goal_search_m = 2.0;
  // Target only: plan once, front end and back end, on the prior global map (the
  // world's mapped heights, PlanningProblem::prior_map), as the original plans once per
  // goal on its prior map (the paper's target-only setting implies that map); false:
  // replan on the local map towards sub-goals clamped to it (capbench's earlier form).
  bool prior_map = true;
  // The front end, keys "front.<key>": capbench's diff-drive Hybrid A* by default (turns on
  // the spot, which the original's car cannot make); front.preset = uneven gives the
  // original's kino A* (hybrid_astar.hpp), forward arcs only, which gets stuck where a
  // car would have to reverse.
  HybridAStarConfig front;

  // Every field, once (settings.hpp): the TebConfig fields, the PCA's, the fields
  // above, and the Hybrid A* config as the group "front".
  void fields(settings::Visitor& v);
  // KEY=VALUE without "uneven.", validated ("band_lm" is the old spelling of "solver";
  // "front.preset" replaces the whole front config); throws InputError("<cli>",
  // "uneven.KEY", rule).
  void set(const std::string& key, const std::string& value);
  void validate() const;  // InputError("<config>", "uneven.<field>", rule)
};

// The original's dynamic bounds as band terms (exposed for tests). Each returns a new
// cost function the caller owns; `map` must outlive it.
namespace uneven_terms {

struct DynamicBounds {
  double sw = 1.0;  // sqrt of the weight
  double gravity = 9.81, a_lon_max = 5.0, a_lat_max = 10.0;  // [m/s^2]
  double curvature_max = 2.1, curvature_delta = 0.01;        // [1/m], [m^2/s^2]
  double eps = 0.0;  // hinge margin (the band's penalty_epsilon)
  bool gravity_acc = true, curvature = true;  // which residuals are live (a dead one is 0)
  // Augmented Lagrangian instead of the hinge: residual sqrt(rho) max(0, g + mu / rho)
  // with g = |value| - (bound - eps) and the multiplier of each residual.
  bool alm = false;
  double rho = 1.0, mu_lon = 0.0, mu_lat = 0.0, mu_curv = 0.0;
};

// Parameter blocks: poses a, b, c (x, y, yaw) and the gaps dt1, dt2 of a -> b -> c.
// Residual: sw * hinge(|a_lon / cos(varphi_x) + g sin(phi_x)| <= a_lon_max) at b.
ceres::CostFunction* longitudinal_cost(const TerrainMap& map, const TerrainPcaConfig& pca, const DynamicBounds& b);
// Parameter blocks: poses a, b and the gap dt of the segment a -> b. Residuals, at the
// segment's midpoint pose: sw * hinge of the lateral bound, sw * hinge of the curvature bound.
ceres::CostFunction* segment_cost(const TerrainMap& map, const TerrainPcaConfig& pca, const DynamicBounds& b);

}  // namespace uneven_terms

class UnevenPlanner final : public LocalPlanner {
 public:
  UnevenPlanner(const RobotSpec& robot, const UnevenConfig& config = {});
  ~UnevenPlanner() override;

  std::string name() const override { return "uneven"; }
  PlanResult plan(const PlanningProblem& problem) override;
  void reset() override;
  bool uses_prior_map() const override { return cfg_.prior_map; }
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
