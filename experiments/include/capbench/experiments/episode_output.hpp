#pragma once
// The files of one episode's output directory:
//   summary.json      status, metrics, seed, git revision, resolved config; every
//                     wall-clock figure lives in its "timing" block, so the rest is
//                     byte-identical between runs of the same episode.
//   timeseries.csv    t, x, y, z, roll, pitch, yaw, v, omega, cmd_v, cmd_omega,
//                     stability_margin, H at episode.log_hz (default 50 Hz).
//   latencies.csv     one row per replanning step: planning latency [ms] (wall clock,
//                     so it differs between runs).
//   trajectories.csv  every planned trajectory: replan index, plan time, pose index,
//                     time along the trajectory, x, y, yaw.
// Every file is written to a temporary name and renamed, so a reader never sees a
// partial file. This module owns the format: it writes the folder and reads it back
// (read_episode_log, for snapshots and `capbench render --episode`).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "capbench/experiments/episode.hpp"
#include "capbench/worlds/pose.hpp"

namespace capbench {

// What the summary records beside the result itself.
struct EpisodeProvenance {
  std::string world_name;
  std::string world_file;
  std::string world_hash;  // world_content_hash (experiment.hpp)
  std::string robot_file;
  std::string robot_file_hash;  // file_content_hash of the robot file (experiment.hpp)
  std::string planner;             // local planner name
  std::string global = "none";     // global path source
  std::uint64_t seed = 0;
  std::string git_revision;        // "unknown" where there is no git
  nlohmann::ordered_json planner_config;
  nlohmann::ordered_json suite;    // suite_record(); null for a world of no suite
};

// A suite world's labels and the task's difficulty, for summary.json's "suite": null
// when the world is not a suite's.
nlohmann::ordered_json suite_record(const World& world, const std::string& task);

nlohmann::ordered_json episode_summary(const EpisodeResult& r, const EpisodeTask& task, const EpisodeConfig& cfg,
                                       const GroundContact& ground, const RobotSpec& robot,
                                       const EpisodeProvenance& p);
std::string timeseries_csv(const EpisodeResult& r);
std::string latencies_csv(const EpisodeResult& r);
std::string trajectories_csv(const EpisodeResult& r);

// Creates `dir` if needed and writes the four files; throws std::runtime_error when
// a file cannot be written (no partial file is left behind).
void write_episode_output(const std::string& dir, const EpisodeResult& r, const nlohmann::ordered_json& summary);

// Writes `text` to `path` through a temporary file and a rename.
void write_text_atomic(const std::string& path, const std::string& text);

nlohmann::ordered_json to_json(const EpisodeConfig& cfg);
// Every parameter of the robot file (not its path).
nlohmann::ordered_json to_json(const RobotSpec& robot);

// ---- reading a folder back ----

// Times are logged with 9 significant digits: a time this close to the log's ends still
// counts as inside it.
constexpr double kLogTimeSlack = 1e-6;  // [s]

// One row of timeseries.csv.
struct LoggedPose {
  double t = 0.0;                          // [s]
  double x = 0.0, y = 0.0, z = 0.0;        // [m] chassis centre of mass
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  // [rad] ZYX: R = Rz(yaw) Ry(pitch) Rx(roll)
};

// One successful plan of trajectories.csv.
struct LoggedPlan {
  int replan = 0;
  double t_plan = 0.0;  // [s] simulated time the plan was made
  std::vector<Pose2> poses;
};

struct EpisodeLog {
  std::string dir;
  std::string world;    // summary.json "world" (the world's name)
  std::string planner;  // summary.json "planner"
  std::string status;   // summary.json "status"
  double end_time = 0.0;               // [s] metrics.episode_time_s
  std::optional<double> time_to_goal;  // [s] metrics.time_to_goal_s
  std::vector<LoggedPose> samples;     // in time order
  std::vector<LoggedPlan> plans;       // in replanning order; failed plans left out

  // When the event that ended the episode happened: the goal reached (time to goal)
  // or a simulator or planner event (tipped_over, collision, stuck, out_of_map,
  // planner_failure, numerical_failure: the episode's end). nullopt for a timeout
  // and for the runner's own statuses, which are no events of the drive.
  std::optional<double> event_time() const;
  // The last sample at or before t (t within the logged span).
  const LoggedPose& pose_at(double t) const;
  // The plan being tracked at t: the latest made at or before t; nullptr when none.
  const LoggedPlan* plan_at(double t) const;
};

// A recorded value as `--set` spells it: strings as they are, numbers in JSON's
// round-trip form, bools as true/false, lists as [a,b,...]; null as "".
std::string recorded_value_text(const nlohmann::json& v);

// Every leaf of a recorded config as (KEY, VALUE text), groups as "group.key", keys
// prefixed with `prefix`, in the record's order: what a replay sets and what an export
// lists.
void recorded_settings(const nlohmann::json& config, const std::string& prefix,
                       std::vector<std::pair<std::string, std::string>>& out);

// Reads DIR/summary.json, DIR/timeseries.csv and DIR/trajectories.csv (as
// episode_output.cpp writes them). Throws InputError naming the file and the field.
EpisodeLog read_episode_log(const std::string& dir);

}  // namespace capbench
