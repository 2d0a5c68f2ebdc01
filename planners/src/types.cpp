#include "capbench/planners/types.hpp"

#include <algorithm>
#include <cmath>

namespace capbench {

std::string to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kNoSolution: return "no_solution";
    case PlanStatus::kInfeasibleStart: return "infeasible_start";
    case PlanStatus::kTimeout: return "timeout";
    case PlanStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

double TimedTrajectory::duration() const {
  double t = 0.0;
  for (double d : dt) t += d;
  return t;
}

namespace {
double polyline_length(const std::vector<Pose2>& p) {
  double l = 0.0;
  for (std::size_t k = 1; k < p.size(); ++k) l += std::hypot(p[k].x - p[k - 1].x, p[k].y - p[k - 1].y);
  return l;
}
}  // namespace

double TimedTrajectory::length() const { return polyline_length(poses); }
double GlobalPath::length() const { return polyline_length(poses); }

Pose2 TimedTrajectory::at_time(double t) const {
  if (poses.empty()) return {};
  if (t <= 0.0 || poses.size() == 1) return poses.front();
  for (std::size_t k = 0; k < dt.size(); ++k) {
    if (t <= dt[k] || k + 1 == dt.size()) {
      const double f = dt[k] > 0 ? std::clamp(t / dt[k], 0.0, 1.0) : 1.0;
      const Pose2& a = poses[k];
      const Pose2& b = poses[k + 1];
      return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), wrap_angle(a.yaw + f * wrap_angle(b.yaw - a.yaw))};
    }
    t -= dt[k];
  }
  return poses.back();
}

}  // namespace capbench
