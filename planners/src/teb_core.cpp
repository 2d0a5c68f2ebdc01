#include "capbench/planners/teb_core.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "capbench/planners/teb_terms.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"

namespace capbench {

const std::vector<std::pair<TebSolver, std::string>>& teb_solver_names() {
  static const std::vector<std::pair<TebSolver, std::string>> names{{TebSolver::kCeres, "ceres"},
                                                                   {TebSolver::kBandLm, "band_lm"}};
  return names;
}

const std::vector<std::pair<TebObstacleAssociation, std::string>>& teb_obstacle_association_names() {
  static const std::vector<std::pair<TebObstacleAssociation, std::string>> names{
      {TebObstacleAssociation::kNearest, "nearest"}, {TebObstacleAssociation::kTeb, "teb"}};
  return names;
}

const std::vector<std::pair<TebVelocitySign, std::string>>& teb_velocity_sign_names() {
  static const std::vector<std::pair<TebVelocitySign, std::string>> names{{TebVelocitySign::kHard, "hard"},
                                                                         {TebVelocitySign::kSmooth, "smooth"}};
  return names;
}

const std::vector<std::pair<TebResizeRule, std::string>>& teb_resize_rule_names() {
  static const std::vector<std::pair<TebResizeRule, std::string>> names{{TebResizeRule::kCapbench, "capbench"},
                                                                       {TebResizeRule::kTeb, "teb"}};
  return names;
}

const std::vector<std::pair<LmLineSearch, std::string>>& lm_line_search_names() {
  static const std::vector<std::pair<LmLineSearch, std::string>> names{{LmLineSearch::kCubic, "cubic"},
                                                                      {LmLineSearch::kQuadratic, "quadratic"}};
  return names;
}

const std::vector<std::pair<LmStepRule, std::string>>& lm_step_rule_names() {
  static const std::vector<std::pair<LmStepRule, std::string>> names{{LmStepRule::kCeres, "ceres"},
                                                                    {LmStepRule::kG2o, "g2o"}};
  return names;
}

std::pair<std::string, std::string> teb_setting_alias(const std::string& key, const std::string& value,
                                                      const std::string& prefix) {
  if (key != "band_lm") return {key, value};
  if (value != "0" && value != "1")
    throw InputError("<cli>", prefix + "band_lm",
                     "'" + excerpt(value) + "' is not 0 or 1 (or use " + prefix + "solver = band_lm | ceres)");
  return {"solver", value == "1" ? "band_lm" : "ceres"};
}

void TebConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  v.number("dt_ref", dt_ref, above("s", 0, 10, "reference time gap: gaps above 2 dt_ref are split"));
  v.number("dt_hysteresis", dt_hysteresis, closed("s", 0, 10, "gaps below dt_ref - dt_hysteresis are merged"));
  v.integer("min_poses", min_poses, closed("", 2, 10000, "fewest poses of the band"));
  v.integer("max_poses", max_poses, closed("", 2, 10000, "most poses of the band"));
  v.integer("resize_passes", resize_passes,
            closed("", 1, 100, "passes of band resizing until unchanged (teb_local_planner: 1)"));
  settings::enumeration(v, "resize_rule", resize_rule, teb_resize_rule_names(),
                        settings::described("one resizing pass: capbench's, or teb (autoResize: a changed gap is "
                                            "checked again, the last gap's surplus dropped)"));
  v.integer("outer_iterations", outer_iterations,
            closed("", 1, 100, "resize and re-association rounds per plan, each followed by LM"));
  v.integer("inner_iterations", inner_iterations, closed("", 1, 1000, "LM iterations per outer iteration"));
  v.number("v_max", v_max, above("m/s", 0, 10, "forward speed limit (the paper's v_max)"));
  v.number("v_max_backwards", v_max_backwards, above("m/s", 0, 10, "reverse speed limit"));
  v.number("omega_max", omega_max, above("rad/s", 0, 20, "yaw-rate limit"));
  v.number("a_max", a_max, above("m/s^2", 0, 50, "linear acceleration limit (the paper's a_max)"));
  v.number("alpha_max", alpha_max, above("rad/s^2", 0, 100, "angular acceleration limit"));
  v.number("penalty_epsilon", penalty_epsilon,
           closed("", 0, 1, "hinge margin: a bound b is penalised from b - epsilon on (units of each bound)"));
  v.number("min_obstacle_dist", min_obstacle_dist,
           closed("m", 0, 10, "clearance from the robot centre to the nearest obstacle sample centre"));
  settings::enumeration(v, "obstacle_association", obstacle_association, teb_obstacle_association_names(),
                        settings::described("obstacle samples with a term per pose: nearest (the single nearest) "
                                            "or teb (all close ones, and the nearest left and right)"));
  v.number("obstacle_inclusion_factor", obstacle_inclusion_factor,
           closed("", 0, 100, "teb association: every sample within this x min_obstacle_dist gets a term"));
  v.number("obstacle_cutoff_factor", obstacle_cutoff_factor,
           closed("", 1, 100, "teb association: samples beyond this x min_obstacle_dist get none"));
  v.number("inflation_dist", inflation_dist,
           closed("m", 0, 15, "buffer zone of the inflation residual (only when > min_obstacle_dist, as TEB)"));
  v.number("w_inflation", w_inflation, closed("", 0, inf, "weight of the inflation residual (0: none)"));
  settings::enumeration(v, "velocity_sign", velocity_sign, teb_velocity_sign_names(),
                        settings::described("direction sign of a segment's velocity: hard, or smooth "
                                            "(TEB's fast_sigmoid(100 x projection))"));
  v.number("via_spacing", via_spacing,
           closed("m", 0, 100, "spacing of via points taken from the global path (0: no via points)"));
  v.number("w_time", w_time, above("", 0, inf, "weight of the total time"));
  v.number("w_kinematics_nh", w_kinematics_nh, above("", 0, inf, "weight of the non-holonomic kinematics"));
  v.number("w_kinematics_forward", w_kinematics_forward, closed("", 0, inf, "weight of driving forward"));
  v.number("w_velocity", w_velocity, closed("", 0, inf, "weight of the linear velocity limits"));
  v.number("w_omega", w_omega, closed("", 0, inf, "weight of the yaw-rate limit"));
  v.number("w_acceleration", w_acceleration, closed("", 0, inf, "weight of the linear acceleration limit"));
  v.number("w_alpha", w_alpha, closed("", 0, inf, "weight of the angular acceleration limit"));
  v.number("w_obstacle", w_obstacle, closed("", 0, inf, "weight of the obstacle clearance"));
  v.number("w_obstacle_growth", w_obstacle_growth,
           closed("", 1, 100, "factor on the obstacle weight after each outer iteration"));
  v.number("w_via", w_via, closed("", 0, inf, "weight of the attraction to via points"));
  v.number("goal_jump", goal_jump, above("m", 0, inf, "a goal moved further than this replans from a straight line"));
  settings::enumeration(v, "solver", solver, teb_solver_names(),
                        settings::described("least-squares solver: Ceres' LM or BandLm (band_lm.hpp)"));
  settings::enumeration(v, "lm_step_rule", lm_step_rule, lm_step_rule_names(),
                        settings::described("BandLm's LM step rule: ceres (trust region) or g2o (TEB's "
                                            "Levenberg; needs solver = band_lm)"));
  settings::enumeration(v, "lm_line_search", lm_line_search, lm_line_search_names(),
                        settings::described("BandLm's line search (ceres step rule): cubic (Ceres' default, "
                                            "Jacobians at every trial) or quadratic (cost only at trials)"));
  v.integer("feasibility_check_poses", feasibility_check_poses,
            closed("", 0, 10000, "TEB's feasibility check on poses 0..this after each plan (0: none; TEB: 5)"));
  v.number("feasibility_radius", feasibility_radius,
           above("m", 0, 10, "feasibility check: no obstacle sample this close to a checked pose centre"));
}

