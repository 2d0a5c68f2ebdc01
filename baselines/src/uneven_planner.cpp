#include "capbench/baselines/uneven_planner.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/planners/last_evaluation.hpp"
#include "capbench/planners/teb_terms.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {

namespace {

// The two terrain hinges of one pose on the continuous PCA map.
struct TerrainHinge {
  const TerrainMap* map;
  TerrainPcaConfig pca;
  double sw, cos_min, cos_margin, sigma_max, sigma_margin;
  bool operator()(const double* p, double* r) const {
    const TerrainSe3 t = terrain_pca(*map, {p[0], p[1], p[2]}, pca);
    if (!t.ok) {
      r[0] = r[1] = 0.0;  // off the local map: nothing known there
      return true;
    }
    r[0] = sw * std::max(0.0, cos_min + cos_margin - t.cos_xi());
    r[1] = sw * std::max(0.0, t.sigma - (sigma_max - sigma_margin));
    return true;
  }
};

// Pose (x, y, yaw) -> the original's attitude quantities under its PCA footprint, as
// five numbers for Ceres: inv_cos_varphi_x, sin_phi_x, inv_cos_varphi_y, sin_phi_y,
// inv_cos_xi. Off the map, flat ground (nothing known there).
struct AttitudeFunctor {
  const TerrainMap* map;
  TerrainPcaConfig pca;
  bool operator()(const double* p, double* out) const {
    const TerrainSe3 t = terrain_pca(*map, {p[0], p[1], p[2]}, pca);
    const TerrainAttitude a = t.ok ? t.attitude(p[2]) : TerrainAttitude{};
    out[0] = a.inv_cos_varphi_x;
    out[1] = a.sin_phi_x;
    out[2] = a.inv_cos_varphi_y;
    out[3] = a.sin_phi_y;
    out[4] = a.inv_cos_xi;
    return true;
  }
};

// The PCA is not templated: its derivatives by central differences, wrapped so that
// the kinematic part around it is differentiated automatically.
ceres::CostFunction* attitude_cost(const TerrainMap& map, const TerrainPcaConfig& pca) {
  return new ceres::NumericDiffCostFunction<AttitudeFunctor, ceres::CENTRAL, 5, 3>(new AttitudeFunctor{&map, pca});
}

// |a_lon / cos(varphi_x) + g sin(phi_x)| <= a_lon_max at the middle pose of a -> b -> c.
struct LongitudinalTerm {
  LongitudinalTerm(const TerrainMap& map, const TerrainPcaConfig& pca, const uneven_terms::DynamicBounds& b)
      : attitude(attitude_cost(map, pca)), bounds(b) {}
  ceres::CostFunctionToFunctor<5, 3> attitude;
  uneven_terms::DynamicBounds bounds;
  template <typename T>
  bool operator()(const T* pa, const T* pb, const T* pc, const T* dt1, const T* dt2, T* r) const {
    namespace tt = teb_terms;
    T v1, w1, v2, w2, att[5];
    tt::segment_velocity(pa, pb, dt1, &v1, &w1);
    tt::segment_velocity(pb, pc, dt2, &v2, &w2);
    attitude(pb, att);
    const T a_lon = T(2) * (v2 - v1) / (dt1[0] + dt2[0]);
    const T ax = a_lon * att[0] + T(bounds.gravity) * att[1];
    r[0] = bounds.gravity_acc ? T(bounds.sw) * tt::hinge_abs(ax, bounds.a_lon_max, bounds.eps) : T(0);
    return true;
  }
};

// The lateral bound |v omega / cos(varphi_y) + g sin(phi_y)| <= a_lat_max and the
// curvature bound |omega / cos(xi)| / sqrt((v / cos(varphi_x))^2 + delta) <= kappa_max
// of the segment a -> b, with the terrain at its midpoint pose.
struct SegmentTerm {
  SegmentTerm(const TerrainMap& map, const TerrainPcaConfig& pca, const uneven_terms::DynamicBounds& b)
      : attitude(attitude_cost(map, pca)), bounds(b) {}
  ceres::CostFunctionToFunctor<5, 3> attitude;
  uneven_terms::DynamicBounds bounds;
  template <typename T>
  bool operator()(const T* pa, const T* pb, const T* dt, T* r) const {
    namespace tt = teb_terms;
    using std::sqrt;
    T v, w, att[5];
    tt::segment_velocity(pa, pb, dt, &v, &w);
    const T mid[3] = {T(0.5) * (pa[0] + pb[0]), T(0.5) * (pa[1] + pb[1]), pa[2] + T(0.5) * tt::wrap(pb[2] - pa[2])};
    attitude(mid, att);
    const T ay = v * w * att[2] + T(bounds.gravity) * att[3];
    r[0] = bounds.gravity_acc ? T(bounds.sw) * tt::hinge_abs(ay, bounds.a_lat_max, bounds.eps) : T(0);
    const T wz = w * att[4], vx = v * att[0];
    const T kappa = wz / sqrt(vx * vx + T(bounds.curvature_delta));
    r[1] = bounds.curvature ? T(bounds.sw) * tt::hinge_abs(kappa, bounds.curvature_max, bounds.eps) : T(0);
    return true;
  }
};

class UnevenHook final : public TebTermHook {
 public:
  UnevenHook(const TerrainMap& map, const UnevenConfig& c) : map_(map), cfg_(c) {}

