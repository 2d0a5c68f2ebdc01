#pragma once
#include <ceres/cost_function.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <vector>

namespace capbench {

// A cost function that keeps its last evaluation and returns it when the parameters
// and the requested Jacobians repeat: the same numbers without evaluating again. Ceres'
// bounded trust-region LM repeats many evaluations (40 % of the calls in CAP's cycle),
// which pays for an expensive term (the Uneven-like planner's numeric-diff terrain
// hinge: its cycle 22 -> 18 ms) but not for cheap analytic ones (the copies cost about
// what they save). Not thread-safe: the planners run their solvers single-threaded.
class LastEvaluation final : public ceres::CostFunction {
 public:
  explicit LastEvaluation(ceres::CostFunction* inner) : inner_(inner) {
    *mutable_parameter_block_sizes() = inner->parameter_block_sizes();
    set_num_residuals(inner->num_residuals());
    std::size_t np = 0;
    for (const int sz : parameter_block_sizes()) np += static_cast<std::size_t>(sz);
    params_.assign(np, 0.0);
    residuals_.assign(static_cast<std::size_t>(num_residuals()), 0.0);
    jac_.assign(np * static_cast<std::size_t>(num_residuals()), 0.0);
    have_.assign(parameter_block_sizes().size(), 0);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const auto& sizes = parameter_block_sizes();
    const std::size_t m = static_cast<std::size_t>(num_residuals());
    bool hit = valid_;
    for (std::size_t b = 0, off = 0; hit && b < sizes.size(); off += static_cast<std::size_t>(sizes[b]), ++b) {
      hit = std::equal(parameters[b], parameters[b] + sizes[b], params_.begin() + static_cast<std::ptrdiff_t>(off)) &&
            (!jacobians || !jacobians[b] || have_[b]);
    }
    if (!hit) {
      double* jac[8];
      if (sizes.size() > 8) return inner_->Evaluate(parameters, residuals, jacobians);
      for (std::size_t b = 0, off = 0; b < sizes.size(); off += static_cast<std::size_t>(sizes[b]), ++b) {
        std::copy(parameters[b], parameters[b] + sizes[b], params_.begin() + static_cast<std::ptrdiff_t>(off));
        const bool want = jacobians && jacobians[b];
        jac[b] = want ? jac_.data() + off * m : nullptr;
        have_[b] = want ? 1 : 0;
      }
      valid_ = false;
      if (!inner_->Evaluate(parameters, residuals_.data(), jacobians ? jac : nullptr)) return false;
      valid_ = true;
    }
    std::copy(residuals_.begin(), residuals_.end(), residuals);
    if (jacobians) {
      for (std::size_t b = 0, off = 0; b < sizes.size(); off += static_cast<std::size_t>(sizes[b]), ++b)
        if (jacobians[b]) std::copy_n(jac_.data() + off * m, static_cast<std::size_t>(sizes[b]) * m, jacobians[b]);
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  mutable bool valid_ = false;
  mutable std::vector<double> params_, residuals_, jac_;  // jac_: block b's rows at offset(b) * m
  mutable std::vector<unsigned char> have_;
};

}  // namespace capbench