namespace {

constexpr double kMinDt = 0.01;  // [s] lower bound of a time gap: keeps every velocity finite

// ceres::Solve: trust-region LM with SPARSE_NORMAL_CHOLESKY.
class CeresBandSolver final : public BandSolver {
 public:
  void add(ceres::CostFunction* cost, std::initializer_list<double*> blocks) override {
    problem_.AddResidualBlock(cost, nullptr, std::vector<double*>(blocks));
  }
  void add_band(Band& band, double min_dt) override {
    // All poses, then all gaps: Ceres orders its columns by insertion, and this order
    // is the one results/ was produced with (another order changes the rounding).
    for (auto& pose : band.poses) problem_.AddParameterBlock(pose.data(), 3);
    for (double& dt : band.dt) {
      problem_.AddParameterBlock(&dt, 1);
      problem_.SetParameterLowerBound(&dt, 0, min_dt);
    }
  }
  void hold_pose(double* pose) override { problem_.SetParameterBlockConstant(pose); }
  void hold_position(double* pose) override { problem_.SetManifold(pose, new ceres::SubsetManifold(3, {0, 1})); }
  Result solve(int max_iterations) override {
    ceres::Solver::Options opt;
    opt.minimizer_type = ceres::TRUST_REGION;
    opt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    opt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    opt.max_num_iterations = max_iterations;
    opt.num_threads = 1;
    opt.logging_type = ceres::SILENT;
    opt.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(opt, &problem_, &summary);
    return {static_cast<int>(summary.iterations.size()), summary.final_cost};
  }

