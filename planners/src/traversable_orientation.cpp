#include "capbench/planners/traversable_orientation.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "capbench/worlds/pose.hpp"

namespace capbench {

namespace {
constexpr double kPi = 3.14159265358979323846;

// World yaw difference from the uphill direction -> angle within the tilted plane
// (the yaw direction projected vertically onto the plane, as Eq. 9 does), and back.
double to_plane(double phi_w, double cos_xi) { return std::atan2(std::sin(phi_w) * cos_xi, std::cos(phi_w)); }
double to_world(double phi_p, double cos_xi) { return std::atan2(std::sin(phi_p), std::cos(phi_p) * cos_xi); }

// Shortest distance [rad] from angle a to the closed interval [lo, hi] (hi - lo < 2 pi).
double distance_to(double a, double lo, double hi) {
  const double d = wrap_angle(a - lo);
  const double width = hi - lo;
  const double dd = d < 0.0 ? d + 2.0 * kPi : d;  // in [0, 2 pi)
  if (dd <= width) return 0.0;
  return std::min(dd - width, 2.0 * kPi - dd);
}
}  // namespace

TraversableOrientation::TraversableOrientation(const Eigen::Vector3d& ground_normal, const RobotModel& m,
                                               double tip_margin) {
  assert(tip_margin >= 0.0 && tip_margin < 0.5 * kPi);
  const Eigen::Vector3d n = ground_normal.normalized();
  assert(n.z() > 0.0);
  // The angle between gravity -e_z and the reversed normal -n (Eq. 3 with the dot
  // product the paper means).
  xi_ = std::acos(std::clamp(n.z(), -1.0, 1.0));
  // The margin tilts the ground further for the static test only; the heading
  // projection below keeps the true tilt.
  L_ = m.h * std::tan(std::min(xi_ + tip_margin, 0.4999 * kPi));
  const double horiz = std::hypot(n.x(), n.y());
  grad_yaw_ = horiz > 0.0 ? std::atan2(-n.y(), -n.x()) : 0.0;
  cos_xi_ = std::cos(xi_);
  const bool along_ok = L_ < 0.5 * m.l;   // |L cos phi| < l/2 for every phi
  const bool across_ok = L_ < 0.5 * m.w;  // |L sin phi| < w/2 for every phi
  a_ = along_ok ? 0.0 : std::acos(0.5 * m.l / L_);
  b_ = across_ok ? 0.5 * kPi : std::asin(0.5 * m.w / L_);
  along_ok_ = along_ok;
  across_ok_ = across_ok;
  corner_ = std::atan2(m.w, m.l);
  all_ = along_ok && across_ok;
  none_ = !along_ok && !across_ok && a_ >= b_;

  // Intervals in the plane's angle phi_p, then mapped to world yaw.
  std::vector<std::pair<double, double>> in_plane;
  if (all_) {
    intervals_.push_back({-kPi, kPi});
    return;
  }
  if (none_) return;
  if (along_ok) {  // only too-sideways headings fail: around the fall line, both ways
    in_plane = {{-b_, b_}, {kPi - b_, kPi + b_}};
  } else if (across_ok) {  // only too-straight headings fail: around the cross-slope
    in_plane = {{a_, kPi - a_}, {-kPi + a_, -a_}};
  } else {
    in_plane = {{a_, b_}, {kPi - b_, kPi - a_}, {-kPi + a_, -kPi + b_}, {-b_, -a_}};
  }
  for (const auto& [lo, hi] : in_plane) {
    const double wlo = to_world(lo, cos_xi_);
    double whi = to_world(hi, cos_xi_);
    while (whi <= wlo) whi += 2.0 * kPi;
    const double lo_yaw = wrap_angle(wlo + grad_yaw_);
    intervals_.push_back({lo_yaw, lo_yaw + (whi - wlo)});
  }
}

bool TraversableOrientation::traversable(double yaw) const {
  if (all_) return true;
  if (none_) return false;
  const double phi = std::abs(to_plane(wrap_angle(yaw - grad_yaw_), cos_xi_));  // [0, pi]
  const bool along = along_ok_ || (phi > a_ && phi < kPi - a_);
  const bool across = across_ok_ || phi < b_ || phi > kPi - b_;
  return along && across;
}

double TraversableOrientation::theta_c(double yaw) const {
  if (all_) return wrap_angle(yaw);
  if (none_) {
    // The corner directions: where the excluded sectors close last as L grows, the
    // least bad headings.
    double best = 0.0, best_d = std::numeric_limits<double>::infinity();
    for (double c : {corner_, kPi - corner_, -corner_, -kPi + corner_}) {
      const double cy = wrap_angle(to_world(c, cos_xi_) + grad_yaw_);
      const double d = std::abs(wrap_angle(yaw - cy));
      if (d < best_d) best_d = d, best = cy;
    }
    return best;
  }
  double best = 0.0, best_d = std::numeric_limits<double>::infinity(), best_dc = best_d;
  for (const auto& [lo, hi] : intervals_) {
    const double c = wrap_angle(0.5 * (lo + hi));
    const double d = distance_to(yaw, lo, hi);
    const double dc = std::abs(wrap_angle(yaw - c));
    // Ties (a heading exactly between two intervals) go to the nearer centre, then to
    // the first interval, so the choice is deterministic.
    if (d < best_d - 1e-12 || (std::abs(d - best_d) <= 1e-12 && dc < best_dc - 1e-12)) {
      best = c, best_d = d, best_dc = dc;
    }
  }
  return best;
}

}  // namespace capbench