  void prepare(const Band& band) override {
    const std::size_t n = band.size();
    fv_.assign(n, 1.0);
    fw_.assign(n, 1.0);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& p = band.poses[k];
      const TerrainSe3 t = terrain_pca(map_, {p[0], p[1], p[2]}, cfg_.pca);
      if (!t.ok) continue;
      // Floor at 0.2: beyond 78 deg the hinges above already forbid the pose.
      fv_[k] = std::max(0.2, std::cos(t.pitch(p[2])));
      fw_[k] = std::max(0.2, t.cos_xi());
    }
  }

  void add_terms(TermSink& sink, Band& band, std::size_t first, std::size_t last) override {
    namespace tt = teb_terms;
    const TebConfig& c = cfg_.teb;
    const double eps = c.penalty_epsilon;
    const std::size_t n = band.size();
    const double sw = std::sqrt(cfg_.w_terrain);
    for (std::size_t k = first; k <= last && k < n; ++k) {
      sink.add(
          new LastEvaluation(new ceres::NumericDiffCostFunction<TerrainHinge, ceres::CENTRAL, 2, 3>(new TerrainHinge{
              &map_, cfg_.pca, sw, cfg_.cos_xi_min, cfg_.cos_xi_margin, cfg_.sigma_max, cfg_.sigma_margin})),
          {band.poses[k].data()});
    }
    // The core already bounds v, omega, a at the flat-ground limits; where the ground
    // tilts, add the same terms at the corrected (tighter) limits.
    constexpr double kFlat = 1.0 - 1e-6;
    const double sv = std::sqrt(c.w_velocity), so = std::sqrt(c.w_omega);
    const double sa = std::sqrt(c.w_acceleration), sal = std::sqrt(c.w_alpha);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const double fv = std::min(fv_[k], fv_[k + 1]), fw = std::min(fw_[k], fw_[k + 1]);
      if (fv > kFlat && fw > kFlat) continue;
      sink.add(new ceres::AutoDiffCostFunction<tt::VelocityTerm, 2, 3, 3, 1>(
                   new tt::VelocityTerm{sv, so, c.v_max * fv, c.v_max_backwards * fv, c.omega_max * fw, eps}),
               {band.poses[k].data(), band.poses[k + 1].data(), &band.dt[k]});
    }
    for (std::size_t k = 0; k + 2 < n; ++k) {
      const double fv = std::min({fv_[k], fv_[k + 1], fv_[k + 2]});
      const double fw = std::min({fw_[k], fw_[k + 1], fw_[k + 2]});
      if (fv > kFlat && fw > kFlat) continue;
      sink.add(
          new ceres::AutoDiffCostFunction<tt::AccelerationTerm, 2, 3, 3, 3, 1, 1>(
              new tt::AccelerationTerm{sa, sal, c.a_max * fv, c.alpha_max * fw, eps}),
          {band.poses[k].data(), band.poses[k + 1].data(), band.poses[k + 2].data(), &band.dt[k], &band.dt[k + 1]});
    }
    if (!cfg_.gravity_acc_bounds && !cfg_.curvature_bound) return;
    uneven_terms::DynamicBounds b;
    b.sw = std::sqrt(cfg_.w_dynamics);
    b.gravity = cfg_.gravity;
    b.a_lon_max = cfg_.a_lon_max;
    b.a_lat_max = cfg_.a_lat_max;
    b.curvature_max = cfg_.curvature_max;
    b.curvature_delta = cfg_.curvature_delta;
    b.eps = eps;
    b.gravity_acc = cfg_.gravity_acc_bounds;
    b.curvature = cfg_.curvature_bound;
    for (std::size_t k = 0; k + 1 < n; ++k)
      sink.add(new LastEvaluation(uneven_terms::segment_cost(map_, cfg_.pca, b)),
               {band.poses[k].data(), band.poses[k + 1].data(), &band.dt[k]});
    if (!cfg_.gravity_acc_bounds) return;
    for (std::size_t k = 0; k + 2 < n; ++k)
      sink.add(
          new LastEvaluation(uneven_terms::longitudinal_cost(map_, cfg_.pca, b)),
          {band.poses[k].data(), band.poses[k + 1].data(), band.poses[k + 2].data(), &band.dt[k], &band.dt[k + 1]});
  }

 private:
  const TerrainMap& map_;
  const UnevenConfig& cfg_;
  std::vector<double> fv_, fw_;
};

}  // namespace

