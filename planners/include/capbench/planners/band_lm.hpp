#pragma once
// Levenberg-Marquardt for the timed elastic band's sparse least-squares problem,
// min 1/2 sum_i |r_i(x)|^2, with the step rule of Ceres' trust-region LM (the project's
// default solver) but without its general sparse machinery:
//   - step (J^T J + D / radius) delta = -J^T r with D = diag(J^T J) clamped to
//     [1e-6, 1e32] (Marquardt's scaling, which is what Ceres' Jacobi scaling amounts
//     to), solved by a banded Cholesky factorisation: the band's J^T J is banded when
//     its blocks are registered in band order (half bandwidth 10 for pose, dt, ...);
//   - lower bounds (the band's time gaps) by projection, and along the projected step an
//     Armijo backtracking search with cubic interpolation (sufficient decrease 1e-4,
//     contraction 1e-3 .. 0.6, at most 20 trials), as Ceres runs for bounded problems;
//   - gain ratio rho against the model decrease of the full step; rho > 1e-3 accepts
//     and sets radius /= max(1/3, 1 - (2 rho - 1)^3), otherwise radius /= f, f *= 2;
//   - `max_iterations` counts every iteration, successful or not, as Ceres'
//     max_num_iterations does; function tolerance 1e-6, parameter tolerance 1e-8.
// It is not a copy of Ceres' code, and plans differ from Ceres' at rounding level
// (which the closed loop amplifies), not in kind (results/NOTES.md).
//
// step_rule = kG2o instead takes the step rule of g2o's OptimizationAlgorithmLevenberg
// (teb_local_planner's solver): lambda_0 = tau * max diag(J^T J) (tau 1e-5) at the start
// of solve(); the step (J^T J + lambda I) delta = -J^T r, no line search; the gain ratio
// rho = (chi2 - chi2_new) / (delta . (lambda delta - J^T r) + 1e-3) with chi2 = 2 cost
// (g2o's sum e^T Omega e); rho > 0 accepts and sets lambda *= max(1/3, min(2/3,
// 1 - (2 rho - 1)^3)), nu = 2; otherwise lambda *= nu, nu *= 2, and the iteration tries
// again, up to `g2o_max_trials` steps. So `max_iterations` counts iterations that each end
// in an accepted step (or give up); an iteration that used all its trials, or whose
// rho is exactly 0, ends the solve, and there are no tolerances. The time gaps' lower
// bounds (g2o has none) are kept by projecting the step.
//
// Terms are ceres::CostFunction objects (the same analytic, AutoDiff and NumericDiff
// terms Ceres gets); parameters are evaluated in place, where the caller keeps them.
// CAP's default solver (cap.solver = band_lm); the TEB and Uneven-like baselines keep
// ceres::Solve unless teb.solver / uneven.solver = band_lm (see teb_core.hpp).
#include <Eigen/Core>
#include <initializer_list>
#include <memory>
#include <unordered_map>
#include <vector>

namespace ceres {
class CostFunction;
}

namespace capbench {

// Where TebCore and its hooks put their residual blocks, whichever solver runs.
class TermSink {
 public:
  virtual ~TermSink() = default;
  // Takes ownership of `cost`; `blocks` are registered parameter blocks, in the order
  // of cost->parameter_block_sizes().
  virtual void add(ceres::CostFunction* cost, std::initializer_list<double*> blocks) = 0;
};

// Which LM step rule BandLm::solve follows (see the header comment).
enum class LmStepRule { kCeres, kG2o };

// The interpolation of the kCeres rule's backtracking search (Ceres'
// line_search_interpolation_type). kCubic (default, Ceres' default): each trial point is
// evaluated with its Jacobians, for the slope at both ends. kQuadratic: trial points are
// evaluated for their cost alone and the next step is the minimiser of the quadratic
// through phi(0), phi'(0) and phi(alpha); the accepted point is then evaluated once with
// its Jacobians.
enum class LmLineSearch { kCubic, kQuadratic };

struct BandLmOptions {
  LmStepRule step_rule = LmStepRule::kCeres;
  int max_iterations = 5;               // iterations, successful or not (Ceres' max_num_iterations)
  double initial_radius = 1e4;          // trust region radius: damping D / radius (Ceres' default)
  double min_relative_decrease = 1e-3;  // rho above this accepts a step
  double function_tolerance = 1e-6;     // stop when |cost change| is below this fraction of the cost
  double gradient_tolerance = 1e-10;    // stop when max |J^T r| (free variables) is below this
  // An accepted line-search point takes J^T J from the Jacobians the search evaluated
  // there instead of evaluating again: the same numbers, one evaluation fewer per
  // accepted step. false evaluates again (kept so that a test can compare the two).
  bool reuse_search_jacobians = true;
  LmLineSearch line_search = LmLineSearch::kCubic;
  // kG2o only (the Ceres-rule fields above, but max_iterations, do not apply to it).
  double g2o_tau = 1e-5;     // lambda_0 = tau * max diag(J^T J)
  int g2o_max_trials = 10;   // steps tried per iteration (g2o's maxTrialsAfterFailure)
};

struct BandLmSummary {
  int iterations = 0;   // accepted steps
  int evaluations = 0;  // cost evaluations, with or without Jacobians
  double initial_cost = 0.0, final_cost = 0.0;
  double lambda = 0.0;  // kG2o: the damping at the end (after the last update of it)
  int trials = 0;       // kG2o: steps tried, accepted or not
  // False when the cost or a Jacobian at an accepted point was not finite (or a cost
  // function failed there): the parameters are then not to be trusted.
  bool ok = true;
};

class BandLm final : public TermSink {
 public:
  BandLm();
  ~BandLm() override;
  BandLm(const BandLm&) = delete;
  BandLm& operator=(const BandLm&) = delete;

