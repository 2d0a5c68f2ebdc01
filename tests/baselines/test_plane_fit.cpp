#include <gtest/gtest.h>

#include <cmath>

#include "capbench/baselines/plane_fit.hpp"
#include "capbench/baselines/traversability.hpp"
#include "capbench/worlds/rng.hpp"

using namespace capbench;

TEST(PlaneFit, ExactOnTiltedPlanes) {
  for (double a : {0.0, 0.3, -0.7, 1.5}) {
    for (double b : {0.0, 0.2, -1.1}) {
      std::vector<Eigen::Vector3d> pts;
      for (int i = -5; i <= 5; ++i)
        for (int j = -4; j <= 6; ++j) {
          const double x = 3.0 + 0.1 * i, y = -2.0 + 0.1 * j;
          pts.emplace_back(x, y, 1.5 + a * x + b * y);
        }
      const PlaneFit f = fit_plane_svd(pts);
      ASSERT_TRUE(f.ok);
      const Eigen::Vector3d n = Eigen::Vector3d(-a, -b, 1.0).normalized();
      EXPECT_NEAR((f.normal - n).norm(), 0.0, 1e-9) << a << " " << b;
      EXPECT_NEAR(f.slope_rad, std::atan(std::hypot(a, b)), 1e-9);
      EXPECT_NEAR(f.rms_residual, 0.0, 1e-9);
      EXPECT_GT(f.normal.z(), 0.0);
      EXPECT_EQ(f.points, pts.size());
    }
  }
}

TEST(PlaneFit, ResidualMeasuresRoughnessAndDegenerateInputsFail) {
  Rng rng(3);
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < 400; ++k) pts.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), 0.02 * rng.normal());
  const PlaneFit f = fit_plane_svd(pts);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.rms_residual, 0.02, 0.004);
  EXPECT_LT(f.slope_rad, 0.05);

  EXPECT_FALSE(fit_plane_svd({}).ok);
  EXPECT_FALSE(fit_plane_svd({{0, 0, 0}, {1, 0, 0}}).ok);
  EXPECT_FALSE(fit_plane_svd({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}}).ok);  // collinear
}

TEST(PutnEdgeCost, MatchesTheFormula) {
  // length * (1 + 0.1 * (1/(1.0001 - tau1) + 1/(1.0001 - tau2)))
  EXPECT_NEAR(putn_edge_cost(2.0, 0.0, 0.0), 2.0 * (1.0 + 0.1 * (2.0 / 1.0001)), 1e-12);
  EXPECT_NEAR(putn_edge_cost(0.5, 0.5, 0.9), 0.5 * (1.0 + 0.1 * (1.0 / 0.5001 + 1.0 / 0.1001)), 1e-12);
  EXPECT_NEAR(putn_edge_cost(1.0, 1.0, 0.0), 1.0 + 0.1 * (1.0 / 0.0001 + 1.0 / 1.0001), 1e-9);
  EXPECT_DOUBLE_EQ(putn_edge_cost(0.7, 0.2, 0.6), putn_edge_cost(0.7, 0.6, 0.2));
  EXPECT_DOUBLE_EQ(putn_edge_cost(0.0, 0.9, 0.9), 0.0);
  double prev = 0.0;
  for (double tau = 0.0; tau <= 1.0; tau += 0.05) {
    const double c = putn_edge_cost(1.0, tau, 0.0);
    EXPECT_GT(c, prev);
    prev = c;
  }
}
