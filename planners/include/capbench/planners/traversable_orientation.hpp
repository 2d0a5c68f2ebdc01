#pragma once
// Traversable orientation (Eq. 2-8 of the paper), generalised to any w x l contact
// rectangle.
//
// With tilt xi between gravity and the reversed ground normal, the gravity line
// through the CoM meets the contact plane at O_g, at distance L = h tan(xi) from the
// rectangle's centre, pointing downhill. In the body frame (x along the heading) at a
// heading phi measured from the uphill gradient direction, O_g = -L (cos phi, sin phi).
// The robot is statically stable iff O_g lies strictly inside the rectangle:
//     |L cos phi| < l/2  and  |L sin phi| < w/2.
// Solving for phi in [-pi, pi] gives the intervals: with a = acos(min(1, l/2L)) and
// b = asin(min(1, w/2L)), a heading is traversable iff a < |phi| < pi - a (sideways
// enough) and (|phi| < b or |phi| > pi - b) (not too sideways). For w < l (the paper's
// body) this is exactly Eq. 8's four regimes; for w > l (the Scout's contacts) the
// regime l/2 <= L < w/2 excludes the fall line both ways instead of the cross-slope.
// Intervals are open; H is the paper's Heaviside product, 1 inside and 0 outside.
//
// tip_margin [rad] (an addition to the paper, 0 = Eq. 8 exactly): a heading counts as
// traversable only if it would stay so on ground tilted tip_margin more, i.e. L is
// taken as h tan(xi + tip_margin). Eq. 8 is the static limit; a robot driving at
// speed over bumps tips before it, so a planner wants a margin of stability.
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "capbench/planners/robot_model.hpp"

namespace capbench {

class TraversableOrientation {
 public:
  // ground_normal: unit normal of the contact plane (z > 0) in the world frame.
  TraversableOrientation(const Eigen::Vector3d& ground_normal, const RobotModel& model, double tip_margin = 0.0);

  double tilt() const { return xi_; }                          // xi [rad]
  double L() const { return L_; }                              // [m]
  double gradient_direction() const { return grad_yaw_; }      // world yaw [rad] of steepest ascent (0 on flat ground)
  // Traversable world-yaw intervals (lo, hi) with lo < hi, lo in (-pi, pi], hi possibly
  // beyond pi (the interval wraps); empty when none, one (-pi, pi) when all.
  const std::vector<std::pair<double, double>>& intervals() const { return intervals_; }
  bool traversable(double yaw) const;
  double H(double yaw) const { return traversable(yaw) ? 1.0 : 0.0; }  // Eq. 8 generalised
  bool all_traversable() const { return all_; }
  bool none_traversable() const { return none_; }
  // Centre of the traversable interval nearest to `yaw` (world yaw, wrapped); `yaw`
  // itself when all headings are traversable; the uphill-perpendicular heading nearest
  // to `yaw` when none is (the least bad: what a planner should point at).
  double theta_c(double yaw) const;

 private:
  double xi_ = 0.0, L_ = 0.0, grad_yaw_ = 0.0;
  double a_ = 0.0, b_ = 0.0;  // see the header comment
  double cos_xi_ = 1.0, corner_ = 0.0;
  bool along_ok_ = true, across_ok_ = true;  // L < l/2, L < w/2
  bool all_ = true, none_ = false;
  std::vector<std::pair<double, double>> intervals_;
};

}  // namespace capbench
