// capbench episode: one closed-loop navigation episode (Alg. 1), its output
// directory, and the summary JSON on stdout.
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <tuple>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/experiments/cli.hpp"
#include "capbench/experiments/episode.hpp"
#include "capbench/experiments/episode_job.hpp"
#include "capbench/experiments/episode_output.hpp"
#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/experiments/provenance.hpp"
#include "capbench/experiments/runner.hpp"
#include "capbench/experiments/snapshots.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

namespace {

struct EpisodeArgs {
  std::string world;
  std::string planner = "cap";
  std::string planner_plugin;  // a shared object (plugin.hpp): its planner instead of --planner
  std::string global = "none";
  std::string global_plugin;  // a shared object (plugin.hpp): its global path source instead of --global
  std::string task;
  std::string start, goal;
  std::uint64_t seed = 1;
  std::optional<double> timeout;
  std::optional<double> wall_limit;  // [s] default_episode_wall_limit_s of the timeout
  std::vector<std::string> settings;
  std::string replay;  // a summary.json to run again
  std::string out;
  std::string snapshot;  // "5,10,event": rendered from the output folder after the episode
  std::string snapshot_camera = "chase";
  std::string snapshot_size = "1280x720";
};

EpisodeTask task_of(const EpisodeArgs& a, const World& world) {
  EpisodeTask task;
  if (!a.task.empty() && (!a.start.empty() || !a.goal.empty()))
    throw InputError("<cli>", "--task", "give either --task or --start and --goal, not both");
  if (!a.start.empty() || !a.goal.empty()) {
    if (a.start.empty()) throw InputError("<cli>", "--start", "is required with --goal");
    if (a.goal.empty()) throw InputError("<cli>", "--goal", "is required with --start");
    task.name = "custom";
    task.start = parse_pose(a.start, "--start", true);
    const auto g = parse_numbers(a.goal, "--goal", 2, 3);
    task.goal_x = g[0];
    task.goal_y = g[1];
    if (g.size() > 2) task.goal_yaw = g[2];
  } else {
    if (world.tasks.empty() && a.task.empty())
      throw InputError(world.file, "tasks", "the world has no task: give --task or --start and --goal");
    const Task& t = a.task.empty() ? world.tasks.front() : world.task(a.task);
    task.name = t.name;
    task.start = t.start;
    task.goal_x = t.goal_x;
    task.goal_y = t.goal_y;
    task.goal_yaw = t.goal_yaw;
  }
  if (!world.ground.contains(task.goal_x, task.goal_y))
    throw InputError("<cli>", "--goal", "(" + std::to_string(task.goal_x) + ", " + std::to_string(task.goal_y) +
                                            ") is outside the map");
  world.check_position(task.start.x, task.start.y, 0.0, "--start");
  return task;
}

// "--set KEY=VALUE" split at its '='.
std::pair<std::string, std::string> key_value_of(const std::string& s) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("<cli>", "--set", "'" + excerpt(s) + "': expected KEY=VALUE");
  return {s.substr(0, eq), s.substr(eq + 1)};
}

// The job of an episode given on the command line. Every input is checked here, so
// that bad input is exit 2 before anything runs (the job itself turns failures into
// statuses).
EpisodeJob job_of(const EpisodeArgs& a, const World& world, const RobotSpec& robot) {
  EpisodeJob job;
  job.world = &world;
  job.robot = &robot;
  job.task = task_of(a, world);
  for (const auto& s : a.settings) {
    const auto [key, value] = key_value_of(s);
    if (key.rfind("ground.", 0) == 0) continue;  // run_episode_command applied it to the world
    if (!apply_episode_setting(job.config, key, value)) job.planner_set.emplace_back(key, value);
  }
  if (a.timeout) job.config.timeout_s = *a.timeout;
  job.config.sim.seed = a.seed;
  job.config.validate("<cli>");
  std::string planner = a.planner;
  if (!a.planner_plugin.empty()) {
    const PluginInfo& plugin = load_plugin(a.planner_plugin, PluginKind::kPlanner, "--planner-plugin");
    planner = plugin.name;
    job.planner_plugin_file = plugin.file;
  }
  std::string global = a.global;
  if (!a.global_plugin.empty()) {
    const PluginInfo& plugin = load_plugin(a.global_plugin, PluginKind::kGlobalPath, "--global-plugin");
    global = plugin.name;
    job.global_plugin_file = plugin.file;
    job.global_set = take_global_plugin_settings(global, job.planner_set);
  }
  job.local_planner = planner;
  (void)local_planner_config(planner, robot, job.planner_set);  // validates the planner and its settings
  job.global_source = global;
  job.global_seed = a.seed;
  (void)resolved_global_config(global, robot, job.global_set);  // validates the source and its settings

  EpisodeProvenance& p = job.provenance;
  p.world_name = world.name;
  p.world_file = world.file;
  p.world_hash = world_content_hash(world);
  p.suite = suite_record(world, job.task.name);
  p.robot_file = portable_path(world.robot_file, std::filesystem::absolute(world.file).parent_path());  // as the world names it
  p.robot_file_hash = file_content_hash(world.robot_file);
  p.planner = planner;
  p.global = global;
  p.seed = a.seed;
  return job;
}

