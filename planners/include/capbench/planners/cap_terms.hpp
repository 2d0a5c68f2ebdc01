#pragma once
// CAP's terms that need the ground normal field (the heading term f_theta is
// teb_terms::CapsizeTerm). Includes Ceres: for the planner's sources and its tests.
#include <ceres/sized_cost_function.h>

#include "capbench/planners/ground_normal_field.hpp"
#include "capbench/planners/teb_terms.hpp"

namespace capbench {

// The tilt-excess residual s * max(0, xi(x, y) - xi_none) of one pose [x, y, yaw],
// xi from the ground normal field, with its Jacobian by central differences.
class TiltExcessCost final : public ceres::SizedCostFunction<1, 3> {
 public:
  TiltExcessCost(const GroundNormalField& field, double xi_none, double s)
      : field_(field), xi_none_(xi_none), s_(s), step_(0.5 * field.geometry().resolution) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  double tilt(double x, double y) const;

 private:
  const GroundNormalField& field_;
  double xi_none_, s_, step_;
  // The last evaluation (not thread-safe: one cost function per residual block, and
  // the planner's solver is single-threaded).
  mutable bool memo_valid_ = false, memo_has_j_ = false;
  mutable double memo_x_ = 0, memo_y_ = 0, memo_r_ = 0, memo_j_[2] = {0, 0};
};

// Segment terms. The band's poses lie 0.2-0.5 m apart, and terms evaluated only at
// the poses let LM slide the poses off a steep patch while the segment between two
// of them runs straight across it (seen on hilliness: a 1.6 m segment over a 38 deg
// rise, which the robot then drove and tipped on). These evaluate the same terms at
// the midpoint of each segment a -> b, heading the mean of the two headings.

// Tilt excess at the midpoint of a -> b; each pose gets half of the midpoint's gradient.
class SegmentTiltExcessCost final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  SegmentTiltExcessCost(const GroundNormalField& field, double xi_none, double s) : point_(field, xi_none, s) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  TiltExcessCost point_;
};

// f_theta at the midpoint: sqrt(w) * wrap(mean heading - theta_c), theta_c of the
// midpoint held fixed during LM, plus the constant none residual (CapsizeTerm's form).
struct SegmentCapsizeTerm {
  double sw, theta_c, s_none;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const T mid = a[2] + T(0.5) * teb_terms::wrap(b[2] - a[2]);
    r[0] = T(sw) * teb_terms::wrap(mid - T(theta_c));
    r[1] = T(s_none);
    return true;
  }
};

}  // namespace capbench
