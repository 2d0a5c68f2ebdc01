// capbench path WORLD --source hybrid_astar|pf_rrt [--task NAME] ...: one global path
// over the whole world's mapped heights, printed as one JSON object, written as CSV.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/baselines/hybrid_astar.hpp"
#include "capbench/baselines/pf_rrt.hpp"
#include "capbench/experiments/cli.hpp"
#include "capbench/experiments/episode_job.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/terrain_map.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

namespace {

struct PathArgs {
  std::string world, source, task, start, goal, out;
  std::string global_plugin;  // a plugin's shared object, instead of --source
  std::uint64_t seed = 1;
  std::vector<std::string> params;
};

double round_to(double v, double q) { return std::round(v / q) * q; }

ParamOverrides parse_params(const std::vector<std::string>& items) {
  ParamOverrides out;
  for (const auto& s : items) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("<cli>", "--param", "'" + s + "': expected KEY=VALUE");
    out.emplace_back(s.substr(0, eq), s.substr(eq + 1));
  }
  return out;
}

std::string path_csv(const TerrainMap& map, const GlobalPath& path) {
  std::ostringstream s;
  s << "x,y,yaw,z,slope_deg\n";
  char line[160];
  for (const auto& p : path.poses) {
    std::snprintf(line, sizeof line, "%.4f,%.4f,%.5f,%.4f,%.3f\n", p.x, p.y, p.yaw, map.height(p.x, p.y),
                  map.slope_rad(p.x, p.y) * 180.0 / M_PI);
    s << line;
  }
  return s.str();
}