SnapshotConfig snapshots_of(const EpisodeArgs& a) {
  SnapshotConfig snapshots;
  if (!a.snapshot.empty()) {
    snapshots.at = parse_snapshot_times(a.snapshot, "<cli>", "--snapshot");
    snapshots.camera = a.snapshot_camera;
    std::tie(snapshots.width, snapshots.height) = parse_image_size(a.snapshot_size, "<cli>", "--snapshot-size");
    snapshots.validate("<cli>", "--snapshot-");
  }
  return snapshots;
}

// Runs the job on a thread of its own and waits at most limit_s for it: its outcome, or
// none past the limit. The thread is then left running (nothing can stop a hung planner
// safely) with `job` in use, so the caller must end the process without returning.
std::optional<EpisodeOutcome> run_within(const EpisodeJob& job, double limit_s) {
  struct Shared {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    std::optional<EpisodeOutcome> outcome;
    std::exception_ptr error;
  };
  auto shared = std::make_shared<Shared>();
  std::thread worker([&job, shared] {
    std::optional<EpisodeOutcome> o;
    std::exception_ptr error;
    try {
      o.emplace(run_episode_job(job));
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lk(shared->m);
    shared->outcome = std::move(o);
    shared->error = error;
    shared->done = true;
    shared->cv.notify_all();
  });
  std::unique_lock<std::mutex> lk(shared->m);
  if (!shared->cv.wait_for(lk, std::chrono::duration<double>(limit_s), [&] { return shared->done; })) {
    worker.detach();
    return std::nullopt;
  }
  lk.unlock();
  worker.join();
  if (shared->error) std::rethrow_exception(shared->error);
  return std::move(shared->outcome);
}

void run_episode_command(const EpisodeArgs& a, const CLI::App& cmd) {
  if (a.wall_limit && !(*a.wall_limit > 0.0 && *a.wall_limit <= 1e8))
    throw InputError("<cli>", "--wall-limit", "must be a number of seconds in (0, 1e8]");
  require_writable_folder(a.out, "--out");
  if (a.replay.empty() && a.world.empty()) throw InputError("<cli>", "WORLD", "is required (or --replay SUMMARY)");
  if (!a.replay.empty()) {
    // A replay runs what the record says: nothing else may change it.
    for (const char* o : {"--planner", "--planner-plugin", "--global", "--global-plugin", "--task", "--start", "--goal",
                          "--seed", "--timeout", "--set"})
      if (cmd.get_option(o)->count() > 0)
        throw InputError("<cli>", o, "cannot be given with --replay (the record holds every setting)");
  }
  if (cmd.get_option("--planner")->count() > 0 && cmd.get_option("--planner-plugin")->count() > 0)
    throw InputError("<cli>", "--planner-plugin", "give either --planner or --planner-plugin, not both");
  if (cmd.get_option("--global")->count() > 0 && cmd.get_option("--global-plugin")->count() > 0)
    throw InputError("<cli>", "--global-plugin", "give either --global or --global-plugin, not both");
  const SnapshotConfig snapshots = snapshots_of(a);

  std::optional<EpisodeRecord> record;
  if (!a.replay.empty()) record = read_episode_record(a.replay, a.world);
  World world = load_world(record ? record->world_file : a.world);
  if (record) {
    world.contact = record->ground;
  } else {
    for (const auto& s : a.settings) {
      const auto [key, value] = key_value_of(s);
      apply_ground_setting(world.contact, key, value);
    }
  }
  const RobotSpec robot = record ? record->robot : load_robot(world.robot_file);
  EpisodeJob job = record ? replay_job(*record, world) : job_of(a, world, robot);
  job.robot = &robot;
  job.provenance.git_revision = git_revision();

  // Past the wall-clock limit the episode is written as the runner writes a hung one:
  // status timeout, nothing run (the forced job builds no planner).
  const double wall_limit_s = a.wall_limit ? *a.wall_limit : default_episode_wall_limit_s(job.config.timeout_s);
  std::optional<EpisodeOutcome> ran = run_within(job, wall_limit_s);
  const bool abandoned = !ran;
  if (abandoned) {
    EpisodeJob forced = job;
    forced.forced = std::make_pair(std::string(kWallTimeout), wall_limit_detail(wall_limit_s));
    ran.emplace(run_episode_job(forced));
  }
  const EpisodeOutcome& o = *ran;
  try {
    write_episode_folder(a.out, o);
  } catch (const std::runtime_error& e) {
    throw RunError(e.what());
  }
  if (o.own_status) std::cerr << "capbench episode: " << o.status() << ": " << o.summary["detail"].get<std::string>() << "\n";
  if (snapshots.enabled() && !o.own_status) {
    // After the episode, from its output files: the results above cannot depend on it.
    const auto shots = take_episode_snapshots(a.out, world, robot, snapshots);
    std::size_t missing = 0;
    for (const auto& shot : shots["snapshots"]) missing += shot["error"].is_null() ? 0 : 1;
    if (missing > 0)
      std::cerr << "capbench episode: " << missing << " of " << shots["snapshots"].size()
                << " snapshots not rendered" << (shots["error"].is_null() ? "" : ": " + shots["error"].get<std::string>())
                << " (see " << a.out << "/snapshots.json)\n";
  }
  std::cout << o.summary.dump(2) << "\n";
  if (abandoned) {
    // The episode's thread still runs and refers to this frame: end here, as after any
    // finished episode (exit code 0), without unwinding under it.
    std::cout.flush();
    std::cerr.flush();
    std::_Exit(0);
  }
}

}  // namespace