namespace uneven_terms {

ceres::CostFunction* longitudinal_cost(const TerrainMap& map, const TerrainPcaConfig& pca, const DynamicBounds& b) {
  return new ceres::AutoDiffCostFunction<LongitudinalTerm, 1, 3, 3, 3, 1, 1>(new LongitudinalTerm(map, pca, b));
}

ceres::CostFunction* segment_cost(const TerrainMap& map, const TerrainPcaConfig& pca, const DynamicBounds& b) {
  return new ceres::AutoDiffCostFunction<SegmentTerm, 2, 3, 3, 1>(new SegmentTerm(map, pca, b));
}

}  // namespace uneven_terms

void UnevenConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  const auto below_one = [](std::string doc) {
    settings::Spec s = closed("", 0, 1, std::move(doc));
    s.hi_open = true;
    return s;
  };
  teb.fields(v);
  pca.fields(v);
  v.number("cos_xi_min", cos_xi_min, below_one("tilt bound: cos(xi) >= cos_xi_min under the footprint"));
  v.number("sigma_max", sigma_max,
           above("", 0, inf, "roughness bound: PCA sigma <= sigma_max (sigma_form ratio: no unit; rms: m)"));
  v.number("cos_xi_margin", cos_xi_margin, below_one("tilt hinge margin: penalised from cos_xi_min + margin down"));
  v.number("sigma_margin", sigma_margin,
           closed("", 0, inf, "roughness hinge margin: penalised from sigma_max - margin up (< sigma_max, its unit)"));
  v.number("w_terrain", w_terrain, closed("", 0, inf, "weight of the two terrain hinges"));
  v.flag("gravity_acc_bounds", gravity_acc_bounds,
         settings::described("bound the gravity-augmented accelerations |a_lon/cos + g sin(pitch)| <= a_lon_max and "
                             "|a_lat/cos + g sin(roll)| <= a_lat_max (the original's)"));
  v.number("a_lon_max", a_lon_max, above("m/s^2", 0, inf, "bound on |a_lon / cos(varphi_x) + g sin(phi_x)|"));
  v.number("a_lat_max", a_lat_max, above("m/s^2", 0, inf, "bound on |a_lat / cos(varphi_y) + g sin(phi_y)|"));
  v.number("gravity", gravity, closed("m/s^2", 0, 100, "g in the two acceleration bounds"));
  v.flag("curvature_bound", curvature_bound,
         settings::described("bound |omega/cos(xi)| / sqrt((v/cos(varphi_x))^2 + curvature_delta) <= curvature_max "
                             "(the original's)"));
  v.number("curvature_max", curvature_max, above("1/m", 0, inf, "curvature bound"));
  v.number("curvature_delta", curvature_delta,
           above("m^2/s^2", 0, inf, "added to the squared speed in the curvature bound: finite at rest"));
  v.number("w_dynamics", w_dynamics, closed("", 0, inf, "weight of the acceleration and curvature hinges"));
  v.number("goal_margin", goal_margin, closed("m", 0, inf, "a goal outside the local map is clamped this far inside"));
  v.number("subgoal_reach_m", subgoal_reach_m,
           above("m", 0, inf, "replan for the next sub-goal this close to a clamped end"));
  v.number("goal_search_m", goal_search_m,
           closed("m", 0, inf, "target only: a clamped goal the front end rejects moves to a free sample this near"));
  v.flag("prior_map", prior_map,
         settings::described("target only: plan once on the prior global map (the original's); false: replan on "
                             "the local map"));
  v.group("front", [this](settings::Visitor& g) { front.fields(g); });
}

