// BandLm: the banded Cholesky against Eigen's dense factorisation, and the solver on
// small least-squares problems with known minima, bounds and constant elements.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "capbench/planners/band_lm.hpp"
#include "capbench/worlds/rng.hpp"

namespace capbench {
namespace {

TEST(BandLm, BandCholeskySolvesLikeEigenDense) {
  Rng rng(7);
  for (const auto& [n, bw] : std::vector<std::pair<int, int>>{{1, 0}, {5, 1}, {40, 10}, {33, 4}, {12, 11}}) {
    // A = B B^T + I with B banded (lower, bandwidth bw / 2): symmetric positive definite, banded.
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = std::max(0, i - bw / 2); j <= i; ++j) b(i, j) = rng.uniform(-1.0, 1.0);
    Eigen::MatrixXd a = b * b.transpose() + Eigen::MatrixXd::Identity(n, n);
    int real_bw = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < i; ++j)
        if (a(i, j) != 0.0) real_bw = std::max(real_bw, i - j);
    const int w = bw + 1;
    std::vector<double> band(static_cast<std::size_t>(n * w), 0.0);
    for (int i = 0; i < n; ++i)
      for (int j = std::max(0, i - bw); j <= i; ++j) band[static_cast<std::size_t>(i * w + j - i + bw)] = a(i, j);
    ASSERT_LE(real_bw, bw);
    ASSERT_TRUE(BandLm::band_cholesky(n, bw, &band));
    Eigen::VectorXd rhs(n);
    for (int i = 0; i < n; ++i) rhs[i] = rng.uniform(-2.0, 2.0);
    Eigen::VectorXd x = rhs;
    BandLm::band_solve(n, bw, band, &x);
    const Eigen::VectorXd ref = a.llt().solve(rhs);
    EXPECT_LT((x - ref).lpNorm<Eigen::Infinity>(), 1e-10 * (1.0 + ref.lpNorm<Eigen::Infinity>())) << n << " " << bw;
  }
  // Not positive definite: refused.
  std::vector<double> band = {1.0, 0.0, 2.0, 1.0};  // [[1, 2], [2, 1]], bandwidth 1
  EXPECT_FALSE(BandLm::band_cholesky(2, 1, &band));
}

// Rosenbrock as least squares: r = (10 (y - x^2), 1 - x), minimum 0 at (1, 1).
struct Rosenbrock {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = T(10.0) * (p[1] - p[0] * p[0]);
    r[1] = T(1.0) - p[0];
    return true;
  }
};

// With either line search interpolation (the quadratic one evaluates its trial points
// without Jacobians).
TEST(BandLm, SolvesRosenbrockFromTheClassicStart) {
  for (const LmLineSearch search : {LmLineSearch::kCubic, LmLineSearch::kQuadratic}) {
    SCOPED_TRACE(search == LmLineSearch::kCubic ? "cubic" : "quadratic");
    std::array<double, 2> p = {-1.2, 1.0};
    BandLm lm;
    lm.add_block(p.data(), 2);
    lm.add(new ceres::AutoDiffCostFunction<Rosenbrock, 2, 2>(new Rosenbrock), {p.data()});
    BandLmOptions o;
    o.max_iterations = 100;
    o.function_tolerance = 0.0;
    o.line_search = search;
    const BandLmSummary s = lm.solve(o);
    EXPECT_TRUE(s.ok);
    EXPECT_NEAR(p[0], 1.0, 1e-6);
    EXPECT_NEAR(p[1], 1.0, 1e-6);
    EXPECT_LT(s.final_cost, 1e-12);
    EXPECT_NEAR(s.initial_cost, 0.5 * (4.4 * 4.4 + 2.2 * 2.2), 1e-9);
  }
}

// r = x - target per element: the bound and the constant element must hold.
struct Pull {
  double tx, ty;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = p[0] - T(tx);
    r[1] = p[1] - T(ty);
    return true;
  }
};

struct RosenbrockPair {
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    r[0] = T(10.0) * (b[0] - a[0] * a[0]);
    r[1] = T(1.0) - a[0];
    r[2] = T(3.0) * (a[1] - b[1]);
    return true;
  }
};