void add_episode_commands(CLI::App& app) {
  auto a = std::make_shared<EpisodeArgs>();
  CLI::App* cmd = app.add_subcommand("episode", "Run one closed-loop navigation episode and print its summary JSON");
  cmd->add_option("WORLD", a->world, "World YAML file (with --replay: the world file, if not the recorded one)");
  cmd->add_option("--planner", a->planner, "Local planner: cap, teb, putn or uneven")->capture_default_str();
  cmd->add_option("--planner-plugin", a->planner_plugin,
                  "A planner plugin's shared object (capbench/experiments/plugin.hpp), instead of --planner; its "
                  "settings: --set NAME.KEY=VALUE");
  cmd->add_option("--global", a->global, "Global path source: none | hybrid_astar | pf_rrt")
      ->capture_default_str();
  cmd->add_option("--global-plugin", a->global_plugin,
                  "A global-path plugin's shared object (capbench/experiments/plugin.hpp), instead of --global; its "
                  "settings: --set NAME.KEY=VALUE");
  cmd->add_option("--task", a->task, "Task of the world (default: its first)");
  cmd->add_option("--start", a->start, "Start pose x,y[,yaw] [m, m, rad] instead of a task");
  cmd->add_option("--goal", a->goal, "Goal x,y[,yaw] [m, m, rad] instead of a task");
  cmd->add_option("--seed", a->seed, "Seed of the sensor noise")->check(seed_validator())->capture_default_str();
  cmd->add_option("--timeout", a->timeout, "Episode timeout [s] of simulated time (default 120)");
  cmd->add_option("--wall-limit", a->wall_limit,
                  "Wall-clock limit [s] against a planner that hangs: past it the episode is written with status "
                  "timeout, as `capbench run` writes one (default max(1800, 60 x the timeout))");
  cmd->add_option("--set", a->settings,
                  "KEY=VALUE overrides: episode.*, sim.*, mpc.*, ground.*, <planner>.* (e.g. cap.w_capsize=0), or a "
                  "global-path plugin's <name>.*")
      ->take_all();
  cmd->add_option("--replay", a->replay,
                  "Run again the episode a summary.json records, from the record alone (same summary and series)");
  cmd->add_option("--out", a->out, "Output directory (created if missing)")->required();
  cmd->add_option("--snapshot", a->snapshot,
                  "Snapshots after the episode, e.g. 5,10,event [s or 'event'], into DIR/snapshots/");
  cmd->add_option("--snapshot-camera", a->snapshot_camera, "Snapshot camera: chase, top or orbit")
      ->capture_default_str();
  cmd->add_option("--snapshot-size", a->snapshot_size, "Snapshot size WIDTHxHEIGHT [px]")->capture_default_str();
  cmd->callback([a, cmd] { run_episode_command(*a, *cmd); });
}

}  // namespace capbench
