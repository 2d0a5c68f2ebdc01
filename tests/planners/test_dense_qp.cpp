// The dense active-set QP: a hand-computed problem with two active constraints, and
// random problems whose answers are certified by the KKT conditions (sufficient for a
// convex QP, so the optimum is checked independently of the method).
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "capbench/planners/dense_qp.hpp"
#include "capbench/worlds/rng.hpp"

namespace capbench {
namespace {

TEST(DenseQp, HandComputedOptimumWithTwoActiveConstraints) {
  // min (x - 2)^2 + (y - 1)^2  s.t.  x + y <= 2,  x <= 1.2:  the optimum (1.2, 0.8) with
  // multipliers 0.4 and 1.2 (-grad f = (1.6, 0.4) = 0.4 (1, 1) + 1.2 (1, 0)); the
  // objective without the constant 5 is 2.08 - 6.4 = -4.32.
  Eigen::MatrixXd H = 2.0 * Eigen::MatrixXd::Identity(2, 2);
  Eigen::VectorXd g(2);
  g << -4, -2;
  Eigen::MatrixXd C(3, 2);
  C << 1, 1, 1, 0, -1, 0;  // the last (x >= -5) stays inactive
  Eigen::VectorXd d(3);
  d << 2, 1.2, 5;
  const DenseQpResult r = solve_dense_qp(H, g, C, d, Eigen::VectorXd::Zero(2));
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.x(0), 1.2, 1e-14);
  EXPECT_NEAR(r.x(1), 0.8, 1e-14);
  EXPECT_NEAR(r.lambda(0), 0.4, 1e-13);
  EXPECT_NEAR(r.lambda(1), 1.2, 1e-13);
  EXPECT_EQ(r.lambda(2), 0.0);
  EXPECT_NEAR(r.objective, -4.32, 1e-13);
  // An unconstrained optimum inside the set is found in one step.
  d << 10, 10, 5;
  const DenseQpResult free = solve_dense_qp(H, g, C, d, Eigen::VectorXd::Zero(2));
  EXPECT_TRUE(free.converged);
  EXPECT_NEAR(free.x(0), 2.0, 1e-14);
  EXPECT_NEAR(free.x(1), 1.0, 1e-14);
  EXPECT_TRUE(free.active.empty());
}

TEST(DenseQp, RandomProblemsSatisfyTheKktConditions) {
  Rng rng(42);
  int with_active = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 19, m = 1 + (trial * 7) % 40;
    Eigen::MatrixXd M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = rng.uniform(-1, 1);
    const Eigen::MatrixXd H = M.transpose() * M + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd g(n);
    for (int i = 0; i < n; ++i) g(i) = rng.uniform(-5, 5);
    Eigen::MatrixXd C(m, n);
    Eigen::VectorXd d(m);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) C(i, j) = rng.uniform(-1, 1);
      d(i) = rng.uniform(0.0, 1.0);  // x = 0 is feasible
    }
    const DenseQpResult r = solve_dense_qp(H, g, C, d, Eigen::VectorXd::Zero(n));
    ASSERT_TRUE(r.converged) << trial;
    const Eigen::VectorXd slack = d - C * r.x;
    EXPECT_GE(slack.minCoeff(), -1e-10) << trial;                            // primal feasible
    EXPECT_GE(r.lambda.minCoeff(), 0.0) << trial;                            // dual feasible
    EXPECT_LT((H * r.x + g + C.transpose() * r.lambda).norm(), 1e-9) << trial;  // stationary
    EXPECT_LT(r.lambda.cwiseProduct(slack).cwiseAbs().maxCoeff(), 1e-10) << trial;  // complementary
    with_active += !r.active.empty();
    // Warm-started from its own answer and working set it stops at once, and from the
    // start with a stale working set (rows not active there are ignored) it reaches
    // the same optimum.
    const DenseQpResult again = solve_dense_qp(H, g, C, d, r.x, 200, r.active);
    EXPECT_LE(again.iterations, 1) << trial;
    EXPECT_LT((again.x - r.x).norm(), 1e-9) << trial;
    const DenseQpResult stale = solve_dense_qp(H, g, C, d, Eigen::VectorXd::Zero(n), 200, r.active);
    ASSERT_TRUE(stale.converged) << trial;
    EXPECT_LT((stale.x - r.x).norm(), 1e-8) << trial;
  }
  EXPECT_GT(with_active, 100);  // the constraints do bind
}

}  // namespace
}  // namespace capbench
