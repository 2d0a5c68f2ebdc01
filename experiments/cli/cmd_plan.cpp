// capbench plan: one CAP plan on a world's terrain, as the robot would compute it from
// its local map at the start pose.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/experiments/cli.hpp"
#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/robot_model.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/terrain_map.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

namespace {

struct PlanOptions {
  std::string world, planner = "cap", start, goal, global = "none", preset = "contact", map = "local", out;
  std::vector<std::string> sets;
  double local_size = 8.0;  // [m] side of the local map
};

void run_plan(const PlanOptions& o) {
  if (o.planner != "cap")
    throw InputError("<cli>", "--planner", "'" + o.planner + "': unknown planner (known: cap)");
  if (o.map != "local" && o.map != "whole") throw InputError("<cli>", "--map", "'" + o.map + "': expected local or whole");
  if (!(o.local_size > 0.0)) throw InputError("<cli>", "--local-size", "must be > 0");
  const Pose2 start = parse_pose(o.start, "--start", false);
  const Pose2 goal = parse_pose(o.goal, "--goal", true);
  const bool goal_has_yaw = std::count(o.goal.begin(), o.goal.end(), ',') == 2;

  const World world = load_world(o.world);
  world.check_position(start.x, start.y, 0.0, "--start");
  world.check_position(goal.x, goal.y, 0.0, "--goal");
  if (world.robot_file.empty()) throw InputError(world.file, "robot", "the world names no robot file");
  const RobotSpec spec = load_robot(world.robot_file);
  const RobotModel model = RobotModel::preset(o.preset, spec);
  CapConfig cfg;
  for (const auto& kv : o.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("<cli>", "--set", "'" + kv + "': expected KEY=VALUE");
    cfg.set(kv.substr(0, eq), kv.substr(eq + 1));
  }

  const Heightfield mapped = world.mapped_heights();
  // The global path is planned on the whole world (a prior map), then given as via points.
  std::optional<GlobalPath> global_path;
  if (auto source = make_global_path_source(o.global, spec, 1)) {
    const TerrainMap whole(mapped);
    const GlobalPlanResult g = source->plan(whole, start, goal.x, goal.y);
    if (g.status != PlanStatus::kOk)
      throw RunError("global path (" + o.global + "): " + to_string(g.status) + ": " + g.message);
    global_path = g.path;
  }
  const TerrainMap map(o.map == "whole" ? mapped : mapped.crop(start.x, start.y, o.local_size, o.local_size));
  CapPlanner planner(model, cfg);
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = start;
  pb.goal_x = goal.x;
  pb.goal_y = goal.y;
  if (goal_has_yaw) pb.goal_yaw = goal.yaw;
  if (global_path) pb.global_path = &*global_path;
  const PlanResult res = planner.plan(pb);
  const auto& diag = planner.diagnostics();
  const auto& tr = res.trajectory;

  if (!o.out.empty() && res.status == PlanStatus::kOk) {
    std::ostringstream csv;
    csv << "t,x,y,z,yaw,roll,pitch,H,stability_margin\n" << std::setprecision(10);
    for (std::size_t k = 0; k < tr.poses.size(); ++k) {
      const auto& p = tr.poses[k];
      const auto& d = diag[k];
      csv << d.t << ',' << p.x << ',' << p.y << ',' << d.z << ',' << p.yaw << ',' << d.roll << ',' << d.pitch << ','
          << d.H << ',' << d.stability_margin << '\n';
    }
    write_file_atomic(o.out, csv.str());
  }
  int trav = 0;
  double min_margin = diag.empty() ? 0.0 : diag.front().stability_margin;
  for (const auto& d : diag) {
    trav += d.H > 0;
    min_margin = std::min(min_margin, d.stability_margin);
  }
  nlohmann::ordered_json j;
  j["status"] = to_string(res.status);
  if (res.status != PlanStatus::kOk) j["message"] = res.message;
  j["planner"] = planner.name();
  j["preset"] = o.preset;
  j["poses"] = tr.poses.size();
  j["duration_s"] = tr.duration();
  j["length_m"] = tr.length();
  j["traversable_fraction"] = diag.empty() ? 0.0 : static_cast<double>(trav) / diag.size();
  j["min_stability_margin_rad"] = min_margin;
  j["goal_clamped"] = planner.goal_clamped();
  j["local_goal"] = {planner.local_goal().x, planner.local_goal().y};
  j["lm_iterations"] = res.iterations;
  j["field_ms"] = planner.field_ms();
  j["solve_ms"] = planner.solve_ms();
  std::cout << j.dump() << "\n";
  if (res.status != PlanStatus::kOk) throw RunError("plan failed: " + to_string(res.status) + ": " + res.message);
}

}  // namespace

void add_plan_command(CLI::App& app) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* c = app.add_subcommand("plan", "Plan once with a local planner and print a JSON summary");
  c->add_option("WORLD", o->world, "World YAML file")->required();
  c->add_option("--planner", o->planner, "Local planner (cap)");
  c->add_option("--start", o->start, "Start pose x,y,yaw [m, m, rad]")->required();
  c->add_option("--goal", o->goal, "Goal x,y[,yaw] [m, m, rad]")->required();
  c->add_option("--global", o->global, "Global path source: none | hybrid_astar | pf_rrt");
  c->add_option("--preset", o->preset, "Robot model: contact (wheel contacts, default) or paper");
  c->add_option("--set", o->sets, "Override a planner field, KEY=VALUE (e.g. w_capsize=0); repeatable");
  c->add_option("--map", o->map,
                "local: the robot's local map around the start (a goal beyond it is clamped to its edge); whole: "
                "the whole world");
  c->add_option("--local-size", o->local_size, "Side of the local map [m] (default 8)");
  c->add_option("--out", o->out, "Write the trajectory CSV (t,x,y,z,yaw,roll,pitch,H,stability_margin)");
  c->callback([o] { run_plan(*o); });
}

}  // namespace capbench
