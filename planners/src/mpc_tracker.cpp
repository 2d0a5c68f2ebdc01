#include "capbench/planners/mpc_tracker.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "capbench/planners/dense_qp.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {

void MpcConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double kBig = 1e9;  // weights: any finite, non-negative value
  v.choice("limits", limits, {"planner", "own"},
           settings::described("planner: v_max, v_min, omega_max, accel_max are the planner's limits; own: as set"));
  v.integer("horizon", horizon, closed("", 1, 200, "prediction steps N"));
  v.number("dt", dt, above("s", 0, 10, "prediction step T"));
  v.number("q_xy", q_xy, closed("1/m^2", 0, kBig, "weight of the position error"));
  v.number("q_yaw", q_yaw, closed("1/rad^2", 0, kBig, "weight of the heading error"));
  // R > 0 keeps the least-squares problem well posed where the reference stands still.
  v.number("r_v", r_v, above("s^2/m^2", 0, kBig, "weight of the speed deviation"));
  v.number("r_omega", r_omega, above("s^2/rad^2", 0, kBig, "weight of the yaw-rate deviation"));
  v.number("v_min", v_min, closed("m/s", -50, 0, "slowest (most negative) speed command: reverse allowed"));
  v.number("v_max", v_max, above("m/s", 0, 50, "fastest speed command"));
  v.number("omega_max", omega_max, above("rad/s", 0, 50, "|yaw rate| bound"));
  v.number("accel_max", accel_max, above("m/s^2", 0, 100, "|dv/dt| bound"));
  v.number("yaw_accel_max", yaw_accel_max, above("rad/s^2", 0, 200, "|domega/dt| bound"));
  v.number("rate_weight", rate_weight, closed("", 0, kBig, "weight of the rate hinge beyond the first step"));
  v.integer("max_iterations", max_iterations, closed("", 1, 1000, "Ceres iterations per solve"));
  v.choice("solver", solver, {"ceres", "qp"},
           settings::described("ceres: LM with box bounds and a rate hinge; qp: the exact QP, rate bounds as "
                               "constraints (active set)"));
}

void MpcConfig::take_limits(const MotionLimits& l) {
  if (limits != "planner") return;
  v_max = l.v_max;
  v_min = -l.v_max_backwards;
  omega_max = l.omega_max;
  accel_max = l.a_max;
}

void MpcConfig::validate(const std::string& file, const std::string& prefix) const {
  settings::validate(settings::of(*this), file, prefix + ".");
}

MpcReference sample_reference(const TimedTrajectory& traj, double t0, const MpcConfig& cfg) {
  assert(!traj.empty());
  MpcReference r;
  const int n = cfg.horizon;
  r.poses.reserve(n + 1);
  for (int k = 0; k <= n; ++k) r.poses.push_back(traj.at_time(t0 + k * cfg.dt));
  for (int k = 0; k < n; ++k) {
    const Pose2& a = r.poses[k];
    const Pose2& b = r.poses[k + 1];
    // Projected on the heading, so that a reference that backs up asks for v < 0.
    r.v.push_back(((b.x - a.x) * std::cos(a.yaw) + (b.y - a.y) * std::sin(a.yaw)) / cfg.dt);
    r.omega.push_back(wrap_angle(b.yaw - a.yaw) / cfg.dt);
  }
  return r;
}

MpcResiduals::MpcResiduals(const MpcConfig& cfg, const MpcReference& ref, const Pose2& pose)
    : n_(cfg.horizon), cfg_(cfg), ref_(ref) {
  assert(static_cast<int>(ref.poses.size()) == n_ + 1 && static_cast<int>(ref.v.size()) == n_);
  const Pose2& r0 = ref.poses.front();
  e0_ = {pose.x - r0.x, pose.y - r0.y, wrap_angle(pose.yaw - r0.yaw)};
}

