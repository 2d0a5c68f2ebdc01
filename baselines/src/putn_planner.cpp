#include "capbench/baselines/putn_planner.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/baselines/traversability.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/rng.hpp"

namespace capbench {

std::pair<double, double> putn_imu_terrain_factors(const RobotState& s) {
  return {std::cos(s.pitch * std::cos(s.pose.yaw) - s.roll * std::sin(s.pose.yaw)),
          std::cos(s.pitch * std::sin(s.pose.yaw) + s.roll * std::cos(s.pose.yaw))};
}

namespace {

// Slope [rad] of the ground along heading yaw at (x, y); 0 off the map.
double slope_along(const TerrainMap& map, double x, double y, double yaw) {
  if (!map.contains(x, y)) return 0.0;
  const Eigen::Vector2d g = map.gradient(x, y);
  return std::atan(g.x() * std::cos(yaw) + g.y() * std::sin(yaw));
}

// The NMPC's residuals over the stacked inputs u = (v_0, omega_0, ..., v_{N-1},
// omega_{N-1}), by single shooting through the terrain-projected unicycle.
// The factors (c_x, c_y) on the unicycle's velocity (PutnNmpcConfig::terrain) at a
// predicted pose; `imu` holds PUTN's constant factors for kImu.
struct TerrainFactors {
  PutnNmpcConfig::Terrain terrain = PutnNmpcConfig::Terrain::kMap;
  double imu_cx = 1.0, imu_cy = 1.0;
  std::pair<double, double> at(const TerrainMap& map, double x, double y, double yaw) const {
    if (terrain == PutnNmpcConfig::Terrain::kImu) return {imu_cx, imu_cy};
    const double c = std::cos(slope_along(map, x, y, yaw));
    return {c, c};
  }
};

TerrainFactors terrain_factors(const PutnNmpcConfig& c, const RobotState& s) {
  TerrainFactors f;
  f.terrain = c.terrain;
  std::tie(f.imu_cx, f.imu_cy) = putn_imu_terrain_factors(s);
  return f;
}

struct NmpcCost {
  const TerrainMap* map;
  PutnNmpcConfig c;
  Pose2 start;
  std::vector<Pose2> ref;  // r_1..r_N
  TerrainFactors tf;
  int num_residuals() const { return 3 * c.horizon + 2 * c.horizon + 2 * (c.horizon - 1); }

