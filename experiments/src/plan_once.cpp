#include "capbench/experiments/plan_once.hpp"

#include <algorithm>
#include <chrono>

#include "capbench/experiments/episode.hpp"
#include "capbench/experiments/episode_job.hpp"
#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/ground_normal_field.hpp"
#include "capbench/planners/se2_to_se3.hpp"
#include "capbench/planners/stability.hpp"
#include "capbench/planners/traversable_orientation.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

std::vector<std::pair<std::string, std::string>> plan_overrides(const PlanRequest& r, const std::string& where,
                                                                const std::string& preset_field) {
  std::vector<std::pair<std::string, std::string>> out;
  if (r.preset) {
    if (r.planner == "cap") {
      out.emplace_back("cap.model", *r.preset);
    } else if (r.planner == "teb") {
      out.emplace_back("teb.preset", *r.preset);
    } else {
      throw InputError(where, preset_field,
                       "'" + *r.preset + "': planner '" + r.planner +
                           "' has no presets (cap: contact | paper; teb: default | scout)");
    }
  }
  const auto names = local_planner_names();
  for (auto [key, value] : r.set) {
    const std::string head = key.substr(0, key.find('.'));
    if (head == "episode" || head == "sim" || head == "mpc" || head == "ground")
      throw InputError(where, key, "configures the closed loop of an episode (`capbench episode`), not a single plan");
    const bool prefixed =
        key.find('.') != std::string::npos && std::find(names.begin(), names.end(), head) != names.end();
    if (!prefixed) key = r.planner + "." + key;
    out.emplace_back(key, value);
  }
  return out;
}

std::vector<PoseScore> score_poses(const TimedTrajectory& tr, const TerrainMap& map, const RobotModel& model) {
  std::vector<PoseScore> out;
  if (tr.poses.empty()) return out;
  const GroundNormalField field(map, CapConfig{}.gnf);
  double t = 0.0;
  for (std::size_t k = 0; k < tr.poses.size(); ++k) {
    if (k > 0) t += tr.dt[k - 1];
    const Pose3 p3 = map_se2_to_se3(tr.poses[k], field, model);
    const TraversableOrientation to(p3.normal, model);
    out.push_back({t, p3.p.z(), p3.roll, p3.pitch, to.H(tr.poses[k].yaw),
                   stability_margin(p3.normal, tr.poses[k].yaw, model)});
  }
  return out;
}

namespace {

nlohmann::ordered_json plan_summary(const PlanRequest& r, const PlanOutcome& o, const LocalPlanner& planner,
                                    const nlohmann::ordered_json& config, double wall_ms) {
  const auto* cap = dynamic_cast<const CapPlanner*>(&planner);
  const TimedTrajectory& tr = o.result.trajectory;
  int trav = 0;
  double min_margin = o.scores.empty() ? 0.0 : o.scores.front().stability_margin;
  for (const auto& d : o.scores) {
    trav += d.H > 0;
    min_margin = std::min(min_margin, d.stability_margin);
  }
  nlohmann::ordered_json j;
  j["status"] = to_string(o.result.status);
  if (o.result.status != PlanStatus::kOk) j["message"] = o.result.message;
  j["planner"] = planner.name();
  if (cap) j["preset"] = config["model"];
  else if (config.contains("preset")) j["preset"] = config["preset"];
  j["global"] = r.global;
  j["poses"] = tr.poses.size();
  j["duration_s"] = tr.duration();
  j["length_m"] = tr.length();
  j["traversable_fraction"] = o.scores.empty() ? 0.0 : static_cast<double>(trav) / static_cast<double>(o.scores.size());
  j["min_stability_margin_rad"] = min_margin;
  j["iterations"] = o.result.iterations;
  if (cap) {
    j["goal_clamped"] = cap->goal_clamped();
    j["local_goal"] = {cap->local_goal().x, cap->local_goal().y};
    j["lm_iterations"] = o.result.iterations;
    j["field_ms"] = cap->field_ms();
    j["solve_ms"] = cap->solve_ms();
  } else {
    j["solve_ms"] = wall_ms;  // wall clock, reported beside the results; nothing planned depends on it
  }
  return j;
}

}  // namespace

PlanOutcome plan_once(const World& world, const RobotSpec& spec, const PlanRequest& r, LocalPlannerInstance& inst,
                      GlobalPathSource* source) {
  PlanOutcome o;
  const Heightfield mapped = world.mapped_heights();
  // The global path is planned on the whole world (a prior map), then given as via points.
  if (source) {
    const TerrainMap whole(mapped);
    GlobalPlanResult g = source->plan(whole, r.start, r.goal.x, r.goal.y);
    if (g.status != PlanStatus::kOk) {
      o.global_error = "global path (" + r.global + "): " + to_string(g.status) + ": " + g.message;
      return o;
    }
    if (const std::string defect = global_path_defect(g.path); !defect.empty()) {
      o.global_error = "global path (" + r.global + "): " + defect;
      return o;
    }
    o.global_path = std::move(g.path);
  }
  const TerrainMap map(r.map == "whole" ? mapped : mapped.crop(r.start.x, r.start.y, r.local_size, r.local_size));
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = r.start;
  pb.goal_x = r.goal.x;
  pb.goal_y = r.goal.y;
  if (r.goal_has_yaw) pb.goal_yaw = r.goal.yaw;
  if (o.global_path) pb.global_path = &*o.global_path;
  const auto t0 = std::chrono::steady_clock::now();
  o.result = inst.planner->plan(pb);
  const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (o.result.status == PlanStatus::kOk && !finite_trajectory(o.result.trajectory)) {
    o.result.status = PlanStatus::kNumericalFailure;
    o.result.message = "the planner returned status ok with a non-finite pose or step";
  }
  if (const auto* cap = dynamic_cast<const CapPlanner*>(inst.planner.get())) {
    for (const auto& d : cap->diagnostics()) o.scores.push_back({d.t, d.z, d.roll, d.pitch, d.H, d.stability_margin});
  } else if (o.result.status == PlanStatus::kOk) {
    o.scores = score_poses(o.result.trajectory, map, RobotModel::preset("contact", spec));
  }
  o.summary = plan_summary(r, o, *inst.planner, inst.config, wall_ms);
  return o;
}

}  // namespace capbench