void UnevenConfig::set(const std::string& key, const std::string& value) {
  if (key == "front.preset") {
    UnevenConfig copy = *this;
    copy.front = HybridAStarConfig::preset(value, "uneven.front");
    try {
      copy.validate();
    } catch (const InputError& e) {
      throw InputError("<cli>", e.field(), e.rule());
    }
    *this = copy;
    return;
  }
  const auto [k, v] = teb_setting_alias(key, value, "uneven.");
  settings::set_validated(*this, k, v, "uneven.");
}

void UnevenConfig::validate() const {
  teb.validate("uneven");
  settings::validate(settings::of(*this), "<config>", "uneven.");
  if (!(sigma_margin < sigma_max)) {
    std::ostringstream s;
    s << "= " << sigma_margin << ": must be < sigma_max (" << sigma_max << ")";
    throw InputError("<config>", "uneven.sigma_margin", s.str());
  }
  front.validate("uneven.front");
}

UnevenPlanner::UnevenPlanner(const RobotSpec& robot, const UnevenConfig& config)
    : robot_(robot),
      cfg_((config.validate(), config)),
      core_(config.teb),
      astar_(std::make_unique<HybridAStar>(robot, config.front)) {}

UnevenPlanner::~UnevenPlanner() = default;

void UnevenPlanner::reset() {
  core_.reset();
  stored_ = {};
  front_ = {};
  subgoal_ = false;
  plans_made_ = kept_plans_ = 0;
}

TimedTrajectory UnevenPlanner::retimed(double t) const {
  TimedTrajectory out;
  const double elapsed = std::max(0.0, t - t_plan_);
  out.poses.push_back(stored_.at_time(elapsed));
  double tau = 0.0, prev = elapsed;
  for (std::size_t k = 0; k + 1 < stored_.poses.size(); ++k) {
    tau += stored_.dt[k];
    if (tau <= elapsed + 1e-6) continue;
    out.poses.push_back(stored_.poses[k + 1]);
    out.dt.push_back(tau - prev);
    prev = tau;
  }
  if (out.poses.size() == 1) {  // ran out: rest at the end
    out.poses.push_back(out.poses.front());
    out.dt.push_back(0.1);
  }
  return out;
}

