// capbench.run_episode: one closed-loop episode (Alg. 1) made as `capbench episode`
// makes it (experiments/cli/cmd_episode.cpp): the same EpisodeJob, so the summary is
// the CLI's summary.json, and optionally the same output folder.
#include <pybind11/stl.h>

#include <filesystem>
#include <optional>

#include "bindings.hpp"
#include "capbench/experiments/episode_job.hpp"
#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/provenance.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/safety.hpp"

namespace capbench::python {

namespace {

// A task of the world (None: its first; a name; an index) or start and goal.
EpisodeTask task_of(const World& world, const py::object& task, const py::object& start, const py::object& goal) {
  EpisodeTask t;
  if (!start.is_none() || !goal.is_none()) {
    if (!task.is_none()) throw InputError("<python>", "task", "give either task or start and goal, not both");
    if (start.is_none()) throw InputError("<python>", "start", "is required with goal");
    if (goal.is_none()) throw InputError("<python>", "goal", "is required with start");
    t.name = "custom";
    t.start = pose_of(start.cast<py::sequence>(), "start", true);
    bool has_yaw = false;
    const Pose2 g = pose_of(goal.cast<py::sequence>(), "goal", true, &has_yaw);
    t.goal_x = g.x;
    t.goal_y = g.y;
    if (has_yaw) t.goal_yaw = g.yaw;
  } else {
    const Task* w = nullptr;
    if (task.is_none()) {
      if (world.tasks.empty()) throw InputError(world.file, "tasks", "the world has no task: give task or start and goal");
      w = &world.tasks.front();
    } else if (py::isinstance<py::int_>(task)) {
      const auto k = task.cast<long long>();
      if (k < 0 || k >= static_cast<long long>(world.tasks.size()))
        throw InputError("<python>", "task", std::to_string(k) + ": the world has " + std::to_string(world.tasks.size()) +
                                                 " tasks");
      w = &world.tasks[static_cast<std::size_t>(k)];
    } else {
      w = &world.task(task.cast<std::string>());
    }
    t.name = w->name;
    t.start = w->start;
    t.goal_x = w->goal_x;
    t.goal_y = w->goal_y;
    t.goal_yaw = w->goal_yaw;
  }
  if (!world.ground.contains(t.goal_x, t.goal_y)) throw InputError("<python>", "goal", "is outside the map");
  world.check_position(t.start.x, t.start.y, 0.0, "start");
  return t;
}

struct EpisodeRequest {
  std::string planner = "cap", global = "none";
  std::uint64_t seed = 1;
  std::optional<double> timeout;
  KeyValues set;
};

// The job of `capbench episode` (cmd_episode.cpp job_of); every input checked here.
EpisodeJob job_of(const World& world, const RobotSpec& robot, EpisodeTask task, const EpisodeRequest& r) {
  EpisodeJob job;
  job.world = &world;
  job.robot = &robot;
  job.task = std::move(task);
  for (const auto& [key, value] : r.set) {
    if (key.rfind("ground.", 0) == 0) continue;  // with_ground_settings applied it to the world
    if (!apply_episode_setting(job.config, key, value)) job.planner_set.emplace_back(key, value);
  }
  if (r.timeout) job.config.timeout_s = *r.timeout;
  job.config.sim.seed = r.seed;
  job.config.validate("<python>");
  job.global_set = take_global_plugin_settings(r.global, job.planner_set);
  job.local_planner = r.planner;
  // Checked without making a plugin's planner: one that cannot be made is the status.
  (void)local_planner_config(r.planner, robot, job.planner_set);
  job.global_source = r.global;
  job.global_seed = r.seed;
  (void)resolved_global_config(r.global, robot, job.global_set);

  EpisodeProvenance& p = job.provenance;
  p.world_name = world.name;
  p.world_file = world.file;
  p.world_hash = world_content_hash(world);
  p.suite = suite_record(world, job.task.name);
  p.robot_file = portable_path(world.robot_file, std::filesystem::absolute(world.file).parent_path());
  p.robot_file_hash = file_content_hash(world.robot_file);
  p.planner = r.planner;
  p.global = r.global;
  p.seed = r.seed;
  return job;
}

// Every physics step of the episode (the samples the metrics use), column by column.
py::dict series_dict(const TimeSeries& s) {
  py::dict d;
  const std::size_t n = s.size();
  d["t"] = column(n, [&](std::size_t k) { return s[k].t; });
  d["x"] = column(n, [&](std::size_t k) { return s[k].x; });
  d["y"] = column(n, [&](std::size_t k) { return s[k].y; });
  d["z"] = column(n, [&](std::size_t k) { return s[k].z; });
  d["roll"] = column(n, [&](std::size_t k) { return s[k].roll; });
  d["pitch"] = column(n, [&](std::size_t k) { return s[k].pitch; });
  d["yaw"] = column(n, [&](std::size_t k) { return s[k].yaw; });
  d["v"] = column(n, [&](std::size_t k) { return s[k].v; });
  d["omega"] = column(n, [&](std::size_t k) { return s[k].omega; });
  d["cmd_v"] = column(n, [&](std::size_t k) { return s[k].cmd_v; });
  d["cmd_omega"] = column(n, [&](std::size_t k) { return s[k].cmd_omega; });
  d["stability_margin"] = column(n, [&](std::size_t k) { return s[k].stability_margin; });
  d["H"] = column(n, [&](std::size_t k) { return s[k].H; });
  return d;
}

py::dict run_episode_py(const std::shared_ptr<World>& world_ptr, const std::string& planner, const std::string& global,
                        const py::object& task, const py::object& start, const py::object& goal, std::uint64_t seed,
                        std::optional<double> timeout, const py::object& settings, const std::optional<std::string>& out) {
  EpisodeRequest r;
  r.planner = planner;
  r.global = global;
  r.seed = seed;
  r.timeout = timeout;
  r.set = settings_of(settings);
  const std::shared_ptr<const World> world = with_ground_settings(world_ptr, r.set);
  if (world->robot_file.empty()) throw InputError(world->file, "robot", "the world names no robot file");
  const RobotSpec robot = load_robot(world->robot_file);
  EpisodeJob job = job_of(*world, robot, task_of(*world, task, start, goal), r);

  EpisodeOutcome o;
  {
    py::gil_scoped_release unlocked;
    job.provenance.git_revision = git_revision();
    o = run_episode_job(job);
    if (out) write_episode_folder(*out, o);
  }
  py::dict d;
  d["status"] = o.status();
  d["success"] = o.success();
  d["summary"] = to_python(o.summary);
  d["series"] = o.own_status ? py::object(py::none()) : py::object(series_dict(o.result.series));
  return d;
}

}  // namespace

void bind_episode(py::module_& m) {
  m.def("run_episode", &run_episode_py, py::arg("world"), py::arg("planner") = "cap", py::arg("global_source") = "none",
        py::arg("task") = py::none(), py::arg("start") = py::none(), py::arg("goal") = py::none(), py::arg("seed") = 1,
        py::arg("timeout") = py::none(), py::arg("settings") = py::none(), py::arg("out") = py::none(),
        R"(Runs one closed-loop episode as `capbench episode` does. task: a task name or index of the world
(None: its first), or start (x, y[, yaw]) and goal (x, y[, yaw]) instead. settings: {KEY: VALUE} as
`--set` (episode.*, sim.*, mpc.*, ground.*, <planner>.*, <global plugin>.*). planner and global_source:
a built-in name or that of a plugin load_plugin loaded. out: also write the CLI's output folder.
Returns {'status', 'success', 'summary' (summary.json as a dict), 'series' (numpy arrays of every
physics step: t, x, y, z, roll, pitch, yaw, v, omega, cmd_v, cmd_omega, stability_margin, H; None
when nothing drove)}. The GIL is released while the episode runs.)");
}

}  // namespace capbench::python