  bool operator()(double const* const* params, double* r) const {
    const double* u = params[0];
    const int n = c.horizon;
    const double T = c.dt;
    const double sqx = std::sqrt(c.q_x), sqy = std::sqrt(c.q_y), sqw = std::sqrt(c.q_yaw);
    double x = start.x, y = start.y, yaw = start.yaw;
    int j = 0;
    for (int k = 0; k < n; ++k) {
      const double v = u[2 * k], w = u[2 * k + 1];
      const auto [cx, cy] = tf.at(*map, x, y, yaw);
      x += T * v * cx * std::cos(yaw);
      y += T * v * cy * std::sin(yaw);
      yaw += T * w;
      r[j++] = sqx * (x - ref[static_cast<std::size_t>(k)].x);
      r[j++] = sqy * (y - ref[static_cast<std::size_t>(k)].y);
      r[j++] = sqw * wrap_angle(yaw - ref[static_cast<std::size_t>(k)].yaw);
    }
    const double srv = std::sqrt(c.r_v), srw = std::sqrt(c.r_omega);
    for (int k = 0; k < n; ++k) {
      r[j++] = srv * u[2 * k];
      r[j++] = srw * u[2 * k + 1];
    }
    const double sr = std::sqrt(c.rate_weight);
    for (int k = 1; k < n; ++k) {
      const double dv = std::abs(u[2 * k] - u[2 * k - 2]) / T, dw = std::abs(u[2 * k + 1] - u[2 * k - 1]) / T;
      r[j++] = sr * std::max(0.0, dv - c.a_max);
      r[j++] = sr * std::max(0.0, dw - c.alpha_max);
    }
    return true;
  }
};

std::vector<Pose2> simulate(const TerrainMap& map, const PutnNmpcConfig& c, const TerrainFactors& tf,
                            const Pose2& start, const std::vector<double>& u) {
  std::vector<Pose2> out{start};
  double x = start.x, y = start.y, yaw = start.yaw;
  for (int k = 0; k < c.horizon; ++k) {
    const double v = u[static_cast<std::size_t>(2 * k)], w = u[static_cast<std::size_t>(2 * k + 1)];
    const auto [cx, cy] = tf.at(map, x, y, yaw);
    x += c.dt * v * cx * std::cos(yaw);
    y += c.dt * v * cy * std::sin(yaw);
    yaw += c.dt * w;
    out.push_back({x, y, wrap_angle(yaw)});
  }
  return out;
}

}  // namespace

void PutnNmpcConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  v.integer("nmpc_horizon", horizon, closed("", 2, inf, "NMPC horizon N (input steps)"));
  v.number("nmpc_dt", dt, above("s", 0, inf, "NMPC step T"));
  v.number("q_x", q_x, closed("1/m^2", 0, inf, "NMPC weight of the x tracking error"));
  v.number("q_y", q_y, closed("1/m^2", 0, inf, "NMPC weight of the y tracking error"));
  v.number("q_yaw", q_yaw, closed("1/rad^2", 0, inf, "NMPC weight of the heading tracking error"));
  v.number("r_v", r_v, closed("s^2/m^2", 0, inf, "NMPC weight of the speed input"));
  v.number("r_omega", r_omega, closed("s^2/rad^2", 0, inf, "NMPC weight of the yaw-rate input"));
  v.number("v_max", v_max, above("m/s", 0, inf, "NMPC speed bound"));
  v.number("omega_max", omega_max, above("rad/s", 0, inf, "NMPC yaw-rate bound"));
  v.number("a_max", a_max, above("m/s^2", 0, inf, "NMPC acceleration bound between input steps"));
  v.number("alpha_max", alpha_max, above("rad/s^2", 0, inf, "NMPC angular acceleration bound between input steps"));
  v.number("rate_weight", rate_weight, closed("", 0, inf, "weight of the input-rate hinge beyond u_0"));
  v.integer("nmpc_max_iterations", max_iterations, closed("", 1, inf, "Ceres iterations per NMPC solve"));
  static const std::vector<std::pair<Terrain, std::string>> terrains = {{Terrain::kMap, "map"}, {Terrain::kImu, "imu"}};
  settings::enumeration(v, "nmpc_terrain", terrain, terrains,
                        settings::described("terrain in the NMPC model: the mapped slope at each predicted pose "
                                            "(map) or PUTN's current IMU attitude held over the horizon (imu)"));
}

PfRrtConfig PutnConfig::tree_defaults(const std::string& preset) {
  PfRrtConfig t = PfRrtConfig::preset(preset, "putn.tree");
  t.iterations = 1500;
  return t;
}

void PutnConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  gpr.fields(v);
  nmpc.fields(v);
  v.integer("tree_replan_every", tree_replan_every,
            closed("", 1, inf, "plan() calls between PF-RRT* re-plans (target only)"));
  v.number("gpr_spacing_m", gpr_spacing_m, above("m", 0, inf, "spacing of GP training nodes along the path"));
  v.integer("gpr_max_points", gpr_max_points, closed("", 1, inf, "most GP training nodes (nearest the robot first)"));
  v.integer("smooth_iterations", smooth_iterations, closed("", 0, inf, "rounds of neighbour averaging of the path"));
  v.number("tau_gain", tau_gain, closed("", 0, inf, "reference speed v_max (1 - tau_gain tau)"));
  v.number("v_ref_min", v_ref_min, above("m/s", 0, inf, "floor of the reference speed (<= v_max)"));
  v.number("goal_margin", goal_margin, closed("m", 0, inf, "a goal outside the local map is clamped this far inside"));
  v.number("goal_search_m", goal_search_m,
           closed("m", 0, inf, "target only: a clamped goal too close to a tree moves to a free sample this near"));
  v.count64("seed", seed, closed("", 0, 1.8446744073709552e19, "seed of PF-RRT*"));
  v.group("tree", [this](settings::Visitor& g) { tree.fields(g); });
}