 private:
  ceres::Problem problem_;
};

// BandLm (band_lm.hpp): the same step rule on the banded normal equations.
class BandLmBandSolver final : public BandSolver {
 public:
  BandLmBandSolver(LmStepRule rule, LmLineSearch line_search) : rule_(rule), line_search_(line_search) {}
  void add(ceres::CostFunction* cost, std::initializer_list<double*> blocks) override { lm_.add(cost, blocks); }
  void add_band(Band& band, double min_dt) override {
    // Interleaved pose k, gap k: J^T J stays banded.
    for (std::size_t k = 0; k < band.size(); ++k) {
      lm_.add_block(band.poses[k].data(), 3);
      if (k < band.dt.size()) {
        lm_.add_block(&band.dt[k], 1);
        lm_.set_lower_bound(&band.dt[k], 0, min_dt);
      }
    }
  }
  void hold_pose(double* pose) override { lm_.set_constant(pose); }
  void hold_position(double* pose) override {
    lm_.set_constant(pose, 0);
    lm_.set_constant(pose, 1);
  }
  Result solve(int max_iterations) override {
    BandLmOptions opt;
    opt.step_rule = rule_;
    opt.line_search = line_search_;
    opt.max_iterations = max_iterations;
    const BandLmSummary summary = lm_.solve(opt);
    return {summary.iterations, summary.ok ? summary.final_cost : std::numeric_limits<double>::quiet_NaN()};
  }

 private:
  LmStepRule rule_;
  LmLineSearch line_search_;
  BandLm lm_;
};

template <typename V>
void require(bool ok, const std::string& prefix, const char* field, V v, const char* rule) {
  if (ok) return;
  std::ostringstream s;
  s << v << ": " << rule;
  throw InputError("<config>", prefix + "." + field, s.str());
}

}  // namespace

std::unique_ptr<BandSolver> make_band_solver(TebSolver solver, LmStepRule step_rule, LmLineSearch line_search) {
  if (solver == TebSolver::kBandLm) return std::make_unique<BandLmBandSolver>(step_rule, line_search);
  return std::make_unique<CeresBandSolver>();
}

void TebConfig::validate(const std::string& p) const {
  settings::validate(settings::of(*this), "<config>", p + ".");
  require(dt_hysteresis < dt_ref, p, "dt_hysteresis", dt_hysteresis, "must be < dt_ref");
  require(max_poses >= min_poses, p, "max_poses", max_poses, "must be >= min_poses");
  require(penalty_epsilon < std::min({v_max, v_max_backwards, omega_max, a_max, alpha_max}), p, "penalty_epsilon",
          penalty_epsilon, "must be below every limit");
  require(lm_step_rule != LmStepRule::kG2o || solver == TebSolver::kBandLm, p, "lm_step_rule", "g2o",
          "needs solver = band_lm (Ceres has its own step rule)");
  require(lm_line_search == LmLineSearch::kCubic || (solver == TebSolver::kBandLm && lm_step_rule == LmStepRule::kCeres),
          p, "lm_line_search", "quadratic", "needs solver = band_lm and lm_step_rule = ceres (g2o's rule has no line search)");
}

TimedTrajectory Band::to_trajectory() const {
  TimedTrajectory t;
  t.poses.reserve(poses.size());
  for (const auto& p : poses) t.poses.push_back({p[0], p[1], wrap_angle(p[2])});
  t.dt = dt;
  return t;
}

TebCore::TebCore(const TebConfig& config) : cfg_(config) { cfg_.validate("teb"); }

