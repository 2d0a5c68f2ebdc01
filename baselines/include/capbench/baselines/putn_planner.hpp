#pragma once
// PUTN-like (Jian et al., "PUTN: A Plane-fitting based Uneven Terrain Navigation
// Framework", IROS 2022) as a local planner:
//
// 1. Path. The given global path, or, target only, PF-RRT* (the shared PfRrtStar)
//    from the robot to the goal clamped into the local map, re-planned every
//    `tree_replan_every`-th plan() call (1 = every call: PUTN's 10 Hz at the episode's
//    10 Hz replanning rate). PfRrtStar plans from scratch with its seed and an
//    iteration budget (`tree.iterations`), so runs repeat; OMPL's RRT* cannot be
//    warm-started from an old tree. When a re-plan fails the last path is kept.
// 2. GPR. PUTN's plane-fit traversability tau (a cost in [0, 1]) at path nodes every
//    `gpr_spacing_m` inside the map trains a GP (squared-exponential, PUTN's l, sigma_f,
//    sigma_n) over (x, y); its mean, clipped to [0, 1], is tau along the path.
// 3. Smoothed path: the path's part in the map, resampled every 0.1 m and smoothed by
//    `smooth_iterations` rounds of neighbour averaging (ends fixed).
// 4. NMPC (horizon N = 10, T = 0.2 s, Q = diag(1.2, 1.2, 0), R = diag(0.2, 0.15) as
//    PUTN): single shooting over the inputs (v, omega), solved by Ceres (LM with box
//    bounds v in [0, v_max], |omega| <= omega_max, u_0 within a_max T of the robot's
//    speed; later input steps by a rate hinge). Cost
//      sum_k Q (p_k - r_k)^2 + sum_k R u_k^2          (absolute inputs, as PUTN's code)
//    The reference r_k walks along the smoothed path from the robot's projection at the
//    reference speed v_ref = v_max (1 - tau_gain * tau_gpr) (floored at v_ref_min),
//    projected onto the plane.
//    Terrain-projected dynamics: the robot drives at v along the surface, so its plane
//    motion is  x' = v cos(phi) cos(yaw), y' = v cos(phi) sin(yaw), yaw' = omega  with
//    phi = atan(grad h . (cos yaw, sin yaw)) the slope along the heading at the
//    predicted position. (PUTN's code tracks the path's 3D points with a planar
//    unicycle; projecting the speed by the slope is this reimplementation's reading of
//    its "terrain-projected" model, stated here because it was not confirmed in code.)
// The result is the NMPC's predicted states x_0..x_N (dt = T each), which the common
// episode loop's tracker then follows.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "capbench/baselines/gpr.hpp"
#include "capbench/baselines/pf_rrt.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/planners/types.hpp"
#include "capbench/worlds/robot.hpp"

namespace capbench {

struct PutnNmpcConfig {
  int horizon = 10;      // N
  double dt = 0.2;       // T [s]
  double q_x = 1.2, q_y = 1.2, q_yaw = 0.0;  // [1/m^2, 1/m^2, 1/rad^2]
  double r_v = 0.2;      // [s^2/m^2]
  double r_omega = 0.15; // [s^2/rad^2]
  double v_max = 0.8;    // [m/s] CAP's limit, for fairness
  double omega_max = 1.0;  // [rad/s]
  double a_max = 0.5;    // [m/s^2] rate bound between input steps
  double alpha_max = 1.0;  // [rad/s^2]
  double rate_weight = 100.0;  // weight of the input-rate hinge beyond u_0
  int max_iterations = 20;     // Ceres iterations per solve (a count, so results repeat)
  // The terrain in the NMPC's model x' = v cos(theta) c_x, y' = v sin(theta) c_y:
  // kMap (default), c_x = c_y = cos of the mapped slope along the heading at each
  // predicted pose; kImu, PUTN's MPC.py: c_x = cos(pitch cos(yaw) - roll sin(yaw)),
  // c_y = cos(pitch sin(yaw) + roll cos(yaw)) from the robot's current attitude and
  // heading, held over the horizon.
  enum class Terrain { kMap, kImu };
  Terrain terrain = Terrain::kMap;

