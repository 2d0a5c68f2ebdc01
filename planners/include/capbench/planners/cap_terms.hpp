#pragma once
// CAP's terms that need the ground normal field (the heading term f_theta is
// teb_terms::CapsizeTerm). Includes Ceres: for the planner's sources and its tests.
#include <ceres/sized_cost_function.h>

#include "capbench/planners/ground_normal_field.hpp"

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

}  // namespace capbench