// Extended Rosenbrock over a chain of 2-element blocks (banded J^T J), one element
// bounded from below: the solve with the line search's Jacobians reused for accepted
// steps gives bit for bit the parameters of the solve that evaluates again, with fewer
// evaluations.
TEST(BandLm, ReusingTheSearchJacobiansChangesNothingButTheEvaluationCount) {
  const auto solve = [](bool reuse, BandLmSummary* summary) {
    std::vector<std::array<double, 2>> x(8);
    for (std::size_t k = 0; k < x.size(); ++k)
      x[k] = {-1.2 + 0.1 * static_cast<double>(k), 1.0 - 0.2 * static_cast<double>(k)};
    BandLm lm;
    for (auto& b : x) lm.add_block(b.data(), 2);
    lm.set_lower_bound(x[3].data(), 0, -0.5);
    for (std::size_t k = 0; k + 1 < x.size(); ++k)
      lm.add(new ceres::AutoDiffCostFunction<RosenbrockPair, 3, 2, 2>(new RosenbrockPair),
             {x[k].data(), x[k + 1].data()});
    BandLmOptions o;
    o.max_iterations = 40;
    o.reuse_search_jacobians = reuse;
    *summary = lm.solve(o);
    return x;
  };
  BandLmSummary with{}, without{};
  const auto a = solve(true, &with);
  const auto b = solve(false, &without);
  ASSERT_TRUE(with.ok);
  ASSERT_TRUE(without.ok);
  EXPECT_GT(with.iterations, 5);
  EXPECT_EQ(with.iterations, without.iterations);
  EXPECT_EQ(with.final_cost, without.final_cost);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k][0], b[k][0]) << k;
    EXPECT_EQ(a[k][1], b[k][1]) << k;
  }
  EXPECT_GE(a[3][0], -0.5);
  EXPECT_LT(with.final_cost, 1e-3 * with.initial_cost);
  EXPECT_LT(with.evaluations, without.evaluations);
}

TEST(BandLm, KeepsLowerBoundsAndConstantElements) {
  std::array<double, 2> p = {3.0, 5.0};
  BandLm lm;
  lm.add_block(p.data(), 2);
  lm.set_lower_bound(p.data(), 0, 1.0);
  lm.set_constant(p.data(), 1);
  lm.add(new ceres::AutoDiffCostFunction<Pull, 2, 2>(new Pull{-4.0, 0.0}), {p.data()});
  BandLmOptions o;
  o.max_iterations = 50;
  const BandLmSummary s = lm.solve(o);
  EXPECT_TRUE(s.ok);
  EXPECT_EQ(lm.num_free_variables(), 1);
  EXPECT_NEAR(p[0], 1.0, 1e-9);  // pulled to -4, held at the bound
  EXPECT_EQ(p[1], 5.0);
  EXPECT_GE(p[0], 1.0);
}

struct NanTerm {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = p[0] * T(std::numeric_limits<double>::quiet_NaN());
    return true;
  }
};

// r = x - 1: one Gauss-Newton-like step per iteration under g2o's rule.
struct Line {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = p[0] - T(1.0);
    return true;
  }
};