void TebCore::initialise(const RobotState& state, const Pose2& goal, bool goal_yaw_fixed,
                         const std::vector<Pose2>& way) {
  const bool jumped = std::hypot(goal.x - last_goal_x_, goal.y - last_goal_y_) > cfg_.goal_jump;
  last_goal_x_ = goal.x;
  last_goal_y_ = goal.y;
  const double dir = std::atan2(goal.y - state.pose.y, goal.x - state.pose.x);
  if (band_.size() >= 2 && !jumped) {
    // Warm start: the robot has moved along the band; drop what lies behind it.
    std::size_t k = 0;
    double best = std::numeric_limits<double>::infinity();
    const std::size_t look = std::min<std::size_t>(band_.size() - 1, 10);
    for (std::size_t i = 0; i < look; ++i) {
      const double d = std::hypot(band_.poses[i][0] - state.pose.x, band_.poses[i][1] - state.pose.y);
      if (d < best) best = d, k = i;
    }
    band_.poses.erase(band_.poses.begin(), band_.poses.begin() + static_cast<std::ptrdiff_t>(k));
    band_.dt.erase(band_.dt.begin(), band_.dt.begin() + static_cast<std::ptrdiff_t>(k));
    band_.poses.front() = {state.pose.x, state.pose.y, state.pose.yaw};
    // Re-time the first gap for where the robot really is: a robot that lags the band
    // (it cannot follow the first few millimetres of a start from standstill) would
    // otherwise keep a full gap for a few millimetres, the tracker would command a
    // crawl, and band and robot would settle into that fixed point together.
    if (band_.size() >= 2) {
      const double d = std::hypot(band_.poses[1][0] - state.pose.x, band_.poses[1][1] - state.pose.y);
      const double v0 = std::clamp(state.v, 0.0, cfg_.v_max), a = cfg_.a_max;
      const double t_reach = (std::sqrt(v0 * v0 + 2.0 * a * d) - v0) / a;
      band_.dt.front() = std::clamp(t_reach, kMinDt, band_.dt.front());
    }
    auto& last = band_.poses.back();
    last[0] = goal.x;
    last[1] = goal.y;
    if (goal_yaw_fixed) last[2] = goal.yaw;
    if (band_.size() >= 2) return;
  }
  // LineToGoal, or with `way` the polyline robot -> way -> goal (TEB's initialisation
  // on the global plan): poses at equal time gaps (about dt_ref) of a trapezoidal speed
  // profile inside the limits (from the robot's speed up to v_max - epsilon, down to
  // standstill at the goal), along the line or polyline, each headed along its
  // segment. LM then starts from a feasible band that resizing leaves alone, so a few
  // iterations suffice.
  std::vector<std::array<double, 2>> line{{state.pose.x, state.pose.y}};
  for (const Pose2& w : way)
    if (std::hypot(w.x - line.back()[0], w.y - line.back()[1]) > 1e-6) line.push_back({w.x, w.y});
  if (std::hypot(goal.x - line.back()[0], goal.y - line.back()[1]) > 1e-6 || line.size() == 1)
    line.push_back({goal.x, goal.y});
  else
    line.back() = {goal.x, goal.y};
  std::vector<double> arc{0.0};  // arc length at each vertex
  for (std::size_t k = 1; k < line.size(); ++k)
    arc.push_back(arc.back() + std::hypot(line[k][0] - line[k - 1][0], line[k][1] - line[k - 1][1]));
  const double d = arc.back();
  // The point and the segment direction at arc length s.
  const auto along = [&](double s) -> std::array<double, 3> {
    std::size_t k = 1;
    while (k + 1 < line.size() && arc[k] < s) ++k;
    const double len = arc[k] - arc[k - 1];
    const double f = len > 1e-12 ? std::clamp((s - arc[k - 1]) / len, 0.0, 1.0) : 1.0;
    const double dx = line[k][0] - line[k - 1][0], dy = line[k][1] - line[k - 1][1];
    return {line[k - 1][0] + f * dx, line[k - 1][1] + f * dy, len > 1e-12 ? std::atan2(dy, dx) : dir};
  };
  const double vc = cfg_.v_max - cfg_.penalty_epsilon, ac = cfg_.a_max - cfg_.penalty_epsilon;
  const double v0 = std::clamp(state.v, 0.0, vc);
  double vp = vc;  // peak speed
  if ((2.0 * vc * vc - v0 * v0) / (2.0 * ac) > d) vp = std::sqrt(std::max(0.0, (2.0 * ac * d + v0 * v0) / 2.0));
  vp = std::max(vp, v0);
  const double t_up = (vp - v0) / ac, s_up = (vp * vp - v0 * v0) / (2.0 * ac);
  const double t_down = vp / ac, s_down = vp * vp / (2.0 * ac);
  const double s_cruise = std::max(0.0, d - s_up - s_down);
  const double t_cruise = vp > 0.0 ? s_cruise / vp : 0.0;
  const double T = t_up + t_cruise + t_down;
  const auto s_of = [&](double t) {
    if (t <= t_up) return v0 * t + 0.5 * ac * t * t;
    if (t <= t_up + t_cruise) return s_up + vp * (t - t_up);
    const double td = std::min(t - t_up - t_cruise, t_down);
    return std::min(d, s_up + s_cruise + vp * td - 0.5 * ac * td * td);
  };
  const int segments =
      d > 1e-9 ? std::clamp(static_cast<int>(std::lround(T / cfg_.dt_ref)), cfg_.min_poses - 1, cfg_.max_poses - 1)
               : cfg_.min_poses - 1;
  const double dt = d > 1e-9 ? std::max(kMinDt, T / segments) : cfg_.dt_ref;
  band_ = {};
  for (int i = 0; i <= segments; ++i) {
    const double s = d > 1e-9 ? (i == segments ? d : s_of(i * dt)) : 0.0;
    std::array<double, 3> q = along(s);
    if (d <= 1e-9) {
      const double f = static_cast<double>(i) / segments;
      q = {state.pose.x + f * (goal.x - state.pose.x), state.pose.y + f * (goal.y - state.pose.y), dir};
    }
    if (i == 0) q[2] = state.pose.yaw;
    if (i == segments && goal_yaw_fixed) q[2] = goal.yaw;
    band_.poses.push_back(q);
  }
  band_.dt.assign(static_cast<std::size_t>(segments), dt);
}

