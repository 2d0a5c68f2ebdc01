#pragma once
// A timed elastic band (Roesmann et al.) solved by Levenberg-Marquardt (ceres::Solve,
// or BandLm with solver = band_lm: CAP's default): the core shared by CAP and the TEB
// baseline (CAP = this core + terrain terms added through TebTermHook).
//
// The band is poses s_1..s_n (x, y, yaw) and time gaps dT_1..dT_{n-1}. Every term is a
// weighted squared penalty (soft constraint): total time, non-holonomic kinematics
// (the segment direction bisects the two headings), forward drive, linear and angular
// velocity and acceleration limits as hinge penalties with margin epsilon, clearance
// from the map's obstacle samples (TEB's association and inflation buffer by default),
// and attraction to via points of a global path. Each
// outer iteration resizes the band (dt_ref with hysteresis), re-associates obstacles
// and via points with poses (they are held constant while LM runs, as in TEB), lets
// the hook refresh its per-pose data, builds the problem once through BandSolver (the
// band, the held poses, every term) and lets the chosen solver run `inner_iterations`
// LM steps on it.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "capbench/planners/band_lm.hpp"
#include "capbench/planners/types.hpp"
#include "capbench/worlds/settings.hpp"

namespace capbench {

class YamlReader;

// The least-squares solver of every outer iteration. kCeres: ceres::Solve (trust-region
// LM, SPARSE_NORMAL_CHOLESKY, its bounded line search for the dt >= 0.01 s bound).
// kBandLm: BandLm (band_lm.hpp), the same step rule on the banded normal equations.
enum class TebSolver { kCeres, kBandLm };
const std::vector<std::pair<TebSolver, std::string>>& teb_solver_names();

// Which obstacle samples get a clearance term at a free pose. kNearest: the single
// nearest sample within 2 (min_obstacle_dist + epsilon) + 0.5 m (capbench's earlier
// rule). kTeb: teb_local_planner's AddEdgesObstacles: every sample closer than
// obstacle_inclusion_factor * min_obstacle_dist, and of the others within
// obstacle_cutoff_factor * min_obstacle_dist the nearest left and the nearest right of
// the pose's heading.
enum class TebObstacleAssociation { kNearest, kTeb };
const std::vector<std::pair<TebObstacleAssociation, std::string>>& teb_obstacle_association_names();

// The direction sign of a segment's velocity (teb_terms.hpp segment_velocity): kHard,
// the sign of the projection on the heading; kSmooth, TEB's fast_sigmoid(100 proj).
enum class TebVelocitySign { kHard, kSmooth };
const std::vector<std::pair<TebVelocitySign, std::string>>& teb_velocity_sign_names();

// One pass of resize(): kCapbench, the earlier loop (no recheck of a changed gap, the
// last gap keeps its surplus); kTeb, TimedElasticBand::autoResize's loop body (a split
// or merged gap is checked again at once, the last gap's surplus over dt_ref dropped).
enum class TebResizeRule { kCapbench, kTeb };
const std::vector<std::pair<TebResizeRule, std::string>>& teb_resize_rule_names();

const std::vector<std::pair<LmStepRule, std::string>>& lm_step_rule_names();
const std::vector<std::pair<LmLineSearch, std::string>>& lm_line_search_names();

struct TebConfig {
  // Band resizing [s]: split gaps above 2*dt_ref, merge gaps below dt_ref - hysteresis.
  double dt_ref = 0.3;
  double dt_hysteresis = 0.1;
  int min_poses = 3;
  int max_poses = 200;
  // Passes of resize() until nothing changes (teb_local_planner: 1, fast_mode), and the
  // rule of one pass.
  int resize_passes = 100;
  TebResizeRule resize_rule = TebResizeRule::kCapbench;
  int outer_iterations = 4;  // resize + re-associate, then LM
  int inner_iterations = 5;  // LM iterations per outer iteration
  // Limits (the paper's v_max and a_max) [m/s, m/s^2, rad/s, rad/s^2].
  double v_max = 0.8;
  double v_max_backwards = 0.2;
  double omega_max = 1.0;
  double a_max = 0.5;
  double alpha_max = 1.0;
  // Hinge margin: a bound b is penalised from b - epsilon on, so the optimum stays
  // inside the bound despite the soft weights [same units as each bound].
  double penalty_epsilon = 0.05;
  // Clearance [m] from the robot centre to the nearest obstacle sample centre: the
  // Scout's half width 0.35 m plus a 0.15 m margin.
  double min_obstacle_dist = 0.5;
  TebObstacleAssociation obstacle_association = TebObstacleAssociation::kTeb;
  double obstacle_inclusion_factor = 1.5;  // kTeb: every sample within this x min_obstacle_dist
  double obstacle_cutoff_factor = 5.0;     // kTeb: no sample beyond this x min_obstacle_dist
  // TEB's buffer zone (EdgeInflatedObstacle): each obstacle term gets a second residual
  // sqrt(w_inflation) max(0, inflation_dist - d). As in TEB it is there only when
  // inflation_dist > min_obstacle_dist (and here also w_inflation > 0).
  double inflation_dist = 0.6;
  double w_inflation = 0.1;
  TebVelocitySign velocity_sign = TebVelocitySign::kHard;
  // Via points are taken from the global path every `via_spacing` [m].
  double via_spacing = 0.5;
  // Weights: TEB's defaults, except velocity and acceleration (TEB: 2 and 1), which
  // at TEB's values let the optimum overshoot v_max and a_max by 5-10 %.
  double w_time = 1.0;
  double w_kinematics_nh = 1000.0;
  double w_kinematics_forward = 1.0;
  double w_velocity = 10.0;
  double w_omega = 1.0;
  double w_acceleration = 10.0;
  double w_alpha = 1.0;
  double w_obstacle = 50.0;
  double w_obstacle_growth = 2.0;  // the obstacle weight is multiplied by this each outer round
  double w_via = 1.0;
  // Replan from scratch (LineToGoal) when the goal moved more than this [m].
  double goal_jump = 1.0;
  // TebConfig's default is Ceres (the TEB and Uneven-like baselines); CAP's is BandLm
  // (cap_teb_defaults() in cap_planner.hpp), for its speed (results/NOTES.md).
  TebSolver solver = TebSolver::kCeres;
  // BandLm's step rule: Ceres' trust region (default) or g2o's Levenberg (TEB's solver);
  // g2o needs solver = band_lm.
  LmStepRule lm_step_rule = LmStepRule::kCeres;
  // The ceres step rule's line search interpolation (band_lm.hpp: LmLineSearch): cubic
  // (Ceres' default) or quadratic (trial points without Jacobians); needs solver = band_lm.
  LmLineSearch lm_line_search = LmLineSearch::kCubic;
  // TEB's isTrajectoryFeasible on the first poses after each plan (feasible()): poses
  // 0..feasibility_check_poses (0: no check; TEB's feasibility_check_no_poses 5, the
  // default), and the radius [m] around a pose centre that must hold no obstacle sample
  // (the footprint's inscribed radius: half the Scout's 0.70 m body width). A plan that
  // fails it is no_solution and drops the bands (TebPlanner, CapPlanner).
  int feasibility_check_poses = 5;
  double feasibility_radius = 0.35;

