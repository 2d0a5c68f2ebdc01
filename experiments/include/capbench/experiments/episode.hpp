#pragma once
// One closed-loop navigation episode (Alg. 1 of the paper): the simulation steps at
// its physics rate; at the replanning rate the local planner gets the sensed state
// and the local map and returns a trajectory (warm-started: the planner keeps its own
// state between plan() calls); at the control rate the MPC tracker turns the latest
// trajectory into a (v, omega) command. The episode ends when the robot is within
// eta of the goal, when the simulator raises an event, when the planner fails, or at
// the timeout.
//
// Simulated time never depends on wall-clock time: the planner's compute time is
// measured (steady_clock) and reported beside the results, but by default the
// command takes effect at the simulated instant it was asked for, as if planning
// were instantaneous. With charge_compute_time the command is delayed by the measured
// planning and tracking latency, as on a real robot; results then depend on the
// machine and its load and are no longer bitwise reproducible.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "capbench/experiments/metrics.hpp"
#include "capbench/planners/mpc_tracker.hpp"
#include "capbench/planners/robot_model.hpp"
#include "capbench/planners/types.hpp"
#include "capbench/sim/simulation.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

// [s] the longest episode.timeout_s accepted.
constexpr double kMaxEpisodeTimeout = 3600.0;

struct EpisodeConfig {
  double replan_hz = 10.0;        // [Hz] local planner rate; physics_hz must be a multiple
  double control_hz = 20.0;       // [Hz] MPC rate; physics_hz must be a multiple
  double log_hz = 50.0;           // [Hz] rate of timeseries.csv; physics_hz must be a multiple
  double goal_tolerance = 0.3;    // [m] eta: planar distance to the goal that counts as reached
  double timeout_s = 120.0;       // [s] simulated time
  bool charge_compute_time = false;  // see the header comment: off keeps results bitwise reproducible
  SimConfig sim;                  // seed: set from the episode's seed
  MpcConfig mpc;

  // Every field, grouped "episode", "sim" and "mpc" (the keys of --set and of an
  // experiment's settings).
  void fields(settings::Visitor& v);
  // Throws InputError(file, "episode.<field>" / "sim.<field>" / "mpc.<field>", rule).
  void validate(const std::string& file = "<config>") const;
};

// Applies one "--set KEY=VALUE" for episode.*, sim.* or mpc.* keys. Returns false for
// a key with another prefix (a planner key); throws InputError("<cli>", KEY, rule)
// for an unknown key of these prefixes or a bad value.
bool apply_episode_setting(EpisodeConfig& cfg, const std::string& key, const std::string& value);

enum class EpisodeStatus {
  kReached,
  kTippedOver,
  kCollision,
  kTerrainCollision,
  kHighCentred,
  kStuck,
  kOutOfMap,
  kTimeout,
  kPlannerFailure,
  kNumericalFailure,
};
// "reached", "tipped_over", "collision", "terrain_collision", "high_centred", "stuck",
// "out_of_map", "timeout",
// "planner_failure", "numerical_failure"
std::string to_string(EpisodeStatus s);

// What to run: a world, a start and a goal.
struct EpisodeTask {
  std::string name;  // task name, or "custom"
  Pose2 start;
  double goal_x = 0.0, goal_y = 0.0;
  std::optional<double> goal_yaw;
  // A global path the local planner is given (via points); null: target only.
  std::shared_ptr<const GlobalPath> global_path;
};

// One replanning step's output trajectory, for trajectories.csv.
struct ReplanRecord {
  int index = 0;
  double t = 0.0;  // [s] simulated time of the plan
  PlanStatus status = PlanStatus::kNoSolution;
  TimedTrajectory trajectory;  // empty unless status is ok
  // Poses of an ok plan outside the traversable set (untraversable_poses()).
  int untraversable = 0;
};

// The poses of `traj` the robot could not hold, judged on the local map it was planned
// on: off the map, on an obstacle sample, or headed where Eq. 8 (the robot's contact
// rectangle, no margin, the contact plane of Eq. 9 from the map's heights) says it
// tips. The planner's own status says nothing of this: a plan can be `ok` and leave
// the traversable set.
int untraversable_poses(const TimedTrajectory& traj, const TerrainMap& map, const RobotModel& model);

struct EpisodeResult {
  EpisodeStatus status = EpisodeStatus::kTimeout;
  std::string detail;         // why it ended, in words
  double end_time = 0.0;      // [s] simulated
  TimeSeries series;          // every physics step (the metrics use all of them)
  int log_every = 1;          // timeseries.csv keeps every log_every-th sample
  std::vector<ReplanRecord> replans;
  int plan_failures = 0;      // plans with a status other than ok (tracking went on)
  int plans_untraversable = 0;  // ok plans with a pose outside the traversable set
  std::vector<double> plan_latency_ms;  // wall clock, one per replan
  std::vector<double> mpc_latency_ms;   // wall clock, one per control step
  double wall_time_s = 0.0;
  // Wall clock per stage of the loop, summed over the episode [ms] (BM_EpisodeStages):
  // physics (Bullet's step and the state read back), sensing (the sensed state and the
  // ray-cast local map with its noise), map (the planner's TerrainMap of it: slopes,
  // obstacles), plan, check (the plan's traversability count), track (the MPC), record
  // (the time series sample with its stability margin). Never part of the results.
  struct StageTimes {
    double physics = 0, sensing = 0, map = 0, plan = 0, check = 0, track = 0, record = 0;
  } stage_ms;

  // Metrics (see metrics.hpp for the definitions).
  double upsilon = 0.0, max_abs_roll = 0.0, max_abs_pitch = 0.0;
  std::optional<double> time_to_goal;
  double path_length = 0.0;
  double final_distance_to_goal = 0.0;
  double min_stability_margin = 0.0;
  double time_h_zero = 0.0;
  std::optional<double> stuck_at;  // from the time series, a cross-check of the simulator's event

  bool success() const { return status == EpisodeStatus::kReached; }
};

// `cfg` with the tracker's limits resolved for `planner` (MpcConfig::take_limits): what
// run_episode runs and what the summary records.
EpisodeConfig with_planner_limits(const EpisodeConfig& cfg, const LocalPlanner& planner);

// Runs one episode with `planner` (reset first). Throws InputError for an invalid
// config or an infeasible start (off the map, inside a tree); everything that goes
// wrong once the robot drives (including planner exceptions and NaNs) is a status.
EpisodeResult run_episode(const World& world, const RobotSpec& robot, const EpisodeTask& task, LocalPlanner& planner,
                          const EpisodeConfig& cfg);

// How a drive ends after a physics step: the simulator's first event, or a state that
// is not finite (a numerical failure); nullopt while the robot drives on. run_episode
// ends on it, and so does the Python environment (python/), so that both stop on the
// same events.
struct DriveEnd {
  EpisodeStatus status = EpisodeStatus::kNumericalFailure;
  std::string detail;
};
std::optional<DriveEnd> drive_end(const Simulation& sim, const SimState& state);

// Every pose and step of a plan finite (and no step negative): what run_episode and
// `capbench plan` demand of a plan a planner calls ok before using it.
bool finite_trajectory(const TimedTrajectory& t);

// eta of the episode: `state` within `goal_tolerance` [m] (planar) of the task's goal.
bool goal_reached(const SimState& state, const EpisodeTask& task, double goal_tolerance);

// Ground normal (body z axis) for roll and pitch in the ZYX convention of SimState.
Eigen::Vector3d body_up(double roll, double pitch, double yaw);

}  // namespace capbench