namespace {
std::array<double, 3> midpose(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), wrap_angle(a[2] + 0.5 * wrap_angle(b[2] - a[2]))};
}
}  // namespace

void TebCore::resize() {
  if (cfg_.resize_rule == TebResizeRule::kTeb) {
    resize_teb();
    return;
  }
  const double ref = cfg_.dt_ref, hyst = cfg_.dt_hysteresis;
  auto& P = band_.poses;
  auto& D = band_.dt;
  bool modified = true;
  for (int rep = 0; rep < cfg_.resize_passes && modified; ++rep) {
    modified = false;
    for (std::size_t i = 0; i < D.size(); ++i) {
      const int n = static_cast<int>(P.size());
      if (D[i] > ref + hyst && n < cfg_.max_poses) {
        if (D[i] > 2.0 * ref) {
          const std::array<double, 3> mid = midpose(P[i], P[i + 1]);
          const double half = 0.5 * D[i];
          P.insert(P.begin() + static_cast<std::ptrdiff_t>(i) + 1, mid);
          D[i] = half;
          D.insert(D.begin() + static_cast<std::ptrdiff_t>(i) + 1, half);
          modified = true;
        } else if (i + 1 < D.size()) {
          D[i + 1] += D[i] - ref;  // shift the surplus to the next gap
          D[i] = ref;
        }
      } else if (D[i] < ref - hyst && n > cfg_.min_poses) {
        if (i + 1 < D.size()) {
          D[i + 1] += D[i];
          D.erase(D.begin() + static_cast<std::ptrdiff_t>(i));
          P.erase(P.begin() + static_cast<std::ptrdiff_t>(i) + 1);
          modified = true;
        } else if (i > 0) {
          D[i - 1] += D[i];
          D.erase(D.begin() + static_cast<std::ptrdiff_t>(i));
          P.erase(P.begin() + static_cast<std::ptrdiff_t>(i));
          modified = true;
        }
      }
    }
  }
}