PlanResult UnevenPlanner::plan(const PlanningProblem& pb) {
  if (auto bad = baseline_util::check_problem(pb)) return *bad;
  const bool goal_moved = std::hypot(pb.goal_x - goal_x_, pb.goal_y - goal_y_) > cfg_.teb.goal_jump;
  bool need = stored_.empty() || goal_moved;
  if (!need && subgoal_) {
    const Pose2& end = stored_.poses.back();
    const double d = std::hypot(end.x - pb.state.pose.x, end.y - pb.state.pose.y);
    need = d < cfg_.subgoal_reach_m || pb.state.t - t_plan_ >= stored_.duration();
  }
  if (!need) {
    PlanResult res;
    res.status = PlanStatus::kOk;
    res.trajectory = retimed(pb.state.t);
    return res;
  }
  // The next sub-goal's plan may fail where the current one still leads on (the front
  // end's footprint test is stricter than the band's clearance, so a robot passing a
  // tree can be an infeasible start for a moment): keep driving the stored plan and
  // try again at the next call, as long as it lasts and the goal is the same.
  const TimedTrajectory kept = stored_;
  const GlobalPath kept_front = front_;
  const double kept_t = t_plan_;
  const bool kept_subgoal = subgoal_;
  PlanResult res = plan_new(pb);
  if (res.status != PlanStatus::kOk && !goal_moved && !kept.empty() && pb.state.t - kept_t < kept.duration()) {
    stored_ = kept;
    front_ = kept_front;
    t_plan_ = kept_t;
    subgoal_ = kept_subgoal;
    ++kept_plans_;
    res.status = PlanStatus::kOk;
    res.message.clear();
    res.trajectory = retimed(pb.state.t);
  }
  return res;
}