std::vector<double> MpcResiduals::predicted_errors(const double* u) const {
  std::vector<double> out(3 * n_);
  double e[3] = {e0_[0], e0_[1], e0_[2]};
  const double T = cfg_.dt;
  for (int k = 0; k < n_; ++k) {
    const double c = std::cos(ref_.poses[k].yaw), s = std::sin(ref_.poses[k].yaw);
    const double vr = ref_.v[k];
    const double dv = u[2 * k] - vr, dw = u[2 * k + 1] - ref_.omega[k];
    const double ex = e[0] - vr * s * T * e[2] + c * T * dv;
    const double ey = e[1] + vr * c * T * e[2] + s * T * dv;
    const double eth = e[2] + T * dw;
    e[0] = ex, e[1] = ey, e[2] = eth;
    out[3 * k] = ex, out[3 * k + 1] = ey, out[3 * k + 2] = eth;
  }
  return out;
}

void MpcResiduals::evaluate(const double* u, double* res, double* jac) const {
  const int np = num_parameters();
  const int nr = num_residuals();
  const double T = cfg_.dt;
  const double sq_xy = std::sqrt(cfg_.q_xy), sq_yaw = std::sqrt(cfg_.q_yaw);
  const double sr_v = std::sqrt(cfg_.r_v), sr_w = std::sqrt(cfg_.r_omega);
  const double sw = std::sqrt(cfg_.rate_weight);
  if (jac) std::fill(jac, jac + static_cast<std::size_t>(nr) * np, 0.0);

  // Forward recursion of the error and of its sensitivity de/du (3 x np).
  double e[3] = {e0_[0], e0_[1], e0_[2]};
  std::vector<double> de(3 * static_cast<std::size_t>(np), 0.0), de_next(de.size());
  for (int k = 0; k < n_; ++k) {
    const double c = std::cos(ref_.poses[k].yaw), s = std::sin(ref_.poses[k].yaw);
    const double vr = ref_.v[k];
    const double a02 = -vr * s * T, a12 = vr * c * T;
    const double dv = u[2 * k] - vr, dw = u[2 * k + 1] - ref_.omega[k];
    const double ex = e[0] + a02 * e[2] + c * T * dv;
    const double ey = e[1] + a12 * e[2] + s * T * dv;
    const double eth = e[2] + T * dw;
    e[0] = ex, e[1] = ey, e[2] = eth;
    res[3 * k] = sq_xy * ex;
    res[3 * k + 1] = sq_xy * ey;
    res[3 * k + 2] = sq_yaw * eth;
    if (jac) {
      for (int j = 0; j < np; ++j) {
        de_next[j] = de[j] + a02 * de[2 * np + j];
        de_next[np + j] = de[np + j] + a12 * de[2 * np + j];
        de_next[2 * np + j] = de[2 * np + j];
      }
      de_next[2 * k] += c * T;
      de_next[np + 2 * k] += s * T;
      de_next[2 * np + 2 * k + 1] += T;
      de.swap(de_next);
      for (int j = 0; j < np; ++j) {
        jac[(3 * k) * np + j] = sq_xy * de[j];
        jac[(3 * k + 1) * np + j] = sq_xy * de[np + j];
        jac[(3 * k + 2) * np + j] = sq_yaw * de[2 * np + j];
      }
    }
  }

  const int r0 = 3 * n_;
  for (int k = 0; k < n_; ++k) {
    res[r0 + 2 * k] = sr_v * (u[2 * k] - ref_.v[k]);
    res[r0 + 2 * k + 1] = sr_w * (u[2 * k + 1] - ref_.omega[k]);
    if (jac) {
      jac[(r0 + 2 * k) * np + 2 * k] = sr_v;
      jac[(r0 + 2 * k + 1) * np + 2 * k + 1] = sr_w;
    }
  }

  // Rate hinge between consecutive steps: zero inside the bound, linear beyond it.
  const int r1 = 5 * n_;
  const double limit[2] = {cfg_.accel_max * T, cfg_.yaw_accel_max * T};
  for (int k = 1; k < n_; ++k) {
    for (int c = 0; c < 2; ++c) {
      const double d = u[2 * k + c] - u[2 * (k - 1) + c];
      const double excess = std::abs(d) - limit[c];
      const int row = r1 + 2 * (k - 1) + c;
      res[row] = excess > 0 ? sw * excess : 0.0;
      if (jac && excess > 0) {
        const double g = d > 0 ? sw : -sw;
        jac[row * np + 2 * k + c] = g;
        jac[row * np + 2 * (k - 1) + c] = -g;
      }
    }
  }
}