void TebCore::resize_teb() {
  // TimedElasticBand::autoResize (teb.cpp:227-287): after a split or a merge into the
  // next gap the same index is checked again; a surplus of the last gap is dropped. The
  // pose limits count poses, as in resize() (TEB counts time gaps).
  const double ref = cfg_.dt_ref, hyst = cfg_.dt_hysteresis;
  auto& P = band_.poses;
  auto& D = band_.dt;
  bool modified = true;
  for (int rep = 0; rep < cfg_.resize_passes && modified; ++rep) {
    modified = false;
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(D.size()); ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      const int n = static_cast<int>(P.size());
      const bool last = u + 1 == D.size();
      if (D[u] > ref + hyst && n < cfg_.max_poses) {
        if (D[u] > 2.0 * ref) {
          const std::array<double, 3> mid = midpose(P[u], P[u + 1]);
          const double half = 0.5 * D[u];
          D[u] = half;
          P.insert(P.begin() + i + 1, mid);
          D.insert(D.begin() + i + 1, half);
          --i;
          modified = true;
        } else {
          if (!last) D[u + 1] += D[u] - ref;
          D[u] = ref;
        }
      } else if (D[u] < ref - hyst && n > cfg_.min_poses) {
        if (!last) {
          D[u + 1] += D[u];
          D.erase(D.begin() + i);
          P.erase(P.begin() + i + 1);
          --i;
          modified = true;
        } else if (i > 0) {
          D[u - 1] += D[u];
          D.erase(D.begin() + i);
          P.erase(P.begin() + i);
          modified = true;
        }
      }
    }
  }
}

std::vector<Eigen::Vector2d> TebCore::associated_obstacles(const TerrainMap& map,
                                                          const std::array<double, 3>& pose) const {
  const TebConfig& c = cfg_;
  std::vector<Eigen::Vector2d> out;
  const double px = pose[0], py = pose[1];
  if (c.obstacle_association == TebObstacleAssociation::kNearest) {
    Eigen::Vector2d o;
    if (!map.nearest_obstacle(px, py, &o)) return out;
    const double d = std::hypot(px - o.x(), py - o.y());
    if (d > 2.0 * (c.min_obstacle_dist + c.penalty_epsilon) + 0.5) return out;
    out.push_back(o);
    return out;
  }
  // TEB's rule (op.cpp AddEdgesObstacles) over the obstacle samples of the grid window
  // that can lie within the cut-off, row by row: a deterministic order, in which the
  // first of equally near samples wins.
  const double r_in = c.obstacle_inclusion_factor * c.min_obstacle_dist;
  const double r_cut = c.obstacle_cutoff_factor * c.min_obstacle_dist;
  const GridGeometry& g = map.geometry();
  const auto cell_range = [&](double lo, double hi, double origin, int count) {
    const int a = std::max(0, static_cast<int>(std::floor((lo - origin) / g.resolution)));
    const int b = std::min(count - 1, static_cast<int>(std::ceil((hi - origin) / g.resolution)));
    return std::pair<int, int>{a, b};
  };
  const double reach = std::max(r_in, r_cut);  // TEB looks at every obstacle
  const auto [i0, i1] = cell_range(px - reach, px + reach, g.origin_x, g.nx);
  const auto [j0, j1] = cell_range(py - reach, py + reach, g.origin_y, g.ny);
  const double hx = std::cos(pose[2]), hy = std::sin(pose[2]);
  double left_d = std::numeric_limits<double>::infinity(), right_d = left_d;
  Eigen::Vector2d left, right;
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      if (!map.obstacle_cell(i, j)) continue;
      const double ox = g.x_of(i), oy = g.y_of(j);
      const double d = std::hypot(px - ox, py - oy);
      if (d < r_in) {  // forced inclusion
        out.emplace_back(ox, oy);
        continue;
      }
      if (d > r_cut) continue;
      if (hx * (oy - py) - hy * (ox - px) > 0.0) {  // left of the heading
        if (d < left_d) left_d = d, left = {ox, oy};
      } else if (d < right_d) {  // right, or on the heading line (as TEB)
        right_d = d, right = {ox, oy};
      }
    }
  }
  if (std::isfinite(left_d)) out.push_back(left);
  if (std::isfinite(right_d)) out.push_back(right);
  return out;
}

void TebCore::add_obstacle_terms(TermSink& sink, const TerrainMap& map, std::size_t k, double w_obs) {
  namespace ta = teb_terms::analytic;
  const TebConfig& c = cfg_;
  const double eps = c.penalty_epsilon, sw = std::sqrt(w_obs);
  // As TEB (op.cpp AddEdgesObstacles): the inflated form only beyond min_obstacle_dist.
  const bool inflated = c.w_inflation > 0.0 && c.inflation_dist > c.min_obstacle_dist;
  const double sw_infl = std::sqrt(c.w_inflation);
  for (const Eigen::Vector2d& o : associated_obstacles(map, band_.poses[k])) {
    if (inflated)
      sink.add(new ta::InflatedObstacleCost({sw, o.x(), o.y(), c.min_obstacle_dist, eps, sw_infl, c.inflation_dist}),
               {band_.poses[k].data()});
    else
      sink.add(new ta::ObstacleCost({sw, o.x(), o.y(), c.min_obstacle_dist, eps}), {band_.poses[k].data()});
  }
}

