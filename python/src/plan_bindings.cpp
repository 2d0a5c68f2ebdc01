// capbench.plan: one plan of a local planner, made and scored as `capbench plan` does
// (experiments/plan_once.hpp).
#include <pybind11/stl.h>

#include <algorithm>
#include <optional>

#include "bindings.hpp"
#include "capbench/baselines/global_sources.hpp"
#include "capbench/experiments/plan_once.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench::python {

namespace {

// Everything after the input checks (plan_once.hpp); runs without the GIL. A failed
// global path is a status here, not an exception.
PlanOutcome run_plan(const World& world, const RobotSpec& spec, const PlanRequest& r, LocalPlannerInstance& inst,
                     GlobalPathSource* source) {
  PlanOutcome o = plan_once(world, spec, r, inst, source);
  if (!o.global_error.empty())
    o.summary = {{"status", "global_plan_failed"}, {"message", o.global_error}, {"global", r.global}};
  return o;
}

py::dict trajectory_dict(const PlanOutcome& o) {
  const auto& p = o.result.trajectory.poses;
  const auto& s = o.scores;
  const std::size_t n = std::min(p.size(), s.size());
  py::dict d;
  d["t"] = column(n, [&](std::size_t k) { return s[k].t; });
  d["x"] = column(n, [&](std::size_t k) { return p[k].x; });
  d["y"] = column(n, [&](std::size_t k) { return p[k].y; });
  d["z"] = column(n, [&](std::size_t k) { return s[k].z; });
  d["yaw"] = column(n, [&](std::size_t k) { return p[k].yaw; });
  d["roll"] = column(n, [&](std::size_t k) { return s[k].roll; });
  d["pitch"] = column(n, [&](std::size_t k) { return s[k].pitch; });
  d["H"] = column(n, [&](std::size_t k) { return s[k].H; });
  d["stability_margin"] = column(n, [&](std::size_t k) { return s[k].stability_margin; });
  return d;
}

py::object plan(const std::shared_ptr<World>& world_ptr, const py::sequence& start, const py::sequence& goal,
                const std::string& planner, const std::string& global, const py::object& settings,
                const std::optional<std::string>& preset, const std::string& map, double local_size,
                std::uint64_t seed) {
  const World& world = *world_ptr;
  PlanRequest r;
  r.start = pose_of(start, "start", false);
  r.goal = pose_of(goal, "goal", true, &r.goal_has_yaw);
  r.planner = planner;
  r.global = global;
  r.map = map;
  r.local_size = local_size;
  r.seed = seed;
  r.preset = preset;
  r.set = settings_of(settings);
  const ParamOverrides global_set = take_global_plugin_settings(r.global, r.set);
  if (r.map != "local" && r.map != "whole") throw InputError("<python>", "map", "'" + r.map + "': expected local or whole");
  if (!(r.local_size > 0.0)) throw InputError("<python>", "local_size", "must be > 0");
  world.check_position(r.start.x, r.start.y, 0.0, "start");
  world.check_position(r.goal.x, r.goal.y, 0.0, "goal");
  if (world.robot_file.empty()) throw InputError(world.file, "robot", "the world names no robot file");
  const RobotSpec spec = load_robot(world.robot_file);
  LocalPlannerInstance inst = make_local_planner(r.planner, spec, plan_overrides(r, "<python>", "preset"));
  std::unique_ptr<GlobalPathSource> source = make_global_source(r.global, spec, r.seed, global_set);

  PlanOutcome o;
  {
    py::gil_scoped_release unlocked;
    o = run_plan(world, spec, r, inst, source.get());
  }
  py::dict out = to_python(o.summary);
  out["trajectory"] = o.result.status == PlanStatus::kOk ? py::object(trajectory_dict(o)) : py::object(py::none());
  if (o.global_path) {
    const auto& g = o.global_path->poses;
    py::dict d;
    d["x"] = column(g.size(), [&](std::size_t k) { return g[k].x; });
    d["y"] = column(g.size(), [&](std::size_t k) { return g[k].y; });
    d["yaw"] = column(g.size(), [&](std::size_t k) { return g[k].yaw; });
    out["global_path"] = d;
  } else {
    out["global_path"] = py::none();
  }
  return out;
}

// The plugins of a shared object, loaded (plugin.hpp): one dict per plugin it defines.
py::list load_plugin_py(const std::string& path) {
  py::list out;
  for (const PluginInfo& p : load_plugins(path, "path")) {
    py::dict d;
    d["kind"] = p.kind == PluginKind::kPlanner ? "planner" : "global_source";
    d["name"] = p.name;
    d["description"] = p.description;
    d["file"] = p.file;
    d["hash"] = p.hash;
    d["abi_version"] = p.abi_version;
    d["capbench_version"] = p.capbench_version;
    out.append(d);
  }
  return out;
}

}  // namespace

void bind_plan(py::module_& m) {
  m.def("local_planners", &local_planner_names,
        "The local planners' names: cap, teb, putn, uneven, then the loaded planner plugins'");
  m.def("global_sources", &known_global_sources,
        "The global path sources' names: hybrid_astar, pf_rrt, none, then the loaded global-path plugins'");
  m.def("load_plugin", &load_plugin_py, py::arg("path"),
        R"(Loads a plugin's shared object (capbench/experiments/plugin.hpp; built against this capbench's
headers), as `capbench episode --planner-plugin / --global-plugin` does, and registers what it defines
by name: planner plugins for `planner=`, global-path plugins for `global_source=` of plan and
run_episode, their settings as {'<name>.KEY': VALUE}. Loading a file again is a no-op. Returns one
dict per plugin: kind ('planner' or 'global_source'), name, description, file, hash, abi_version,
capbench_version. Raises InputError for a file that is no capbench plugin (ABI, symbols, names).)");
  m.def("plan", &plan, py::arg("world"), py::arg("start"), py::arg("goal"), py::arg("planner") = "cap",
        py::arg("global_source") = "none", py::arg("settings") = py::none(), py::arg("preset") = py::none(),
        py::arg("map") = "local", py::arg("local_size") = 8.0, py::arg("seed") = 1,
        R"(Plans once with a local planner from `start` (x, y, yaw) towards `goal` (x, y[, yaw]), as
`capbench plan` does. settings: {KEY: VALUE} of the planner (`cap.w_capsize`, or `w_capsize` for the
chosen planner). map: 'local' (the robot's local_size [m] square around the start; a goal beyond it is
clamped to its edge) or 'whole'. Returns the CLI's JSON summary as a dict (status, poses, length_m, ...)
plus 'trajectory' (numpy arrays t, x, y, z, yaw, roll, pitch, H, stability_margin; None unless ok) and
'global_path'. The GIL is released while planning.)");
}

}  // namespace capbench::python