void run_path(const PathArgs& a) {
  if (!a.out.empty()) require_output_file(a.out, "--out");
  if (a.source.empty() == a.global_plugin.empty())
    throw InputError("<cli>", a.source.empty() ? "--source" : "--global-plugin",
                     "give either --source or --global-plugin, one of them");
  if (a.source == "none")
    throw InputError("<cli>", "--source", "'none' is the target-only guidance: there is no path to plan");
  const PluginInfo* plugin =
      a.global_plugin.empty() ? nullptr : &load_plugin(a.global_plugin, PluginKind::kGlobalPath, "--global-plugin");
  const std::string name = plugin ? plugin->name : a.source;
  const World w = load_world(a.world);
  const Task& task = a.task.empty() ? w.tasks.front() : w.task(a.task);
  Pose2 start = task.start;
  double gx = task.goal_x, gy = task.goal_y;
  const auto& g = w.ground.geometry();
  if (!a.start.empty()) {
    start = parse_pose(a.start, "--start", true);
    if (!g.contains(start.x, start.y)) throw InputError("<cli>", "--start", "'" + a.start + "' is off the map");
  }
  if (!a.goal.empty()) {
    const Pose2 q = parse_pose(a.goal, "--goal", true);
    if (!g.contains(q.x, q.y)) throw InputError("<cli>", "--goal", "'" + a.goal + "' is off the map");
    gx = q.x;
    gy = q.y;
  }
  const RobotSpec robot = load_robot(w.robot_file);
  ParamOverrides params = parse_params(a.params);
  // A plugin's settings are NAME.KEY (the built-in sources' keys have no prefix).
  if (plugin)
    for (auto& kv : params)
      if (kv.first.rfind(name + ".", 0) != 0) kv.first = name + "." + kv.first;
  auto source = make_global_source(name, robot, a.seed, params);
  const TerrainMap map(w.mapped_heights());

  const auto t0 = std::chrono::steady_clock::now();
  GlobalPlanResult r = source->plan(map, start, gx, gy);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (r.status == PlanStatus::kOk) {
    if (std::string defect = global_path_defect(r.path); !defect.empty()) {
      r.status = PlanStatus::kNumericalFailure;  // as an episode records it
      r.message = std::move(defect);
    }
  }

  nlohmann::ordered_json j;
  j["world"] = w.name;
  j["task"] = task.name;
  j["source"] = source->name();
  if (plugin) j["global_path_plugin"] = plugin_record(*plugin, a.global_plugin);
  j["seed"] = a.seed;
  j["status"] = to_string(r.status);
  if (!r.message.empty()) j["message"] = r.message;
  j["start"] = {start.x, start.y, start.yaw};
  j["goal"] = {gx, gy};
  j["straight_line_m"] = round_to(std::hypot(gx - start.x, gy - start.y), 1e-4);
  if (r.status == PlanStatus::kOk) {
    const GlobalPathStats st = measure_path(map, r.path, robot);
    j["length_m"] = round_to(st.length_m, 1e-4);
    j["max_slope_deg"] = round_to(st.max_slope_deg, 1e-3);
    if (std::isfinite(st.min_clearance_m)) j["min_clearance_m"] = round_to(st.min_clearance_m, 1e-4);
    else j["min_clearance_m"] = nullptr;  // no obstacle on the map
    j["footprint_collisions"] = st.footprint_collisions;
    // The robot standing on the path (its contact rectangle's plane, heading the path's).
    const PathAttitude att = path_attitude(map, r.path, robot);
    j["max_pitch_deg"] = round_to(att.max_pitch_rad * 180.0 / M_PI, 1e-3);
    j["max_roll_deg"] = round_to(att.max_roll_rad * 180.0 / M_PI, 1e-3);
    j["poses"] = r.path.poses.size();
    j["spacing_m"] = r.path.spacing;
  }
  if (const auto* h = dynamic_cast<const HybridAStar*>(source.get())) {
    j["expansions"] = h->last_stats().expansions;
    j["analytic_expansion"] = h->last_stats().analytic;
    if (r.status == PlanStatus::kOk) j["cost"] = round_to(h->last_stats().cost, 1e-4);
  } else if (const auto* p = dynamic_cast<const PfRrtStar*>(source.get())) {
    j["iterations"] = p->last_stats().iterations;
    j["first_solution_iteration"] = p->last_stats().first_solution_iteration;
    if (r.status == PlanStatus::kOk) j["cost"] = round_to(p->last_stats().cost, 1e-4);
  }
  j["solve_ms"] = round_to(ms, 0.01);  // measured, not a result
  if (r.status == PlanStatus::kOk && !a.out.empty()) write_file_atomic(a.out, path_csv(map, r.path));
  std::cout << j.dump() << "\n";
  std::cout.flush();
  // The status is data on stdout; a failed plan still exits 1 so scripts notice.
  if (r.status != PlanStatus::kOk) throw RunError(to_string(r.status) + ": " + r.message);
}

}  // namespace

void add_path_command(CLI::App& app) {
  auto a = std::make_shared<PathArgs>();
  CLI::App* cmd = app.add_subcommand("path", "Plan one global path (Hybrid A* or PF-RRT*) over a whole world");
  cmd->add_option("WORLD", a->world, "World YAML file")->required();
  cmd->add_option("--source", a->source, "hybrid_astar | pf_rrt (or --global-plugin)");
  cmd->add_option("--global-plugin", a->global_plugin,
                  "A global-path plugin's shared object (capbench/experiments/plugin.hpp), instead of --source");
  cmd->add_option("--task", a->task, "Task name (default: the world's first task)");
  cmd->add_option("--start", a->start, "Override the task's start: x,y[,yaw]");
  cmd->add_option("--goal", a->goal, "Override the task's goal: x,y");
  cmd->add_option("--seed", a->seed, "Seed of the sampling planner (pf_rrt)")->check(seed_validator());
  cmd->add_option("--param", a->params, "KEY=VALUE override of the source's config (repeatable)");
  cmd->add_option("--out", a->out, "Write the path as CSV (x,y,yaw,z,slope_deg)");
  cmd->callback([a] { run_path(*a); });
}

}  // namespace capbench