namespace {

class MpcCostFunction : public ceres::CostFunction {
 public:
  explicit MpcCostFunction(const MpcResiduals& r) : r_(r) {
    set_num_residuals(r.num_residuals());
    mutable_parameter_block_sizes()->push_back(r.num_parameters());
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    r_.evaluate(parameters[0], residuals, jacobians ? jacobians[0] : nullptr);
    return true;
  }

 private:
  const MpcResiduals& r_;
};

}  // namespace

MpcTracker::MpcTracker(const MpcConfig& cfg) : cfg_(cfg) { cfg_.validate(); }

MpcCommand MpcTracker::compute(const Pose2& pose, const TimedTrajectory& traj, double t_ref, double prev_v,
                               double prev_omega, double dt_since_last) {
  MpcCommand out;
  if (traj.empty()) {
    out.message = "empty reference trajectory";
    return out;
  }
  const int n = cfg_.horizon;
  const MpcReference ref = sample_reference(traj, t_ref, cfg_);
  const MpcResiduals residuals(cfg_, ref, pose);

  // Box of inputs reachable from the previous command at each step under the rate
  // bounds, intersected with the speed bounds. For u(0) this is the exact feasible set.
  std::vector<double> lo(2 * n), hi(2 * n);
  for (int k = 0; k < n; ++k) {
    const double t = std::max(0.0, dt_since_last) + k * cfg_.dt;
    lo[2 * k] = std::max(cfg_.v_min, prev_v - cfg_.accel_max * t);
    hi[2 * k] = std::min(cfg_.v_max, prev_v + cfg_.accel_max * t);
    lo[2 * k + 1] = std::max(-cfg_.omega_max, prev_omega - cfg_.yaw_accel_max * t);
    hi[2 * k + 1] = std::min(cfg_.omega_max, prev_omega + cfg_.yaw_accel_max * t);
    // A previous command outside the speed bounds (a changed config) leaves an empty
    // box: pin the input to the nearest bound instead.
    for (int c = 0; c < 2; ++c) lo[2 * k + c] = std::min(lo[2 * k + c], hi[2 * k + c]);
  }

  std::vector<double> u(2 * n);
  const bool solved = cfg_.solver == "qp" ? solve_qp(ref, pose, lo, hi, prev_v, prev_omega, u, out)
                                          : solve_ceres(residuals, ref, lo, hi, u, out);
  if (!solved) {
    warm_.clear();
    warm_active_.clear();
    return out;
  }
  warm_ = u;
  out.inputs = u;
  out.v = std::clamp(u[0], lo[0], hi[0]);
  out.omega = std::clamp(u[1], lo[1], hi[1]);
  out.ok = true;
  return out;
}

bool MpcTracker::solve_ceres(const MpcResiduals& residuals, const MpcReference& ref, const std::vector<double>& lo,
                             const std::vector<double>& hi, std::vector<double>& u, MpcCommand& out) {
  const int n = cfg_.horizon;
  const bool warm = static_cast<int>(warm_.size()) == 2 * n;
  for (int k = 0; k < n; ++k) {
    u[2 * k] = warm ? warm_[2 * k] : ref.v[k];
    u[2 * k + 1] = warm ? warm_[2 * k + 1] : ref.omega[k];
  }
  for (int j = 0; j < 2 * n; ++j) u[j] = std::clamp(u[j], lo[j], hi[j]);

  ceres::Problem::Options popt;
  popt.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  MpcCostFunction cost(residuals);
  problem.AddResidualBlock(&cost, nullptr, u.data());
  for (int j = 0; j < 2 * n; ++j) {
    problem.SetParameterLowerBound(u.data(), j, lo[j]);
    problem.SetParameterUpperBound(u.data(), j, hi[j]);
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = cfg_.max_iterations;
  opt.num_threads = 1;
  opt.logging_type = ceres::SILENT;
  opt.minimizer_progress_to_stdout = false;
  opt.function_tolerance = 1e-10;
  opt.gradient_tolerance = 1e-12;
  opt.parameter_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);

  out.iterations = static_cast<int>(summary.iterations.size());
  out.cost = summary.final_cost;
  const bool finite = std::all_of(u.begin(), u.end(), [](double x) { return std::isfinite(x); });
  if (!summary.IsSolutionUsable() || !finite) {
    out.message = !finite ? "non-finite MPC input" : "MPC solve failed: " + summary.message;
    return false;
  }
  return true;
}