  // Parameter blocks, each `size` doubles at `p`; register them in an order that keeps
  // J^T J banded (the band: pose k, then dt k).
  void add_block(double* p, int size);
  // Holds element `element` of block p constant (element -1: the whole block).
  void set_constant(double* p, int element = -1);
  void set_lower_bound(double* p, int element, double lower);
  void add(ceres::CostFunction* cost, std::initializer_list<double*> blocks) override;

  BandLmSummary solve(const BandLmOptions& options);

  std::size_t num_residual_blocks() const { return residuals_.size(); }
  int num_free_variables() const { return static_cast<int>(var_ptr_.size()); }

 private:
  static constexpr int kMaxBlockSize = 4;
  struct Block {
    double* p;
    int size;
    bool fixed[kMaxBlockSize];
    double lower[kMaxBlockSize];
    int var[kMaxBlockSize];  // variable index per element, -1 constant
  };
  static constexpr int kMaxBlocksPerResidual = 8;
  // A residual's index lists live in the solver's pools (locals_, vars_, slots_), not in
  // vectors of its own: a band's few hundred residuals then cost no allocation each.
  struct Residual {
    std::unique_ptr<ceres::CostFunction> cost;
    int blocks[kMaxBlocksPerResidual];  // indices into blocks_
    int num_blocks = 0;
    int num_residuals = 0;
    std::size_t var_off = 0, num_vars = 0;  // its free variables at locals_/vars_[var_off...]
    std::size_t slot_off = 0;               // its H slots at slots_[slot_off...]
    std::size_t joff = 0;                   // its restricted Jacobian in jstore_
  };

  void index_variables();
  void build_pattern();
  // Cost at the parameters in place; with `jacobians`, also H = J^T J (lower) and g = J^T r.
  // With `grad`, only the gradient (into *grad), no H.
  bool evaluate(bool jacobians, double* cost, Eigen::VectorXd* grad = nullptr);
  void accumulate_h(const Residual& r, const double* local);  // H += J_r^T J_r (column-major)
  void assemble_h_from_store();                               // H from jstore_
  void read_x(Eigen::VectorXd* x) const;
  void write_x(const Eigen::VectorXd& x);
  double model_decrease(const Eigen::VectorXd& step) const;  // -(g.s + s.H.s / 2)
  // solve() with step_rule kG2o, after the first evaluation (H, g and `cost` at x_).
  void solve_g2o(const BandLmOptions& o, double cost, BandLmSummary* sum);
  std::size_t slot(int row, int col) const {                 // row >= col
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(bw_ + 1) +
           static_cast<std::size_t>(col - row + bw_);
  }

 public:
  // The banded Cholesky factorisation A = L L^T in place (band storage as h_) and the
  // solve of A x = b with it; false when A is not positive definite. Exposed for tests.
  static bool band_cholesky(int n, int bw, std::vector<double>* a);
  static void band_solve(int n, int bw, const std::vector<double>& l, Eigen::VectorXd* b);

 private:
  std::vector<Block> blocks_;
  std::unordered_map<const double*, int> block_of_;
  std::vector<Residual> residuals_;
  std::vector<int> locals_;  // per residual: (block slot, element) of each free variable, flattened
  std::vector<int> vars_;    // per residual: the free variables' indices, same order
  std::vector<int> slots_;   // per residual: H value slots of the lower-triangle pairs (a >= b in vars order)
  std::vector<double> lower_;     // per free variable (-inf: none)
  std::vector<double*> var_ptr_;  // where each free variable lives
  Eigen::VectorXd x_, g_;
  // J^T J as a symmetric band: row i holds columns i - bw .. i at h_[i * (bw + 1) + j - i + bw].
  int bw_ = 0;
  std::vector<double> h_, chol_;
  std::vector<double> rbuf_, jbuf_;  // per-residual scratch
  std::vector<double> jstore_;       // the last gradient evaluation's restricted Jacobians
};

}  // namespace capbench