void PutnConfig::set(const std::string& key, const std::string& value) {
  if (key == "tree.preset") {
    PutnConfig copy = *this;
    copy.tree = tree_defaults(value);
    try {
      copy.validate();
    } catch (const InputError& e) {
      throw InputError("<cli>", e.field(), e.rule());
    }
    *this = copy;
    return;
  }
  settings::set_validated(*this, key, value, "putn.");
}

void PutnConfig::validate() const {
  settings::validate(settings::of(*this), "<config>", "putn.");
  if (!(v_ref_min <= nmpc.v_max)) {
    std::ostringstream s;
    s << "= " << v_ref_min << ": must be <= v_max (" << nmpc.v_max << ")";
    throw InputError("<config>", "putn.v_ref_min", s.str());
  }
  tree.validate("putn.tree");
}

PutnPlanner::PutnPlanner(const RobotSpec& robot, const PutnConfig& config)
    : robot_(robot), cfg_((config.validate(), config)), rrt_(std::make_unique<PfRrtStar>(robot, config.tree, config.seed)) {}

PutnPlanner::~PutnPlanner() = default;

void PutnPlanner::reset() {
  tree_path_.clear();
  calls_ = tree_plans_ = 0;
  smooth_.clear();
  ref_.clear();
  tau_.clear();
  u_.clear();
  last_t_ = 0.0;
}