bool TebCore::feasible(const PlanningProblem& pb, int look_ahead) const {
  if (look_ahead <= 0) return true;
  if (band_.size() == 0) return false;
  const TerrainMap& map = *pb.map;
  const GridGeometry& g = map.geometry();
  const double r = cfg_.feasibility_radius;
  // A point is free when it is on the map and no obstacle sample centre is closer than r.
  const auto free_at = [&](double x, double y) {
    if (!map.contains(x, y)) return false;
    const int i0 = std::max(0, static_cast<int>(std::floor((x - r - g.origin_x) / g.resolution)));
    const int i1 = std::min(g.nx - 1, static_cast<int>(std::ceil((x + r - g.origin_x) / g.resolution)));
    const int j0 = std::max(0, static_cast<int>(std::floor((y - r - g.origin_y) / g.resolution)));
    const int j1 = std::min(g.ny - 1, static_cast<int>(std::ceil((y + r - g.origin_y) / g.resolution)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if (map.obstacle_cell(i, j) && std::hypot(x - g.x_of(i), y - g.y_of(j)) < r) return false;
    return true;
  };
  const std::size_t last = std::min(static_cast<std::size_t>(look_ahead), band_.size() - 1);
  for (std::size_t k = 0; k <= last; ++k) {
    const auto& p = band_.poses[k];
    if (!free_at(p[0], p[1])) return false;
    if (k == last) break;
    // As TEB: extra points where consecutive poses are further apart than the inscribed
    // radius (its angular criterion, pi by default, never applies to a circle).
    const auto& q = band_.poses[k + 1];
    const double d = std::hypot(q[0] - p[0], q[1] - p[1]);
    if (d <= r) continue;
    const int extra = static_cast<int>(std::ceil(d / r)) - 1;
    for (int s = 1; s <= extra; ++s) {
      const double f = static_cast<double>(s) / (extra + 1);
      if (!free_at(p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1]))) return false;
    }
  }
  return true;
}

