// LastEvaluation (last_evaluation.hpp): the wrapped term's numbers, and the wrapped
// term evaluated again only when the parameters or the requested Jacobians change.
#include <gtest/gtest.h>

#include <array>

#include "capbench/planners/last_evaluation.hpp"

namespace capbench {
namespace {

// r = (a0 * b0, a1 + 2 b0) with a (2) and b (1); counts its evaluations.
class Counting final : public ceres::CostFunction {
 public:
  explicit Counting(int* calls) : calls_(calls) {
    mutable_parameter_block_sizes()->assign({2, 1});
    set_num_residuals(2);
  }
  bool Evaluate(double const* const* p, double* r, double** j) const override {
    ++*calls_;
    r[0] = p[0][0] * p[1][0];
    r[1] = p[0][1] + 2.0 * p[1][0];
    if (j && j[0]) j[0][0] = p[1][0], j[0][1] = 0.0, j[0][2] = 0.0, j[0][3] = 1.0;
    if (j && j[1]) j[1][0] = p[0][0], j[1][1] = 2.0;
    return true;
  }

 private:
  int* calls_;
};

TEST(LastEvaluation, ReturnsTheTermsNumbersAndEvaluatesOnlyWhatChanged) {
  int calls = 0;
  const LastEvaluation memo(new Counting(&calls));
  EXPECT_EQ(memo.num_residuals(), 2);
  ASSERT_EQ(memo.parameter_block_sizes().size(), 2u);
  std::array<double, 2> a{3.0, -1.0};
  double b = 0.5;
  const double* p[2] = {a.data(), &b};
  double r[2], ja[4], jb[2];
  double* j[2] = {ja, jb};

  ASSERT_TRUE(memo.Evaluate(p, r, nullptr));  // residuals only
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(r[0], 1.5);
  EXPECT_EQ(r[1], 0.0);
  ASSERT_TRUE(memo.Evaluate(p, r, nullptr));  // the same: kept
  EXPECT_EQ(calls, 1);
  ASSERT_TRUE(memo.Evaluate(p, r, j));  // Jacobians not kept yet: evaluated
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(ja[0], 0.5);
  EXPECT_EQ(ja[3], 1.0);
  EXPECT_EQ(jb[0], 3.0);
  EXPECT_EQ(jb[1], 2.0);
  ja[0] = jb[1] = -7.0;
  ASSERT_TRUE(memo.Evaluate(p, r, j));  // kept, and copied out again
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(ja[0], 0.5);
  EXPECT_EQ(jb[1], 2.0);
  double* only_b[2] = {nullptr, jb};
  ASSERT_TRUE(memo.Evaluate(p, r, only_b));  // a subset of what is kept
  EXPECT_EQ(calls, 2);
  b = 0.25;  // a parameter changed
  ASSERT_TRUE(memo.Evaluate(p, r, j));
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(r[0], 0.75);
  EXPECT_EQ(ja[0], 0.25);
  ASSERT_TRUE(memo.Evaluate(p, r, only_b));
  ASSERT_TRUE(memo.Evaluate(p, r, j));  // Jacobians of both blocks still kept
  EXPECT_EQ(calls, 3);
  double* only_b_first[2] = {nullptr, jb};
  a[1] = 4.0;
  ASSERT_TRUE(memo.Evaluate(p, r, only_b_first));  // only b's Jacobian kept now
  EXPECT_EQ(calls, 4);
  ASSERT_TRUE(memo.Evaluate(p, r, j));  // a's is wanted: evaluated
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(r[1], 4.5);
}

}  // namespace
}  // namespace capbench