PlanResult PutnPlanner::plan(const PlanningProblem& pb) {
  if (auto bad = baseline_util::check_problem(pb)) return *bad;
  PlanResult res;
  const TerrainMap& map = *pb.map;
  const Pose2& robot = pb.state.pose;
  const GridGeometry& g = map.geometry();
  const double m = std::min({cfg_.goal_margin, 0.5 * g.size_x() - 1e-6, 0.5 * g.size_y() - 1e-6});
  const auto inside = [&](const Pose2& p) {
    return p.x >= g.origin_x + m && p.x <= g.x_max() - m && p.y >= g.origin_y + m && p.y <= g.y_max() - m;
  };

  // 1. The path to follow, from the sample nearest the robot to where it leaves the map.
  std::vector<Pose2> path;
  if (pb.global_path && pb.global_path->poses.size() >= 2) {
    path = pb.global_path->poses;
  } else {
    if (tree_path_.empty() || calls_ % cfg_.tree_replan_every == 0) {
      const auto lg = baseline_util::clamp_goal_to_map(map, robot, pb.goal_x, pb.goal_y, pb.goal_yaw, cfg_.goal_margin,
                                                       RobotModel::from_robot(robot_));
      // PF-RRT*'s clearance for a goal reachable from every side (PfRrtStar::
      // goal_clearance_m): a clamped goal that fails it is only a point on the way, so a
      // free one near it serves; a real goal inside the map is kept, and fails if it is
      // blocked.
      const double need = rrt_->goal_clearance_m();
      Pose2 goal = lg.goal;
      if (lg.clamped) {
        const auto c = baseline_util::free_goal_candidates(
            map, robot, lg.goal, cfg_.goal_margin, cfg_.goal_search_m, 1,
            [&](double x, double y) { return map.contains(x, y) && map.clearance(x, y) > need; });
        if (!c.empty()) goal = c.front();
      }
      // A fresh random stream per replan, as PUTN's tree is regrown with new samples each
      // cycle; derived from the seed and the replan count, so episodes still repeat. (One
      // stream for every replan made the same pose give the same path every cycle: a path
      // that starts behind the robot then held it still until the stuck detector fired.)
      rrt_->set_seed(Rng::mix(cfg_.seed, static_cast<std::uint64_t>(tree_plans_)));
      const GlobalPlanResult tr = rrt_->plan(map, robot, goal.x, goal.y);
      ++tree_plans_;
      res.iterations = static_cast<int>(rrt_->last_stats().iterations);
      if (tr.status == PlanStatus::kOk && tr.path.poses.size() >= 2) {
        tree_path_ = tr.path.poses;
      } else if (tree_path_.empty()) {
        res.status = tr.status == PlanStatus::kOk ? PlanStatus::kNoSolution : tr.status;
        res.message = "PF-RRT*: " + tr.message;
        ++calls_;
        return res;
      }
    }
    path = tree_path_;
  }
  ++calls_;
  std::size_t i0 = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < path.size(); ++i) {
    const double d = std::hypot(path[i].x - robot.x, path[i].y - robot.y);
    if (d < best) best = d, i0 = i;
  }
  std::vector<Pose2> local{path[i0]};
  for (std::size_t i = i0 + 1; i < path.size() && inside(path[i]); ++i) local.push_back(path[i]);
  if (local.size() < 2) local = {robot, {pb.goal_x, pb.goal_y, 0.0}};

  // 2. GPR over the path's traversability.
  const GlobalPath nodes = resample_path(local, cfg_.gpr_spacing_m);
  std::vector<Eigen::Vector3d> train;
  for (const auto& p : nodes.poses) {
    if (static_cast<int>(train.size()) >= cfg_.gpr_max_points) break;
    if (!map.contains(p.x, p.y)) continue;
    train.emplace_back(p.x, p.y, putn_traversability(map, p.x, p.y, cfg_.tree.traversability).tau);
  }
  Gpr gp(cfg_.gpr);
  if (!train.empty()) {
    Eigen::MatrixXd X(static_cast<Eigen::Index>(train.size()), 2);
    Eigen::VectorXd Y(static_cast<Eigen::Index>(train.size()));
    for (std::size_t i = 0; i < train.size(); ++i) {
      X.row(static_cast<Eigen::Index>(i)) << train[i].x(), train[i].y();
      Y(static_cast<Eigen::Index>(i)) = train[i].z();
    }
    gp.fit(X, Y);
  }

  // 3. The smoothed path and tau along it.
  smooth_ = resample_path(local, 0.1).poses;
  for (int it = 0; it < cfg_.smooth_iterations && smooth_.size() > 2; ++it) {
    std::vector<Pose2> next = smooth_;
    for (std::size_t i = 1; i + 1 < smooth_.size(); ++i) {
      next[i].x = 0.25 * smooth_[i - 1].x + 0.5 * smooth_[i].x + 0.25 * smooth_[i + 1].x;
      next[i].y = 0.25 * smooth_[i - 1].y + 0.5 * smooth_[i].y + 0.25 * smooth_[i + 1].y;
    }
    smooth_ = std::move(next);
  }
  const std::size_t ns = smooth_.size();
  std::vector<double> s(ns, 0.0);
  for (std::size_t i = 0; i < ns; ++i) {
    if (i > 0) s[i] = s[i - 1] + std::hypot(smooth_[i].x - smooth_[i - 1].x, smooth_[i].y - smooth_[i - 1].y);
    const std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < ns ? i + 1 : i;
    smooth_[i].yaw = std::atan2(smooth_[b].y - smooth_[a].y, smooth_[b].x - smooth_[a].x);
  }
  tau_.assign(ns, 0.0);
  for (std::size_t i = 0; i < ns; ++i)
    if (gp.fitted()) tau_[i] = std::clamp(gp.mean(Eigen::Vector2d(smooth_[i].x, smooth_[i].y)), 0.0, 1.0);

  // 4. The reference: from the robot's projection, at v_ref projected on the plane.
  const PutnNmpcConfig& c = cfg_.nmpc;
  std::size_t j0 = 0;
  best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < ns; ++i) {
    const double d = std::hypot(smooth_[i].x - robot.x, smooth_[i].y - robot.y);
    if (d < best) best = d, j0 = i;
  }
  const auto at_s = [&](double sq, double* tau) {
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(s.begin(), s.end(), sq) - s.begin());
    if (k == 0) {
      *tau = tau_.front();
      return smooth_.front();
    }
    if (k >= ns) {
      *tau = tau_.back();
      return smooth_.back();
    }
    const double f = (sq - s[k - 1]) / std::max(1e-12, s[k] - s[k - 1]);
    *tau = tau_[k - 1] + f * (tau_[k] - tau_[k - 1]);
    return Pose2{smooth_[k - 1].x + f * (smooth_[k].x - smooth_[k - 1].x),
                 smooth_[k - 1].y + f * (smooth_[k].y - smooth_[k - 1].y), smooth_[k].yaw};
  };
  ref_.clear();
  double sq = s[j0];
  for (int k = 0; k < c.horizon; ++k) {
    double tau = 0.0;
    const Pose2 here = at_s(sq, &tau);
    const double vref = std::max(cfg_.v_ref_min, c.v_max * (1.0 - cfg_.tau_gain * tau));
    sq = std::min(s.back(), sq + vref * std::cos(slope_along(map, here.x, here.y, here.yaw)) * c.dt);
    ref_.push_back(at_s(sq, &tau));
  }

  // 5. The NMPC.
  const int n = c.horizon;
  std::vector<double> u(static_cast<std::size_t>(2 * n), 0.0);
  const int shift = static_cast<int>(std::lround((pb.state.t - last_t_) / c.dt));
  if (static_cast<int>(u_.size()) == 2 * n && shift >= 0 && shift < n) {
    for (int k = 0; k < n; ++k) {
      const int src = std::min(n - 1, k + shift);
      u[static_cast<std::size_t>(2 * k)] = u_[static_cast<std::size_t>(2 * src)];
      u[static_cast<std::size_t>(2 * k + 1)] = u_[static_cast<std::size_t>(2 * src + 1)];
    }
  } else {
    for (int k = 0; k < n; ++k) u[static_cast<std::size_t>(2 * k)] = std::clamp(pb.state.v, 0.0, c.v_max);
  }
  const double v_lo = std::clamp(pb.state.v - c.a_max * c.dt, 0.0, c.v_max);
  const double v_hi = std::clamp(pb.state.v + c.a_max * c.dt, 0.0, c.v_max);
  const double w_lo = std::clamp(pb.state.omega - c.alpha_max * c.dt, -c.omega_max, c.omega_max);
  const double w_hi = std::clamp(pb.state.omega + c.alpha_max * c.dt, -c.omega_max, c.omega_max);
  for (int k = 0; k < n; ++k) {
    auto& v = u[static_cast<std::size_t>(2 * k)];
    auto& w = u[static_cast<std::size_t>(2 * k + 1)];
    v = k == 0 ? std::clamp(v, v_lo, std::max(v_lo, v_hi)) : std::clamp(v, 0.0, c.v_max);
    w = k == 0 ? std::clamp(w, w_lo, std::max(w_lo, w_hi)) : std::clamp(w, -c.omega_max, c.omega_max);
  }

  const TerrainFactors tf = terrain_factors(c, pb.state);
  auto* cost = new NmpcCost{&map, c, robot, ref_, tf};
  const int nres = cost->num_residuals();
  auto* fn = new ceres::DynamicNumericDiffCostFunction<NmpcCost, ceres::CENTRAL>(cost);
  fn->AddParameterBlock(2 * n);
  fn->SetNumResiduals(nres);
  ceres::Problem problem;
  problem.AddResidualBlock(fn, nullptr, u.data());
  for (int k = 0; k < n; ++k) {
    problem.SetParameterLowerBound(u.data(), 2 * k, k == 0 ? v_lo : 0.0);
    problem.SetParameterUpperBound(u.data(), 2 * k, k == 0 ? std::max(v_lo, v_hi) : c.v_max);
    problem.SetParameterLowerBound(u.data(), 2 * k + 1, k == 0 ? w_lo : -c.omega_max);
    problem.SetParameterUpperBound(u.data(), 2 * k + 1, k == 0 ? std::max(w_lo, w_hi) : c.omega_max);
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = c.max_iterations;
  opt.num_threads = 1;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  res.iterations += static_cast<int>(summary.iterations.size());
  bool finite = std::isfinite(summary.final_cost);
  for (double x : u) finite = finite && std::isfinite(x);
  if (!finite) {
    u_.clear();
    res.status = PlanStatus::kNumericalFailure;
    res.message = "the NMPC produced non-finite inputs";
    return res;
  }
  u_ = u;
  last_t_ = pb.state.t;
  res.trajectory.poses = simulate(map, c, tf, robot, u);
  res.trajectory.dt.assign(static_cast<std::size_t>(n), c.dt);
  res.status = PlanStatus::kOk;
  return res;
}

}  // namespace capbench