  // Every field above, once (settings.hpp); CAP and the TEB baselines list them with
  // their own prefix (cap.dt_ref, teb.dt_ref).
  void fields(settings::Visitor& v);
  // InputError("<config>", prefix + "." + field, rule) for a bad value.
  void validate(const std::string& prefix) const;
};

// The previous release's spelling `<prefix>band_lm = 0 | 1` of `<prefix>solver = ceres |
// band_lm` (documented in the README, to be removed in the next release): the (key,
// value) to set instead; other keys pass unchanged. Throws InputError("<cli>",
// prefix + "band_lm", rule) for a value other than 0 or 1.
std::pair<std::string, std::string> teb_setting_alias(const std::string& key, const std::string& value,
                                                      const std::string& prefix);

// Poses as raw arrays so Ceres can use them as parameter blocks in place.
struct Band {
  std::vector<std::array<double, 3>> poses;  // x [m], y [m], yaw [rad]
  std::vector<double> dt;                    // [s], size poses.size() - 1
  std::size_t size() const { return poses.size(); }
  TimedTrajectory to_trajectory() const;
};

// Extension point for extra per-pose terms (CAP's capsizing term).
class TebTermHook {
 public:
  virtual ~TebTermHook() = default;
  // Once per outer iteration, after resizing: refresh per-pose data (e.g. theta_c).
  virtual void prepare(const Band& band) = 0;
  // Add residual blocks on band.poses[k].data() (3 doubles each) and &band.dt[k].
  // Poses first..last (inclusive) have a free yaw; the others are held constant.
  virtual void add_terms(TermSink& sink, Band& band, std::size_t first, std::size_t last) = 0;
};

// The least-squares problem of one outer iteration as a solver holds it: TebCore
// registers the band and adds every term through this one interface, whichever solver
// (TebConfig::solver) runs it.
class BandSolver : public TermSink {
 public:
  struct Result {
    int iterations = 0;
    double final_cost = 0.0;  // NaN when the solver could not trust its result
  };
  // The band's parameter blocks: every pose (x, y, yaw) and every time gap, each gap
  // bounded below by `min_dt`.
  virtual void add_band(Band& band, double min_dt) = 0;
  virtual void hold_pose(double* pose) = 0;      // x, y and yaw constant
  virtual void hold_position(double* pose) = 0;  // x and y constant, yaw free
  virtual Result solve(int max_iterations) = 0;
};

std::unique_ptr<BandSolver> make_band_solver(TebSolver solver, LmStepRule step_rule = LmStepRule::kCeres,
                                             LmLineSearch line_search = LmLineSearch::kCubic);

struct TebSolveInfo {
  int lm_iterations = 0;
  double final_cost = 0.0;
  bool numerical_failure = false;
};

class TebCore {
 public:
  explicit TebCore(const TebConfig& config);