TebSolveInfo TebCore::optimise(const PlanningProblem& pb, bool goal_yaw_fixed, TebTermHook* hook) {
  namespace ta = teb_terms::analytic;
  TebSolveInfo info;
  const TebConfig& c = cfg_;
  const double eps = c.penalty_epsilon;

  // Via points: the global path resampled every via_spacing, from the sample nearest
  // the robot to the one nearest the (local) goal.
  std::vector<Eigen::Vector2d> vias;
  if (c.via_spacing > 0.0 && pb.global_path && pb.global_path->poses.size() >= 2) {
    const auto& gp = pb.global_path->poses;
    std::vector<Eigen::Vector2d> pts;
    double acc = 0.0;
    pts.emplace_back(gp[0].x, gp[0].y);
    for (std::size_t i = 1; i < gp.size(); ++i) {
      acc += std::hypot(gp[i].x - gp[i - 1].x, gp[i].y - gp[i - 1].y);
      if (acc >= c.via_spacing) {
        pts.emplace_back(gp[i].x, gp[i].y);
        acc = 0.0;
      }
    }
    const Eigen::Vector2d s(band_.poses.front()[0], band_.poses.front()[1]);
    const Eigen::Vector2d g(band_.poses.back()[0], band_.poses.back()[1]);
    std::size_t i0 = 0, i1 = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if ((pts[i] - s).norm() < (pts[i0] - s).norm()) i0 = i;
      if ((pts[i] - g).norm() < (pts[i1] - g).norm()) i1 = i;
    }
    for (std::size_t i = i0 + 1; i < i1; ++i)
      if (pb.map->contains(pts[i].x(), pts[i].y())) vias.push_back(pts[i]);
  }

  // Outlives every outer iteration's terms (they point into it).
  teb_terms::analytic::SegmentVelocities segments;
  for (int outer = 0; outer < c.outer_iterations; ++outer) {
    resize();
    const std::size_t n = band_.size();
    if (hook) hook->prepare(band_);

    // The band's parameter blocks; the start pose is held, the goal pose held or (free
    // goal heading) only its position.
    const std::unique_ptr<BandSolver> solver = make_band_solver(c.solver, c.lm_step_rule, c.lm_line_search);
    solver->add_band(band_, kMinDt);
    solver->hold_pose(band_.poses[0].data());
    if (goal_yaw_fixed) solver->hold_pose(band_.poses[n - 1].data());
    else solver->hold_position(band_.poses[n - 1].data());
    TermSink& sink = *solver;

    // Segment k's velocity, shared by the velocity, acceleration and boundary terms, and
    // its poses' cos and sin, shared with the kinematics term.
    segments.resize(n - 1);
    const auto seg = [&](std::size_t k) { return ta::SegmentSource{&segments, k}; };
    const double sw_t = std::sqrt(c.w_time);
    const bool smooth = c.velocity_sign == TebVelocitySign::kSmooth;
    for (std::size_t k = 0; k + 1 < n; ++k) {
      sink.add(new ta::TimeCost({sw_t}), {&band_.dt[k]});
      sink.add(new ta::KinematicsCost({std::sqrt(c.w_kinematics_nh), std::sqrt(c.w_kinematics_forward)}, seg(k)),
               {band_.poses[k].data(), band_.poses[k + 1].data()});
      sink.add(
          new ta::VelocityCost(
              {std::sqrt(c.w_velocity), std::sqrt(c.w_omega), c.v_max, c.v_max_backwards, c.omega_max, eps, smooth},
              seg(k)),
          {band_.poses[k].data(), band_.poses[k + 1].data(), &band_.dt[k]});
    }
    const double sw_a = std::sqrt(c.w_acceleration), sw_al = std::sqrt(c.w_alpha);
    for (std::size_t k = 0; k + 2 < n; ++k) {
      sink.add(new ta::AccelerationCost({sw_a, sw_al, c.a_max, c.alpha_max, eps, smooth}, seg(k)),
               {band_.poses[k].data(), band_.poses[k + 1].data(), band_.poses[k + 2].data(), &band_.dt[k],
                &band_.dt[k + 1]});
    }
    // The robot's measured velocity at the start, standstill at the goal.
    sink.add(new ta::BoundaryAccelerationCost(
                 {sw_a, sw_al, c.a_max, c.alpha_max, eps, pb.state.v, pb.state.omega, true, smooth}, seg(0)),
             {band_.poses[0].data(), band_.poses[1].data(), &band_.dt[0]});
    sink.add(new ta::BoundaryAccelerationCost({sw_a, sw_al, c.a_max, c.alpha_max, eps, 0.0, 0.0, false, smooth},
                                              seg(n - 2)),
             {band_.poses[n - 2].data(), band_.poses[n - 1].data(), &band_.dt[n - 2]});

    // Obstacles: the samples obstacle_association links to each free pose, held fixed
    // during LM.
    const double w_obs = c.w_obstacle * std::pow(c.w_obstacle_growth, outer);
    if (w_obs > 0.0 && pb.map->obstacle_count() > 0)
      for (std::size_t k = 1; k + 1 < n; ++k) add_obstacle_terms(sink, *pb.map, k, w_obs);
    // Via points: each attracts the nearest free pose, associated in path order.
    if (c.w_via > 0.0 && n > 2) {
      std::size_t from = 1;
      for (const auto& v : vias) {
        std::size_t best = from;
        double bd = std::numeric_limits<double>::infinity();
        for (std::size_t k = from; k + 1 < n; ++k) {
          const double d = std::hypot(band_.poses[k][0] - v.x(), band_.poses[k][1] - v.y());
          if (d < bd) bd = d, best = k;
        }
        from = best;
        sink.add(new ta::ViaPointCost({std::sqrt(c.w_via), v.x(), v.y()}), {band_.poses[best].data()});
      }
    }
    if (hook) hook->add_terms(sink, band_, 1, goal_yaw_fixed ? n - 2 : n - 1);

    const BandSolver::Result solved = solver->solve(c.inner_iterations);
    info.lm_iterations += solved.iterations;
    const double final_cost = solved.final_cost;
    info.final_cost = final_cost;
    bool finite = std::isfinite(final_cost);
    for (auto& p : band_.poses) {
      finite = finite && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
      p[2] = wrap_angle(p[2]);
    }
    for (double d : band_.dt) finite = finite && std::isfinite(d);
    if (!finite) {
      info.numerical_failure = true;
      band_ = {};
      return info;
    }
  }
  return info;
}

}  // namespace capbench
