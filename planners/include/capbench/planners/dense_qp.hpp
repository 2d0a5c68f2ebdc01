#pragma once
// A small dense convex QP solved exactly by a primal active-set method (Nocedal and
// Wright, Numerical Optimization, 2nd ed., Algorithm 16.3):
//
//   minimise 1/2 x' H x + g' x   subject to   C x <= d,
//
// H symmetric positive definite (n up to a few dozen), rows of C any. Each iteration
// solves the equality-constrained problem on the working set in range-space form with
// H's Cholesky factor computed once; a step is cut at the first blocking constraint
// (which joins the working set), and at a stationary point the constraint with the most
// negative multiplier leaves it. The start must be feasible; it need not be a vertex.
// Ties are broken by the lowest row index, so a solve repeats bitwise. Written for the
// tracker's MPC (20 inputs, box and rate bounds: mpc_tracker.hpp).
#include <Eigen/Core>
#include <vector>

namespace capbench {

struct DenseQpResult {
  Eigen::VectorXd x;
  Eigen::VectorXd lambda;     // one multiplier per row of C (0 off the working set)
  std::vector<int> active;    // the final working set, rows of C
  int iterations = 0;
  bool converged = false;     // false: the iteration cap was reached (x is feasible)
  double objective = 0.0;     // 1/2 x' H x + g' x
};

// `x0` must satisfy C x0 <= d (the caller's duty: the solve keeps feasibility, it does
// not restore it). `max_iterations` caps the active-set changes. `initial_active` (a
// warm start: the last solve's working set) seeds the working set with those rows
// that are active at x0 (slack <= 1e-12) and independent of the rows before them.
DenseQpResult solve_dense_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                             const Eigen::VectorXd& d, const Eigen::VectorXd& x0, int max_iterations = 200,
                             const std::vector<int>& initial_active = {});

}  // namespace capbench
