// capbench plan: one plan of any local planner on a world's terrain, made and scored
// as plan_once.hpp says; the summary on stdout, the scored poses into --out.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/experiments/cli.hpp"
#include "capbench/experiments/plan_once.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

namespace {

struct PlanOptions {
  std::string world, planner = "cap", start, goal, global = "none", map = "local", out;
  std::string planner_plugin, global_plugin;  // shared objects, instead of --planner / --global
  bool planner_given = false, global_given = false;
  std::optional<std::string> preset;
  std::vector<std::string> sets;
  double local_size = 8.0;  // [m] side of the local map
  std::uint64_t seed = 1;   // of the PF-RRT* global source
};

PlanRequest request_of(const PlanOptions& o) {
  PlanRequest r;
  r.start = parse_pose(o.start, "--start", false);
  r.goal = parse_pose(o.goal, "--goal", true);
  r.goal_has_yaw = std::count(o.goal.begin(), o.goal.end(), ',') == 2;
  r.planner = o.planner;
  r.global = o.global;
  r.map = o.map;
  r.local_size = o.local_size;
  r.seed = o.seed;
  r.preset = o.preset;
  // --set KEY=VALUE as `capbench episode` reads it, limited to what one plan uses.
  for (const auto& kv : o.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("<cli>", "--set", "'" + kv + "': expected KEY=VALUE");
    r.set.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  return r;
}

void run_plan(const PlanOptions& o) {
  if (!o.out.empty()) require_output_file(o.out, "--out");
  if (o.map != "local" && o.map != "whole") throw InputError("<cli>", "--map", "'" + o.map + "': expected local or whole");
  if (!(o.local_size > 0.0)) throw InputError("<cli>", "--local-size", "must be > 0");
  if (o.planner_given && !o.planner_plugin.empty())
    throw InputError("<cli>", "--planner-plugin", "give either --planner or --planner-plugin, not both");
  if (o.global_given && !o.global_plugin.empty())
    throw InputError("<cli>", "--global-plugin", "give either --global or --global-plugin, not both");
  PlanRequest r = request_of(o);
  // Plugins register their planner or source under its name, as `capbench episode` loads them.
  const PluginInfo* planner_plugin =
      o.planner_plugin.empty() ? nullptr : &load_plugin(o.planner_plugin, PluginKind::kPlanner, "--planner-plugin");
  const PluginInfo* global_plugin =
      o.global_plugin.empty() ? nullptr : &load_plugin(o.global_plugin, PluginKind::kGlobalPath, "--global-plugin");
  if (planner_plugin) r.planner = planner_plugin->name;
  if (global_plugin) r.global = global_plugin->name;
  const ParamOverrides global_set = take_global_plugin_settings(r.global, r.set);

  const World world = load_world(o.world);
  world.check_position(r.start.x, r.start.y, 0.0, "--start");
  world.check_position(r.goal.x, r.goal.y, 0.0, "--goal");
  if (world.robot_file.empty()) throw InputError(world.file, "robot", "the world names no robot file");
  const RobotSpec spec = load_robot(world.robot_file);
  // All input is checked (planner name, keys, values, global source) before any work.
  LocalPlannerInstance inst = make_local_planner(r.planner, spec, plan_overrides(r, "<cli>", "--preset"));
  std::unique_ptr<GlobalPathSource> source = make_global_source(r.global, spec, r.seed, global_set);

  const PlanOutcome out = plan_once(world, spec, r, inst, source.get());
  if (!out.global_error.empty()) throw RunError(out.global_error);
  const PlanResult& res = out.result;
  const auto& tr = res.trajectory;
  if (!o.out.empty() && res.status == PlanStatus::kOk) {
    std::ostringstream csv;
    csv << "t,x,y,z,yaw,roll,pitch,H,stability_margin\n" << std::setprecision(10);
    for (std::size_t k = 0; k < tr.poses.size(); ++k) {
      const auto& p = tr.poses[k];
      const auto& d = out.scores[k];
      csv << d.t << ',' << p.x << ',' << p.y << ',' << d.z << ',' << p.yaw << ',' << d.roll << ',' << d.pitch << ','
          << d.H << ',' << d.stability_margin << '\n';
    }
    write_file_atomic(o.out, csv.str());
  }
  auto summary = out.summary;
  if (planner_plugin) summary["local_planner_plugin"] = plugin_record(*planner_plugin, o.planner_plugin);
  if (global_plugin) summary["global_path_plugin"] = plugin_record(*global_plugin, o.global_plugin);
  std::cout << summary.dump() << "\n";
  if (res.status != PlanStatus::kOk) throw RunError("plan failed: " + to_string(res.status) + ": " + res.message);
}

}  // namespace

void add_plan_command(CLI::App& app) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* c = app.add_subcommand("plan", "Plan once with a local planner and print a JSON summary");
  c->add_option("WORLD", o->world, "World YAML file")->required();
  c->add_option("--planner", o->planner, "Local planner: cap | teb | putn | uneven")->capture_default_str();
  c->add_option("--planner-plugin", o->planner_plugin,
                "A planner plugin's shared object (capbench/experiments/plugin.hpp), instead of --planner; its "
                "settings: --set NAME.KEY=VALUE");
  c->add_option("--start", o->start, "Start pose x,y,yaw [m, m, rad]")->required();
  c->add_option("--goal", o->goal, "Goal x,y[,yaw] [m, m, rad]")->required();
  c->add_option("--global", o->global, "Global path source: none | hybrid_astar | pf_rrt")->capture_default_str();
  c->add_option("--global-plugin", o->global_plugin,
                "A global-path plugin's shared object, instead of --global; its settings: --set NAME.KEY=VALUE");
  c->add_option("--seed", o->seed, "Seed of the PF-RRT* global source")->check(seed_validator())->capture_default_str();
  c->add_option("--preset", o->preset,
                "cap: robot model contact (default) | paper (= cap.model); teb: default | scout (= teb.preset)");
  c->add_option("--set", o->sets,
                "Override a planner field, <planner>.KEY=VALUE as in `capbench episode` (e.g. teb.w_obstacle=100); "
                "a KEY without prefix is the chosen planner's; repeatable")
      ->take_all();
  c->add_option("--map", o->map,
                "local: the robot's local map around the start (a goal beyond it is clamped to its edge); whole: "
                "the whole world");
  c->add_option("--local-size", o->local_size, "Side of the local map [m] (default 8)");
  c->add_option("--out", o->out, "Write the trajectory CSV (t,x,y,z,yaw,roll,pitch,H,stability_margin)");
  c->callback([o, c] {
    o->planner_given = c->count("--planner") > 0;
    o->global_given = c->count("--global") > 0;
    run_plan(*o);
  });
}

}  // namespace capbench