PlanResult UnevenPlanner::plan_new(const PlanningProblem& pb) {
  PlanResult res;
  stored_ = {};
  front_ = {};
  core_.reset();
  const Pose2& robot = pb.state.pose;
  const bool has_path = pb.global_path && pb.global_path->poses.size() >= 2;
  // Target only with the prior map: the whole plan on it, once (the goal lies inside it,
  // so nothing is clamped and the plan is no sub-goal's).
  const TerrainMap& map = cfg_.prior_map && pb.prior_map && !has_path ? *pb.prior_map : *pb.map;
  const auto lg = baseline_util::clamp_goal_to_map(map, robot, pb.goal_x, pb.goal_y, pb.goal_yaw, cfg_.goal_margin,
                                                   RobotModel::from_robot(robot_));
  Pose2 goal = lg.goal;
  std::vector<Pose2> pts{robot};
  if (has_path) {
    // The global path's part inside the map (goal_margin from its edge), from the
    // sample nearest the robot on.
    const auto& gp = pb.global_path->poses;
    const GridGeometry& g = map.geometry();
    const double m = std::min({cfg_.goal_margin, 0.5 * g.size_x() - 1e-6, 0.5 * g.size_y() - 1e-6});
    const auto inside = [&](const Pose2& p) {
      return p.x >= g.origin_x + m && p.x <= g.x_max() - m && p.y >= g.origin_y + m && p.y <= g.y_max() - m;
    };
    std::size_t i0 = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < gp.size(); ++i) {
      const double d = std::hypot(gp[i].x - robot.x, gp[i].y - robot.y);
      if (d < best) best = d, i0 = i;
    }
    std::size_t i1 = i0;
    while (i1 + 1 < gp.size() && inside(gp[i1 + 1])) ++i1;
    for (std::size_t i = i0 + 1; i <= i1; ++i) pts.push_back(gp[i]);
    subgoal_ = i1 + 1 < gp.size();
    if (pts.size() < 2) pts.push_back(goal);
    goal = {pts.back().x, pts.back().y, subgoal_ ? pts.back().yaw : pb.goal_yaw.value_or(pts.back().yaw)};
  } else {
    // A clamped goal is only a point on the way: where it is blocked (Hybrid A*'s goal
    // test, or this planner's own tilt and roughness bounds), a free point near it
    // serves. A few candidates, since the front end's steep-cell layer is its own.
    std::vector<Pose2> goals{goal};
    if (lg.clamped) {
      // Hybrid A*'s blocked layer grows each tree by its slope window (the plane fit
      // straddles the trunk), hence that window on top of its half-width test.
      const double need = 0.5 * robot_.body_width + cfg_.front.slope_window_m + cfg_.front.collision_margin_m +
                          2.0 * map.geometry().resolution;
      const auto free = [&](double x, double y) {
        if (!map.contains(x, y) || !(map.clearance(x, y) > need)) return false;
        const TerrainSe3 t = terrain_pca(map, {x, y, std::atan2(y - robot.y, x - robot.x)}, cfg_.pca);
        return t.ok && t.cos_xi() >= cfg_.cos_xi_min && t.sigma <= cfg_.sigma_max;
      };
      auto c = baseline_util::free_goal_candidates(map, robot, goal, cfg_.goal_margin, cfg_.goal_search_m, 4, free);
      if (!c.empty()) goals = std::move(c);
    }
    GlobalPlanResult fr;
    for (const Pose2& candidate : goals) {
      fr = astar_->plan(map, robot, candidate.x, candidate.y);
      if (fr.status != PlanStatus::kInfeasibleStart) break;
    }
    if (fr.status != PlanStatus::kOk) {
      res.status = fr.status;
      res.message = "front end (Hybrid A*): " + fr.message;
      return res;
    }
    for (std::size_t i = 1; i < fr.path.poses.size(); ++i) pts.push_back(fr.path.poses[i]);
    subgoal_ = lg.clamped;
    goal.x = pts.back().x;
    goal.y = pts.back().y;
  }
  front_ = resample_path(pts, 0.1);
  const bool yaw_fixed = pb.goal_yaw.has_value() && !subgoal_;

  // The band starts on the front-end path, poses v_max * dt_ref apart, timed by a
  // trapezoidal profile inside the limits (as the core's LineToGoal).
  const TebConfig& c = cfg_.teb;
  const GlobalPath coarse = resample_path(pts, c.v_max * c.dt_ref);
  Band band;
  for (const auto& p : coarse.poses) band.poses.push_back({p.x, p.y, p.yaw});
  if (band.poses.size() < 2) band.poses.push_back({goal.x, goal.y, goal.yaw});
  band.poses.front() = {robot.x, robot.y, robot.yaw};
  if (yaw_fixed) band.poses.back()[2] = goal.yaw;
  const double total = coarse.length();
  const double vc = c.v_max - c.penalty_epsilon, ac = c.a_max - c.penalty_epsilon;
  const double v0 = std::clamp(pb.state.v, 0.0, vc);
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < band.poses.size(); ++k) {
    const double ds = std::hypot(band.poses[k + 1][0] - band.poses[k][0], band.poses[k + 1][1] - band.poses[k][1]);
    const double sm = s + 0.5 * ds;
    const double v =
        std::min({vc, std::sqrt(v0 * v0 + 2.0 * ac * sm), std::sqrt(2.0 * ac * std::max(0.0, total - sm))});
    band.dt.push_back(std::max(0.05, ds / std::max(v, 1e-3)));
    s += ds;
  }
  core_.band() = band;

  PlanningProblem local = pb;
  local.map = &map;
  local.global_path = &front_;
  UnevenHook hook(map, cfg_);
  const TebSolveInfo info = core_.optimise(local, yaw_fixed, &hook);
  res.iterations = info.lm_iterations;
  if (info.numerical_failure) {
    res.status = PlanStatus::kNumericalFailure;
    res.message = "the optimisation produced a non-finite band";
    return res;
  }
  stored_ = core_.band().to_trajectory();
  t_plan_ = pb.state.t;
  goal_x_ = pb.goal_x;
  goal_y_ = pb.goal_y;
  ++plans_made_;
  res.status = PlanStatus::kOk;
  res.trajectory = retimed(pb.state.t);
  return res;
}

}  // namespace capbench
