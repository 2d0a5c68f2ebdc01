#include "capbench/experiments/planner_factory.hpp"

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

}  // namespace

std::vector<std::string> local_planner_names() { return {"cap"}; }

LocalPlannerInstance make_local_planner(const std::string& name, const RobotSpec& robot,
                                        const std::vector<std::pair<std::string, std::string>>& overrides) {
  for (const auto& [key, value] : overrides) {
    if (key.rfind(name + ".", 0) != 0)
      throw InputError("<cli>", key,
                       "not a setting of planner '" + name + "' (use " + name + ".KEY, episode.KEY, sim.KEY or mpc.KEY)");
  }
  if (name == "cap") return make_cap(robot, overrides);
  std::string known;
  for (const auto& n : local_planner_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("<cli>", "--planner", "unknown planner '" + name + "' (known: " + known + ")");
}

}  // namespace capbench