  const TebConfig& config() const { return cfg_; }
  const Band& band() const { return band_; }
  Band& band() { return band_; }
  void reset() { band_ = {}; }

  // Warm start from the previous band when it exists and the goal has not jumped:
  // prune poses behind the robot, replace the first by the robot's pose and the last
  // by the goal; otherwise LineToGoal (poses about dt_ref apart in time along the line),
  // or with `way` along the polyline robot -> way -> goal (the global path's points
  // before a path-based local goal, LocalGoal::way).
  void initialise(const RobotState& state, const Pose2& goal, bool goal_yaw_fixed,
                  const std::vector<Pose2>& way = {});
  // Runs the outer iterations. `hook` may be null (plain TEB).
  TebSolveInfo optimise(const PlanningProblem& problem, bool goal_yaw_fixed, TebTermHook* hook);

  // Band resizing (exposed for tests).
  void resize();

  // TEB's isTrajectoryFeasible on the band: poses 0..min(look_ahead, n - 1), and between
  // consecutive checked poses ceil(d / feasibility_radius) - 1 evenly spaced points where
  // they are further apart than feasibility_radius; a point fails when it is off the map
  // or an obstacle sample centre lies closer than feasibility_radius. look_ahead <= 0
  // checks nothing (true); an empty band is infeasible. The one-argument form uses
  // feasibility_check_poses.
  bool feasible(const PlanningProblem& problem, int look_ahead) const;
  bool feasible(const PlanningProblem& problem) const { return feasible(problem, cfg_.feasibility_check_poses); }

  // The obstacle sample centres obstacle_association links to a pose, in the order
  // their terms are added (exposed for tests).
  std::vector<Eigen::Vector2d> associated_obstacles(const TerrainMap& map, const std::array<double, 3>& pose) const;
  // The clearance terms of band pose k at obstacle weight w_obs: one per associated
  // sample, with the inflation residual where it applies (exposed for tests).
  void add_obstacle_terms(TermSink& sink, const TerrainMap& map, std::size_t k, double w_obs);

 private:
  void resize_teb();

  TebConfig cfg_;
  Band band_;
  double last_goal_x_ = 0.0, last_goal_y_ = 0.0;
};

}  // namespace capbench