bool MpcTracker::solve_qp(const MpcReference& ref, const Pose2& pose, const std::vector<double>& lo,
                          const std::vector<double>& hi, double prev_v, double prev_omega, std::vector<double>& u,
                          MpcCommand& out) {
  const int n = cfg_.horizon, np = 2 * n;
  // The residuals are linear in u once the hinge is off: r(u) = J u + r0, so the cost
  // 1/2 |r|^2 is 1/2 u' H u + g' u + 1/2 |r0|^2 with H = J'J, g = J' r0.
  MpcConfig lin = cfg_;
  lin.rate_weight = 0.0;
  const MpcResiduals plain(lin, ref, pose);
  const int nr = plain.num_residuals();
  std::vector<double> zero(static_cast<std::size_t>(np), 0.0), r0(static_cast<std::size_t>(nr)),
      jac(static_cast<std::size_t>(nr) * np);
  plain.evaluate(zero.data(), r0.data(), jac.data());
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jac.data(), nr, np);
  const Eigen::Map<const Eigen::VectorXd> rv(r0.data(), nr);
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::VectorXd g = J.transpose() * rv;

  // C u <= d: the boxes (upper, then lower, per input), then the rate bounds between
  // consecutive steps in both directions.
  const int rows = 2 * np + 4 * (n - 1);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(rows, np);
  Eigen::VectorXd d(rows);
  for (int j = 0; j < np; ++j) {
    C(2 * j, j) = 1.0;
    d(2 * j) = hi[static_cast<std::size_t>(j)];
    C(2 * j + 1, j) = -1.0;
    d(2 * j + 1) = -lo[static_cast<std::size_t>(j)];
  }
  const double limit[2] = {cfg_.accel_max * cfg_.dt, cfg_.yaw_accel_max * cfg_.dt};
  for (int k = 1, r = 2 * np; k < n; ++k)
    for (int c = 0; c < 2; ++c, r += 2) {
      C(r, 2 * k + c) = 1.0, C(r, 2 * (k - 1) + c) = -1.0, d(r) = limit[c];
      C(r + 1, 2 * k + c) = -1.0, C(r + 1, 2 * (k - 1) + c) = 1.0, d(r + 1) = limit[c];
    }

  // A feasible start: the last solution if it still is one, else the previous command
  // held over the horizon (inside every step's box and rate bound).
  Eigen::VectorXd x0(np);
  bool warm = static_cast<int>(warm_.size()) == np;
  if (warm) {
    for (int j = 0; j < np; ++j) x0(j) = warm_[static_cast<std::size_t>(j)];
    warm = ((C * x0 - d).array() <= 1e-12).all();
  }
  if (!warm)
    for (int k = 0; k < n; ++k) {
      x0(2 * k) = std::clamp(std::clamp(prev_v, cfg_.v_min, cfg_.v_max), lo[2 * k], hi[2 * k]);
      x0(2 * k + 1) = std::clamp(std::clamp(prev_omega, -cfg_.omega_max, cfg_.omega_max), lo[2 * k + 1], hi[2 * k + 1]);
    }
  const DenseQpResult qp = solve_dense_qp(H, g, C, d, x0, 10 * np, warm ? warm_active_ : std::vector<int>{});
  warm_active_ = qp.active;
  out.iterations = qp.iterations;
  out.cost = qp.objective + 0.5 * rv.squaredNorm();
  const bool finite = qp.x.allFinite();
  if (!finite) {
    out.message = "non-finite MPC input";
    return false;
  }
  for (int j = 0; j < np; ++j) u[static_cast<std::size_t>(j)] = qp.x(j);
  return true;
}

}  // namespace capbench
