#include "capbench/experiments/planner_factory.hpp"

#include "capbench/baselines/putn_planner.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/baselines/uneven_planner.hpp"
#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/robot_model.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {

namespace {

// Field names as CapConfig::set() spells its keys, so that summary.json can be fed
// back through --set.
nlohmann::ordered_json cap_config_json(const CapConfig& c, const RobotModel& m, const std::string& preset) {
  const TebConfig& t = c.teb;
  nlohmann::ordered_json j;
  j["model"] = {{"preset", preset}, {"w", m.w}, {"l", m.l}, {"h", m.h}};
  j["dt_ref"] = t.dt_ref;
  j["dt_hysteresis"] = t.dt_hysteresis;
  j["min_poses"] = t.min_poses;
  j["max_poses"] = t.max_poses;
  j["outer_iterations"] = t.outer_iterations;
  j["inner_iterations"] = t.inner_iterations;
  j["v_max"] = t.v_max;
  j["v_max_backwards"] = t.v_max_backwards;
  j["omega_max"] = t.omega_max;
  j["a_max"] = t.a_max;
  j["alpha_max"] = t.alpha_max;
  j["penalty_epsilon"] = t.penalty_epsilon;
  j["min_obstacle_dist"] = t.min_obstacle_dist;
  j["via_spacing"] = t.via_spacing;
  j["w_time"] = t.w_time;
  j["w_kinematics_nh"] = t.w_kinematics_nh;
  j["w_kinematics_forward"] = t.w_kinematics_forward;
  j["w_velocity"] = t.w_velocity;
  j["w_omega"] = t.w_omega;
  j["w_acceleration"] = t.w_acceleration;
  j["w_alpha"] = t.w_alpha;
  j["w_obstacle"] = t.w_obstacle;
  j["w_obstacle_growth"] = t.w_obstacle_growth;
  j["w_via"] = t.w_via;
  j["goal_jump"] = t.goal_jump;
  j["variogram_range_cells"] = c.gnf.variogram_range_cells;
  j["fit_radius"] = c.gnf.fit_radius;
  j["w_capsize"] = c.w_capsize;
  j["none_penalty"] = c.none_penalty;
  j["tip_margin"] = c.tip_margin;
  j["w_tilt_excess"] = c.w_tilt_excess;
  j["goal_margin"] = c.goal_margin;
  return j;
}

LocalPlannerInstance make_cap(const RobotSpec& robot, const std::vector<std::pair<std::string, std::string>>& overrides) {
  CapConfig cfg;
  std::string preset = "contact";
  for (const auto& [key, value] : overrides) {
    const std::string k = key.substr(4);  // after "cap."
    if (k == "model") {
      try {
        RobotModel::preset(value, robot);  // validates the name
      } catch (const InputError& e) {
        throw InputError("<cli>", key, e.rule());
      }
      preset = value;
    } else {
      cfg.set(k, value);
    }
  }
  cfg.validate();
  const RobotModel model = RobotModel::preset(preset, robot);
  model.validate();
  LocalPlannerInstance out;
  out.planner = std::make_unique<CapPlanner>(model, cfg);
  out.config = cap_config_json(cfg, model, preset);
  return out;
}

// The baselines' resolved configs, under the keys their set() reads (without the
// planner prefix), nested configs as "tree.<key>" / "front.<key>".
void put_values(nlohmann::ordered_json& j, const std::vector<baseline_util::FieldValue>& values) {
  for (const auto& v : values) {
    if (v.integer) {
      j[v.key] = static_cast<long long>(v.value);
    } else {
      j[v.key] = v.value;
    }
  }
}

// Overrides without the "<name>." prefix, with `first` (a preset) applied before the rest.
template <typename F>
void apply_overrides(const std::vector<std::pair<std::string, std::string>>& overrides, std::size_t prefix,
                     const std::string& first, F&& set) {
  for (const auto& [key, value] : overrides)
    if (key.substr(prefix) == first) set(key.substr(prefix), value);
  for (const auto& [key, value] : overrides)
    if (key.substr(prefix) != first) set(key.substr(prefix), value);
}

LocalPlannerInstance make_teb(const std::vector<std::pair<std::string, std::string>>& overrides) {
  TebPlannerConfig cfg;
  std::string preset = "default";
  apply_overrides(overrides, 4, "preset", [&](const std::string& k, const std::string& v) {
    if (k == "preset") {
      cfg = TebPlannerConfig::preset(v);
      preset = v;
    } else {
      cfg.set(k, v);
    }
  });
  cfg.validate();
  LocalPlannerInstance out;
  out.planner = std::make_unique<TebPlanner>(cfg);
  out.config["preset"] = preset;
  put_values(out.config, cfg.values());
  return out;
}

LocalPlannerInstance make_putn(const RobotSpec& robot, const std::vector<std::pair<std::string, std::string>>& overrides) {
  PutnConfig cfg;
  apply_overrides(overrides, 5, "", [&](const std::string& k, const std::string& v) { cfg.set(k, v); });
  cfg.validate();
  LocalPlannerInstance out;
  out.planner = std::make_unique<PutnPlanner>(robot, cfg);
  put_values(out.config, cfg.values());
  const PfRrtConfig& t = cfg.tree;
  out.config["tree.steer_m"] = t.steer_m;
  out.config["tree.goal_bias"] = t.goal_bias;
  out.config["tree.iterations"] = t.iterations;
  out.config["tree.rewire_factor"] = t.rewire_factor;
  out.config["tree.goal_tolerance_m"] = t.goal_tolerance_m;
  out.config["tree.clearance_margin_m"] = t.clearance_margin_m;
  return out;
}

LocalPlannerInstance make_uneven(const RobotSpec& robot,
                                 const std::vector<std::pair<std::string, std::string>>& overrides) {
  UnevenConfig cfg;
  apply_overrides(overrides, 7, "", [&](const std::string& k, const std::string& v) { cfg.set(k, v); });
  cfg.validate();
  LocalPlannerInstance out;
  out.planner = std::make_unique<UnevenPlanner>(robot, cfg);
  put_values(out.config, cfg.values());
  const HybridAStarConfig& f = cfg.front;
  out.config["front.heading_bins"] = f.heading_bins;
  out.config["front.xy_resolution_m"] = f.xy_resolution_m;
  out.config["front.step_m"] = f.step_m;
  out.config["front.min_turn_radius_m"] = f.min_turn_radius_m;
  out.config["front.max_slope_deg"] = f.max_slope_deg;
  out.config["front.w_slope"] = f.w_slope;
  out.config["front.w_roughness"] = f.w_roughness;
  out.config["front.max_expansions"] = f.max_expansions;
  return out;
}

}  // namespace

std::vector<std::string> local_planner_names() { return {"cap", "teb", "putn", "uneven"}; }

LocalPlannerInstance make_local_planner(const std::string& name, const RobotSpec& robot,
                                        const std::vector<std::pair<std::string, std::string>>& overrides) {
  for (const auto& [key, value] : overrides) {
    if (key.rfind(name + ".", 0) != 0)
      throw InputError("<cli>", key,
                       "not a setting of planner '" + name + "' (use " + name + ".KEY, episode.KEY, sim.KEY or mpc.KEY)");
  }
  if (name == "cap") return make_cap(robot, overrides);
  if (name == "teb") return make_teb(overrides);
  if (name == "putn") return make_putn(robot, overrides);
  if (name == "uneven") return make_uneven(robot, overrides);
  std::string known;
  for (const auto& n : local_planner_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("<cli>", "--planner", "unknown planner '" + name + "' (known: " + known + ")");
}

}  // namespace capbench
