#include "capbench/baselines/teb_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"

namespace capbench {

namespace baseline_util {

std::vector<Pose2> free_goal_candidates(const TerrainMap& map, const Pose2& robot, const Pose2& goal, double margin,
                                        double radius, std::size_t max_count,
                                        const std::function<bool(double x, double y)>& free) {
  std::vector<Pose2> out;
  if (max_count == 0) return out;
  const auto headed = [&](double x, double y) {
    const double dx = x - robot.x, dy = y - robot.y;
    return Pose2{x, y, dx * dx + dy * dy > 1e-12 ? std::atan2(dy, dx) : goal.yaw};
  };
  if (free(goal.x, goal.y)) out.push_back(goal);
  if (out.size() >= max_count || !(radius > 0.0)) return out;
  const GridGeometry& g = map.geometry();
  const double m = std::min({margin, 0.5 * g.size_x() - 1e-6, 0.5 * g.size_y() - 1e-6});
  const double x0 = g.origin_x + m, x1 = g.x_max() - m, y0 = g.origin_y + m, y1 = g.y_max() - m;
  struct Sample {
    double d2;
    int i, j;
  };
  std::vector<Sample> samples;
  const int i_lo = std::max(0, static_cast<int>(std::floor((goal.x - radius - g.origin_x) / g.resolution)));
  const int i_hi = std::min(g.nx - 1, static_cast<int>(std::ceil((goal.x + radius - g.origin_x) / g.resolution)));
  const int j_lo = std::max(0, static_cast<int>(std::floor((goal.y - radius - g.origin_y) / g.resolution)));
  const int j_hi = std::min(g.ny - 1, static_cast<int>(std::ceil((goal.y + radius - g.origin_y) / g.resolution)));
  for (int j = j_lo; j <= j_hi; ++j)
    for (int i = i_lo; i <= i_hi; ++i) {
      const double x = g.x_of(i), y = g.y_of(j);
      if (x < x0 || x > x1 || y < y0 || y > y1) continue;
      const double d2 = (x - goal.x) * (x - goal.x) + (y - goal.y) * (y - goal.y);
      if (d2 <= radius * radius && d2 > 0.0) samples.push_back({d2, i, j});
    }
  // A stable order on (distance, j, i) keeps the choice independent of the sort's
  // implementation, so runs repeat bitwise.
  std::sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) {
    if (a.d2 != b.d2) return a.d2 < b.d2;
    return a.j != b.j ? a.j < b.j : a.i < b.i;
  });
  for (const Sample& s : samples) {
    if (out.size() >= max_count) break;
    const double x = g.x_of(s.i), y = g.y_of(s.j);
    if (free(x, y)) out.push_back(headed(x, y));
  }
  return out;
}

}  // namespace baseline_util

TebConfig TebPlannerConfig::teb_defaults() {
  TebConfig t;
  t.dt_ref = 0.3;
  t.dt_hysteresis = 0.1;
  t.outer_iterations = 4;
  t.inner_iterations = 5;
  t.penalty_epsilon = 0.05;
  t.w_velocity = 2.0;
  t.w_omega = 1.0;
  t.w_acceleration = 1.0;
  t.w_alpha = 1.0;
  t.w_time = 1.0;
  t.w_kinematics_nh = 1000.0;
  t.w_kinematics_forward = 1.0;
  t.w_obstacle = 50.0;
  t.w_obstacle_growth = 2.0;
  // Via points off, as teb_local_planner ships (global_plan_viapoint_sep <= 0); with a
  // spacing set, weight_viapoint's 1.
  t.w_via = 1.0;
  t.via_spacing = 0.0;
  // BandLm, as CAP: the TEB family of Table I shares one solver (results/NOTES.md).
  t.solver = TebSolver::kBandLm;
  t.min_obstacle_dist = 0.5;
  t.v_max = 0.8;
  t.a_max = 0.5;
  return t;
}

TebPlannerConfig TebPlannerConfig::preset(const std::string& name) {
  TebPlannerConfig c;
  if (name == "default") return c;
  if (name == "scout") {
    c.preset_name = name;
    c.teb.v_max = 0.6;
    c.teb.omega_max = 0.2;
    c.teb.a_max = 0.25;
    c.teb.alpha_max = 0.25;
    c.teb.min_obstacle_dist = 0.3 + 0.35;
    c.teb.w_time = 80.0;
    c.teb.w_obstacle = 100.0;
    c.teb.via_spacing = 0.5;
    return c;
  }
  throw InputError("<cli>", "teb.preset", "unknown preset '" + excerpt(name) + "' (known: default, scout)");
}

void TebPlannerConfig::fields(settings::Visitor& v) {
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  v.choice("preset", preset_name, preset_names(),
           settings::described("the settings the others start from: TEB's defaults or the CAP authors' Scout ones"));
  teb.fields(v);
  goal.fields(v);
  v.number("goal_search_m", goal_search_m,
           closed("m", 0, inf, "a clamped goal too close to an obstacle moves to a clear sample this near (0: off)"));
  homotopy.fields(v);
}

void TebPlannerConfig::validate() const {
  teb.validate("teb");
  settings::validate(settings::of(*this), "<config>", "teb.");
}

void TebPlannerConfig::set(const std::string& key, const std::string& value) {
  if (key == "preset") {
    *this = preset(value);
    return;
  }
  const auto [k, v] = teb_setting_alias(key, value, "teb.");
  settings::set_validated(*this, k, v, "teb.");
}

TebPlanner::TebPlanner(const TebPlannerConfig& config, const RobotModel& model)
    : cfg_((config.validate(), config)), model_((model.validate(), model)), homotopy_(config.teb, config.homotopy) {}

PlanResult TebPlanner::plan(const PlanningProblem& pb) {
  if (auto bad = baseline_util::check_problem(pb)) return *bad;
  const LocalGoal lg = choose_local_goal(pb, cfg_.goal, model_);
  local_goal_ = lg.goal;
  if (lg.clamped) {
    const TerrainMap& map = *pb.map;
    const double need = cfg_.teb.min_obstacle_dist + map.geometry().resolution;
    const auto c = baseline_util::free_goal_candidates(
        map, pb.state.pose, lg.goal, cfg_.goal.margin, cfg_.goal_search_m, 1,
        [&](double x, double y) { return map.contains(x, y) && map.clearance(x, y) > need; });
    if (!c.empty()) local_goal_ = c.front();
  }
  // One band, or several in distinct homotopy classes with the cheapest selected.
  const TebSolveInfo info = homotopy_.plan(pb, local_goal_, lg.heading_fixed, lg.way, nullptr);
  return homotopy_.result(pb, info);
}

}  // namespace capbench