TEST(BandLmG2oRule, FirstStepsOfALinearProblemByHand) {
  // H = 1, g = x - 1 = 2 at x = 3: lambda_0 = 1e-5 * 1, step -2 / (1 + 1e-5).
  std::array<double, 1> p = {3.0};
  BandLm lm;
  lm.add_block(p.data(), 1);
  lm.add(new ceres::AutoDiffCostFunction<Line, 1, 1>(new Line), {p.data()});
  BandLmOptions o;
  o.step_rule = LmStepRule::kG2o;
  o.max_iterations = 1;
  const BandLmSummary s1 = lm.solve(o);
  EXPECT_TRUE(s1.ok);
  const double l0 = 1e-5, s = -2.0 / (1.0 + l0), x1 = 3.0 + s;
  EXPECT_NEAR(p[0], x1, 1e-15);
  EXPECT_EQ(s1.iterations, 1);
  EXPECT_EQ(s1.trials, 1);
  // rho = (chi2 - chi2') / (s (lambda s - g) + 1e-3) = (4 - (x1 - 1)^2) / (4.00004.. + 1e-3),
  // just below 1: 1 - (2 rho - 1)^3 is tiny, so lambda shrinks by the floor 1/3.
  const double rho1 = (4.0 - (x1 - 1.0) * (x1 - 1.0)) / (s * (l0 * s - 2.0) + 1e-3);
  ASSERT_GT(rho1, 0.99);
  EXPECT_NEAR(s1.lambda, l0 / 3.0, 1e-20);
  EXPECT_NEAR(s1.final_cost, 0.5 * (x1 - 1.0) * (x1 - 1.0), 1e-20);
  // Two iterations from 3 again: the second step's model decrease (~4e-10) is dwarfed
  // by g2o's +1e-3, rho ~ 4e-7, 1 - (2 rho - 1)^3 ~ 2: capped at 2/3.
  p = {3.0};
  o.max_iterations = 2;
  const BandLmSummary s2 = lm.solve(o);
  const double e1 = x1 - 1.0, l1 = l0 / 3.0, t = -e1 / (1.0 + l1), x2 = x1 + t;
  const double rho2 = (e1 * e1 - (x2 - 1.0) * (x2 - 1.0)) / (t * (l1 * t - e1) + 1e-3);
  ASSERT_LT(rho2, 1e-6);
  ASSERT_GT(1.0 - std::pow(2.0 * rho2 - 1.0, 3), 2.0 / 3.0);
  EXPECT_EQ(s2.iterations, 2);
  EXPECT_NEAR(p[0], x2, 1e-15);
  EXPECT_NEAR(s2.lambda, l1 * 2.0 / 3.0, 1e-20);
}

// r = sin(x) from x = 1.2: the nearly Gauss-Newton step -tan(1.2) = -2.57 overshoots to
// x = -1.37, where |sin| is larger; g2o's rule rejects, lambda *= 2, 4, 8, 16 (nu
// doubling), and the sixth step (lambda_0 * 2^15) is accepted, all in one iteration.
struct Sine {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    using std::sin;
    r[0] = sin(p[0]);
    return true;
  }
};

TEST(BandLmG2oRule, RejectedStepsAreRetriedWithinOneIteration) {
  std::array<double, 1> p = {1.2};
  BandLm lm;
  lm.add_block(p.data(), 1);
  lm.add(new ceres::AutoDiffCostFunction<Sine, 1, 1>(new Sine), {p.data()});
  BandLmOptions o;
  o.step_rule = LmStepRule::kG2o;
  o.max_iterations = 1;
  const BandLmSummary s = lm.solve(o);
  EXPECT_TRUE(s.ok);
  EXPECT_EQ(s.iterations, 1);  // one accepted step ...
  EXPECT_EQ(s.trials, 6);      // ... after five rejected ones
  const double J = std::cos(1.2), r = std::sin(1.2), H = J * J, g = J * r;
  const double lam6 = 1e-5 * H * 32768.0;  // 2 * 4 * 8 * 16 * 32
  const double step = -g / (H + lam6), x = 1.2 + step;
  EXPECT_NEAR(p[0], x, 1e-12);
  const double rho = (r * r - std::sin(x) * std::sin(x)) / (step * (lam6 * step - g) + 1e-3);
  ASSERT_GT(rho, 0.0);
  const double factor = std::max(1.0 / 3.0, std::min(2.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3)));
  EXPECT_NEAR(s.lambda, lam6 * factor, 1e-12 * lam6);
  EXPECT_LT(std::sin(p[0]) * std::sin(p[0]), r * r);
}

TEST(BandLm, NonFiniteCostIsReportedNotPropagated) {
  double x = 1.0;
  BandLm lm;
  lm.add_block(&x, 1);
  lm.add(new ceres::AutoDiffCostFunction<NanTerm, 1, 1>(new NanTerm), {&x});
  const BandLmSummary s = lm.solve({});
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(x, 1.0);
  double y = 0.0;
  BandLm bad;
  bad.add_block(&y, 1);
  EXPECT_THROW(bad.add(new ceres::AutoDiffCostFunction<Pull, 2, 2>(new Pull{0, 0}), {&y}), std::invalid_argument);
  EXPECT_THROW(bad.add_block(&y, 1), std::invalid_argument);
}

}  // namespace
}  // namespace capbench