  // Every field above, once (settings.hpp), under PUTN's flat keys: nmpc_horizon,
  // nmpc_dt, q_x, q_y, q_yaw, r_v, r_omega, v_max, omega_max, a_max, alpha_max,
  // rate_weight, nmpc_max_iterations, nmpc_terrain.
  void fields(settings::Visitor& v);
};

// PUTN's terrain factors (c_x, c_y) for PutnNmpcConfig::Terrain::kImu (MPC.py):
// cos(pitch cos(yaw) - roll sin(yaw)) and cos(pitch sin(yaw) + roll cos(yaw)).
std::pair<double, double> putn_imu_terrain_factors(const RobotState& state);

struct PutnConfig {
  // PF-RRT* of `preset` (PfRrtConfig::preset) with a smaller budget for 10 Hz
  // re-planning than the global source's (1500 iterations); keys "tree.<key>". Setting
  // "tree.preset" replaces the whole tree config by tree_defaults(value), so it goes
  // before the other tree keys.
  static PfRrtConfig tree_defaults(const std::string& preset = "putn");
  PfRrtConfig tree = tree_defaults();
  GprConfig gpr;        // gpr_length_scale, gpr_sigma_f, gpr_sigma_n
  PutnNmpcConfig nmpc;  // keys nmpc_horizon, nmpc_dt, q_x, ...
  int tree_replan_every = 1;   // plan() calls between PF-RRT* re-plans (target only)
  double gpr_spacing_m = 0.3;  // [m] spacing of GP training nodes along the path
  int gpr_max_points = 60;     // at most this many training nodes (nearest the robot first)
  int smooth_iterations = 10;
  double tau_gain = 1.0;       // v_ref = v_max (1 - tau_gain tau)
  double v_ref_min = 0.2;      // [m/s]
  double goal_margin = 0.3;    // [m] goals outside the local map are clamped this far inside
  // [m] target only: a clamped goal too close to a tree for PF-RRT* moves to the nearest
  // free sample within this radius (baseline_util::free_goal_candidates); 0 keeps it.
  double goal_search_m = 2.0;
  std::uint64_t seed = 1;      // PF-RRT*'s seed

  // Every field, once (settings.hpp): gpr_*, the NMPC's keys, the fields above, seed,
  // and the PF-RRT* config as the group "tree".
  void fields(settings::Visitor& v);
  // KEY=VALUE without "putn.", validated; throws InputError("<cli>", "putn.KEY", rule).
  void set(const std::string& key, const std::string& value);
  void validate() const;  // InputError("<config>", "putn.<field>", rule)
};

class PutnPlanner final : public LocalPlanner {
 public:
  // Forward only (its NMPC bounds v to [0, v_max]).
  MotionLimits limits() const override { return {cfg_.nmpc.v_max, 0.0, cfg_.nmpc.a_max, cfg_.nmpc.omega_max}; }
  PutnPlanner(const RobotSpec& robot, const PutnConfig& config = {});
  ~PutnPlanner() override;

  std::string name() const override { return "putn"; }
  PlanResult plan(const PlanningProblem& problem) override;
  void reset() override;

  const PutnConfig& config() const { return cfg_; }
  // Diagnostics of the last plan.
  const std::vector<Pose2>& smoothed_path() const { return smooth_; }
  const std::vector<double>& path_tau() const { return tau_; }  // GP mean at each smoothed pose
  const std::vector<Pose2>& reference() const { return ref_; }
  const std::vector<double>& inputs() const { return u_; }  // (v_0, omega_0, ...)
  int tree_plans() const { return tree_plans_; }

 private:
  RobotSpec robot_;
  PutnConfig cfg_;
  std::unique_ptr<PfRrtStar> rrt_;
  std::vector<Pose2> tree_path_;  // the last PF-RRT* path (target only)
  int calls_ = 0, tree_plans_ = 0;
  std::vector<Pose2> smooth_, ref_;
  std::vector<double> tau_, u_;
  double last_t_ = 0.0;
};

}  // namespace capbench
