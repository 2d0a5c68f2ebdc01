// Uneven-Planner-like: the PCA map on analytic terrains, the original's dynamic bounds
// as band terms (hand-computed values and their derivatives), and the planner on a flat
// world with trees, a steep plane, forest's default task and the plan-once contract.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <utility>
#include <array>
#include <memory>
#include <vector>

#include "../planners/plane_map.hpp"
#include "capbench/baselines/global_sources.hpp"
#include "capbench/baselines/terrain_pca.hpp"
#include "capbench/baselines/uneven_planner.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/world.hpp"
#include "baseline_test_util.hpp"
#include "local_world.hpp"
#include "moving_map.hpp"
#include "settings_check.hpp"

namespace capbench {
namespace {

using testing::forest_map;
using testing::max_rates;
using testing::min_clearance;

TEST(TerrainPca, TiltedPlaneGivesZeroSigmaAndTheExactNormal) {
  const double slope = 20.0 * M_PI / 180.0, dir = 0.7;
  const TerrainMap map = testing::plane_map(slope, dir, -3, -3, 6, 6);
  const double t = std::tan(slope);
  const Eigen::Vector3d n = Eigen::Vector3d(-t * std::cos(dir), -t * std::sin(dir), 1.0).normalized();
  for (double yaw : {0.0, 0.7, 2.0, -1.2}) {
    const Pose2 p{0.37, -0.21, yaw};
    const TerrainSe3 s = terrain_pca(map, p, TerrainPcaConfig{});
    ASSERT_TRUE(s.ok);
    EXPECT_LT(s.sigma, 1e-7) << yaw;
    EXPECT_NEAR((s.normal - n).norm(), 0.0, 1e-9) << yaw;
    EXPECT_NEAR(s.z, t * (std::cos(dir) * p.x + std::sin(dir) * p.y), 1e-9);
    EXPECT_NEAR(s.cos_xi(), std::cos(slope), 1e-9);
  }
  // Heading up the gradient: pitch is the full slope, roll zero; across it: roll.
  const TerrainSe3 s = terrain_pca(map, {0, 0, dir}, TerrainPcaConfig{});
  EXPECT_NEAR(s.pitch(dir), slope, 1e-9);
  EXPECT_NEAR(s.roll(dir), 0.0, 1e-9);
  EXPECT_NEAR(s.roll(dir - M_PI / 2), slope, 1e-9);  // facing right of uphill: left side up
}

TEST(TerrainPca, RoughGroundHasSigmaAndOffMapIsNotOk) {
  const TerrainMap map(testing::sampled(-3, -3, 6, 6, 0.1, [](double x, double y) {
    return 0.05 * std::sin(8.0 * x) * std::cos(7.0 * y);
  }));
  TerrainPcaConfig rms;
  rms.sigma_form = SigmaForm::kRms;
  const TerrainSe3 s = terrain_pca(map, {0.1, 0.2, 0.3}, rms);
  ASSERT_TRUE(s.ok);
  EXPECT_GT(s.sigma, 0.005);  // [m]
  EXPECT_LT(s.sigma, 0.05);
  EXPECT_FALSE(terrain_pca(map, {2.9, 0.0, 0.0}, TerrainPcaConfig{}).ok);
}

// On a plane both forms are 0. On the saddle z = k (x - x0) (y - y0) centred on the
// pose, with the body axes along x and y, the footprint grid's coordinates u, w and the
// heights are uncorrelated (the grid is symmetric), so the covariance is diagonal:
// var_u = 0.155^2 * 4 = 0.0961 (7 points over 0.93 m), var_w = 0.175^2 * 2 = 0.06125
// (5 over 0.70 m), var_z = k^2 var_u var_w; bilinear heights are exact on a saddle.
TEST(TerrainPca, SigmaFormsOnAPlaneAndOnAHandComputedSaddle) {
  TerrainPcaConfig ratio, rms;
  rms.sigma_form = SigmaForm::kRms;
  EXPECT_EQ(TerrainPcaConfig{}.sigma_form, SigmaForm::kRatio);  // the original's form is the default
  const TerrainMap plane = testing::plane_map(25.0 * M_PI / 180.0, 1.1, -3, -3, 6, 6);
  for (const auto& cfg : {ratio, rms}) {
    const TerrainSe3 s = terrain_pca(plane, {0.2, -0.4, 0.5}, cfg);
    ASSERT_TRUE(s.ok);
    EXPECT_LT(s.sigma, 1e-7);
  }
  const double k = 0.5, x0 = 0.37, y0 = -0.21;
  const TerrainMap saddle(
      testing::sampled(-3, -3, 6, 6, 0.1, [&](double x, double y) { return k * (x - x0) * (y - y0); }));
  const double var_u = 0.0961, var_w = 0.06125, var_z = k * k * var_u * var_w;  // 0.00147153
  const double want_ratio = 3.0 * var_z / (var_u + var_w + var_z);             // 0.027796
  EXPECT_NEAR(want_ratio, 0.027796, 1e-6);
  for (double yaw : {0.0, M_PI / 2, M_PI}) {
    const TerrainSe3 a = terrain_pca(saddle, {x0, y0, yaw}, ratio);
    const TerrainSe3 b = terrain_pca(saddle, {x0, y0, yaw}, rms);
    ASSERT_TRUE(a.ok && b.ok);
    EXPECT_NEAR(a.sigma, want_ratio, 1e-9) << yaw;
    EXPECT_NEAR(b.sigma, std::sqrt(var_z), 1e-9) << yaw;  // 0.03836 m
    EXPECT_NEAR(a.cos_xi(), 1.0, 1e-9);
  }
}

// TerrainSe3::attitude against the body frame built explicitly (z_b = n, y_b along
// n x h, x_b = y_b x n), and its closed forms on the fall line and along a contour.
TEST(TerrainPca, AttitudeIsTheOriginalsBodyFrame) {
  const double p = 28.0 * M_PI / 180.0, dir = 0.4;
  const TerrainMap plane = testing::plane_map(p, dir, -3, -3, 6, 6);
  for (double yaw : {dir, dir + M_PI, dir - M_PI / 2, dir + 0.7, -2.0}) {
    const TerrainSe3 s = terrain_pca(plane, {0.1, 0.1, yaw}, TerrainPcaConfig{});
    ASSERT_TRUE(s.ok);
    const Eigen::Vector3d n = s.normal, h(std::cos(yaw), std::sin(yaw), 0.0), left(-std::sin(yaw), std::cos(yaw), 0.0);
    const Eigen::Vector3d yb = n.cross(h).normalized(), xb = yb.cross(n);
    const TerrainAttitude a = s.attitude(yaw);
    EXPECT_NEAR(a.sin_phi_x, xb.z(), 1e-12) << yaw;
    EXPECT_NEAR(a.sin_phi_y, yb.z(), 1e-12) << yaw;
    EXPECT_NEAR(a.inv_cos_varphi_x, 1.0 / xb.dot(h), 1e-12) << yaw;
    EXPECT_NEAR(a.inv_cos_varphi_y, 1.0 / yb.dot(left), 1e-12) << yaw;
    EXPECT_NEAR(a.inv_cos_xi, 1.0 / std::cos(p), 1e-9) << yaw;
  }
  const TerrainSe3 s = terrain_pca(plane, {0.0, 0.0, dir}, TerrainPcaConfig{});
  const TerrainAttitude up = s.attitude(dir), down = s.attitude(dir + M_PI), contour = s.attitude(dir - M_PI / 2);
  EXPECT_NEAR(up.sin_phi_x, std::sin(p), 1e-9);  // nose up by the slope
  EXPECT_NEAR(up.inv_cos_varphi_x, 1.0 / std::cos(p), 1e-9);
  EXPECT_NEAR(up.sin_phi_y, 0.0, 1e-9);
  EXPECT_NEAR(down.sin_phi_x, -std::sin(p), 1e-9);
  EXPECT_NEAR(contour.sin_phi_x, 0.0, 1e-9);
  EXPECT_NEAR(contour.inv_cos_varphi_x, 1.0, 1e-9);
  EXPECT_NEAR(contour.sin_phi_y, std::sin(p), 1e-9);  // uphill on the left: left side up
  EXPECT_NEAR(contour.inv_cos_varphi_y, 1.0 / std::cos(p), 1e-9);
}

// ---- the original's dynamic bounds as band terms --------------------------------

using Pose3 = std::array<double, 3>;

// Residuals of a cost function on raw blocks.
std::vector<double> eval(const ceres::CostFunction& f, const std::vector<const double*>& blocks,
                         std::vector<std::vector<double>>* jac = nullptr) {
  std::vector<double> r(static_cast<std::size_t>(f.num_residuals()));
  std::vector<double*> jp;
  if (jac) {
    jac->clear();
    for (int sz : f.parameter_block_sizes()) jac->emplace_back(static_cast<std::size_t>(sz) * r.size());
    for (auto& j : *jac) jp.push_back(j.data());
  }
  EXPECT_TRUE(f.Evaluate(blocks.data(), r.data(), jac ? jp.data() : nullptr));
  return r;
}

uneven_terms::DynamicBounds exact_bounds() {
  uneven_terms::DynamicBounds b;  // the original's 9.81, 5, 10, 2.1, 0.01; no margin, unit weight
  b.eps = 0.0;
  b.sw = 1.0;
  return b;
}

// The gravity-augmented longitudinal residual at b of a -> b -> c, all on the line
// through (0, 0) with heading yaw, b at 0: a at -d1, c at +d2, gaps dt1, dt2.
double longitudinal(const TerrainMap& map, double yaw, double d1, double d2, double dt1, double dt2,
                    const uneven_terms::DynamicBounds& b = exact_bounds()) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Pose3 pa{-d1 * c, -d1 * s, yaw}, pb{0.0, 0.0, yaw}, pc{d2 * c, d2 * s, yaw};
  std::unique_ptr<ceres::CostFunction> f(uneven_terms::longitudinal_cost(map, TerrainPcaConfig{}, b));
  return eval(*f, {pa.data(), pb.data(), pc.data(), &dt1, &dt2})[0];
}

TEST(UnevenTerms, AClimbAtRestIsLimitedToAsinOfALonMaxOverG) {
  const double lim = std::asin(5.0 / 9.81);  // 30.64 deg
  EXPECT_NEAR(lim * 180.0 / M_PI, 30.64, 0.01);
  const double dir = 0.3;
  for (double dp : {-0.2, 0.2}) {
    const double p = lim + dp * M_PI / 180.0;
    const TerrainMap plane = testing::plane_map(p, dir, -3, -3, 6, 6);
    // At rest (the three poses coincide): a_lon = 0, so |g sin(phi_x)| = 9.81 sin(p).
    const double want = std::max(0.0, 9.81 * std::sin(p) - 5.0);
    for (double yaw : {dir, dir + M_PI}) {  // facing up and down the fall line
      const double r = longitudinal(plane, yaw, 0.0, 0.0, 0.5, 0.5);
      EXPECT_NEAR(r, want, 1e-6) << dp << " " << yaw;
      if (dp < 0) {
        EXPECT_EQ(r, 0.0);
      } else {
        EXPECT_GT(r, 0.025);  // 9.81 sin(30.84 deg) - 5 = 0.029
      }
    }
    EXPECT_EQ(longitudinal(plane, dir + M_PI / 2, 0.0, 0.0, 0.5, 0.5), 0.0);  // along the contour: no pitch
  }
  // The hinge margin moves the start of the penalty to a_lon_max - eps.
  uneven_terms::DynamicBounds b = exact_bounds();
  b.eps = 0.05;
  const double p = lim - 0.2 * M_PI / 180.0;  // 9.81 sin p = 4.9704 > 4.95
  EXPECT_NEAR(longitudinal(testing::plane_map(p, dir, -3, -3, 6, 6), dir, 0, 0, 0.5, 0.5, b),
              9.81 * std::sin(p) - 4.95, 1e-6);
}

TEST(UnevenTerms, LongitudinalAccelerationIsScaledAndAddedToGravity) {
  // Uphill, gaps 1 s: a_lon = 2 (v2 - v1) / 2 = v2 - v1, and on the fall line
  // cos(varphi_x) = cos(p): a_x = a_lon / cos(p) + 9.81 sin(p).
  const double dir = -0.6;
  const TerrainMap p30 = testing::plane_map(30.0 * M_PI / 180.0, dir, -3, -3, 6, 6);
  // +0.5 m/s^2 on 30 deg: 0.5 / 0.86603 + 4.905 = 5.48235.
  EXPECT_NEAR(longitudinal(p30, dir, 0.25, 0.75, 1.0, 1.0), 0.5 / std::cos(M_PI / 6) + 9.81 * 0.5 - 5.0, 1e-6);
  EXPECT_NEAR(longitudinal(p30, dir, 0.25, 0.75, 1.0, 1.0), 0.48235, 1e-5);
  // Braking at 1 m/s^2 on 35 deg: -1 / cos(35) + 9.81 sin(35) = 4.4059 <= 5.
  const TerrainMap p35 = testing::plane_map(35.0 * M_PI / 180.0, dir, -3, -3, 6, 6);
  EXPECT_EQ(longitudinal(p35, dir, 1.5, 0.5, 1.0, 1.0), 0.0);
  EXPECT_NEAR(longitudinal(p35, dir, 0.5, 0.5, 1.0, 1.0), 9.81 * std::sin(35.0 * M_PI / 180.0) - 5.0, 1e-6);
  // Flat: only the robot's acceleration, |6| > 5 and |-6| > 5.
  const TerrainMap flat = testing::plane_map(0.0, 0.0, -3, -3, 6, 6);
  EXPECT_NEAR(longitudinal(flat, 0.0, 0.0, 6.0, 1.0, 1.0), 1.0, 1e-5);
  EXPECT_NEAR(longitudinal(flat, 0.0, 6.0, 0.0, 1.0, 1.0), 1.0, 1e-5);
  EXPECT_EQ(longitudinal(flat, 0.0, 1.0, 5.9, 1.0, 1.0), 0.0);
}

// Lateral and curvature residuals of the segment of length d [m] over dt [s] turning by
// dyaw [rad], centred on heading h: v = d / dt, omega = dyaw / dt.
std::vector<double> segment(const TerrainMap& map, double h, double d, double dyaw, double dt,
                            const uneven_terms::DynamicBounds& b = exact_bounds()) {
  const Pose3 pa{0.0, 0.0, h - 0.5 * dyaw}, pb{d * std::cos(h), d * std::sin(h), h + 0.5 * dyaw};
  std::unique_ptr<ceres::CostFunction> f(uneven_terms::segment_cost(map, TerrainPcaConfig{}, b));
  return eval(*f, {pa.data(), pb.data(), &dt});
}

TEST(UnevenTerms, LateralBoundAddsGravityAlongTheContour) {
  const TerrainMap flat = testing::plane_map(0.0, 0.0, -3, -3, 6, 6);
  // Flat: |v omega| <= 10. v = 2 m/s (0.2 m in 0.1 s); omega 4.9 and 5.1 rad/s.
  EXPECT_EQ(segment(flat, 0.0, 0.2, 0.49, 0.1)[0], 0.0);
  EXPECT_NEAR(segment(flat, 0.0, 0.2, 0.51, 0.1)[0], 0.2, 1e-6);
  // 20 deg plane, heading along the contour with uphill on the left: sin(phi_y) =
  // sin(20), cos(varphi_y) = cos(20): a_y = v omega / cos(20) + 3.3552.
  const double p = 20.0 * M_PI / 180.0, dir = 1.0, h = dir - M_PI / 2;
  const TerrainMap plane = testing::plane_map(p, dir, -3, -3, 6, 6);
  const auto ay = [&](double vw) { return vw / std::cos(p) + 9.81 * std::sin(p); };
  EXPECT_EQ(segment(plane, h, 0.1, 0.0, 0.1)[0], 0.0);  // driving straight: 3.36 <= 10
  // v = 1 m/s (0.1 m in 0.1 s): v omega = 6.0 -> 9.74, 6.5 -> 10.27.
  EXPECT_EQ(segment(plane, h, 0.1, 0.60, 0.1)[0], 0.0);
  EXPECT_NEAR(segment(plane, h, 0.1, 0.65, 0.1)[0], ay(6.5) - 10.0, 1e-6);
  EXPECT_NEAR(ay(6.5) - 10.0, 0.2724, 1e-4);
  // Turning the other way (downhill) the two parts cancel: |-6.92 + 3.36| <= 10.
  EXPECT_EQ(segment(plane, h, 0.1, -0.65, 0.1)[0], 0.0);
  // The switch: no lateral residual.
  uneven_terms::DynamicBounds off = exact_bounds();
  off.gravity_acc = false;
  EXPECT_EQ(segment(plane, h, 0.1, 0.65, 0.1, off)[0], 0.0);
}

TEST(UnevenTerms, CurvatureBoundWithTheOriginalsRegulariser) {
  const TerrainMap flat = testing::plane_map(0.0, 0.0, -3, -3, 6, 6);
  // v = 0.5 m/s: |omega| <= 2.1 sqrt(0.25 + 0.01) = 1.0708 rad/s.
  EXPECT_EQ(segment(flat, 0.0, 0.05, 0.105, 0.1)[1], 0.0);  // omega 1.05
  EXPECT_NEAR(segment(flat, 0.0, 0.05, 0.110, 0.1)[1], 1.10 / std::sqrt(0.26) - 2.1, 1e-6);  // 0.0573
  // At rest |omega| <= 2.1 sqrt(0.01) = 0.21 rad/s: turning on the spot is slow, not free.
  EXPECT_EQ(segment(flat, 0.0, 0.0, 0.02, 0.1)[1], 0.0);
  EXPECT_NEAR(segment(flat, 0.0, 0.0, 0.03, 0.1)[1], 0.3 / 0.1 - 2.1, 1e-5);
  // 30 deg plane along the contour: omega / cos(xi) about the normal, v unchanged:
  // omega = 1.0 at 0.5 m/s gives 1.1547 / 0.5099 = 2.2646 (flat: 1.9612).
  const double p = M_PI / 6, dir = 0.0;
  const TerrainMap plane = testing::plane_map(p, dir, -3, -3, 6, 6);
  EXPECT_EQ(segment(flat, 0.0, 0.05, 0.1, 0.1)[1], 0.0);
  EXPECT_NEAR(segment(plane, dir + M_PI / 2, 0.05, 0.1, 0.1)[1], 1.0 / std::cos(p) / std::sqrt(0.26) - 2.1, 1e-6);
  // Up the fall line the planar speed is v / cos(varphi_x) = v / cos(p) along the body.
  EXPECT_NEAR(segment(plane, dir, 0.05, 0.12, 0.1)[1],
              1.2 / std::cos(p) / std::sqrt(std::pow(0.5 / std::cos(p), 2) + 0.01) - 2.1, 1e-6);
  uneven_terms::DynamicBounds off = exact_bounds();
  off.curvature = false;
  EXPECT_EQ(segment(flat, 0.0, 0.0, 0.03, 0.1, off)[1], 0.0);
}

// The terms follow the terrain under the moving pose (central differences of the PCA
// inside automatic differentiation): their Jacobians against central differences of
// the residuals, on a Gaussian hill where every residual is active.
TEST(UnevenTerms, JacobiansMatchCentralDifferences) {
  const TerrainMap hill(testing::sampled(-4, -4, 8, 8, 0.1, [](double x, double y) {
    return 2.5 * std::exp(-((x - 0.8) * (x - 0.8) + (y + 0.3) * (y + 0.3)) / (2.0 * 1.2 * 1.2));
  }));
  uneven_terms::DynamicBounds b = exact_bounds();
  b.a_lon_max = 1.0;  // low bounds: every hinge is active here
  b.a_lat_max = 0.5;
  b.curvature_max = 0.3;
  const auto check = [](const ceres::CostFunction& f, std::vector<std::vector<double>> blocks) {
    std::vector<const double*> ptr;
    for (auto& blk : blocks) ptr.push_back(blk.data());
    std::vector<std::vector<double>> jac;
    const std::vector<double> r = eval(f, ptr, &jac);
    for (double ri : r) EXPECT_GT(std::abs(ri), 1e-3);  // active
    for (std::size_t bi = 0; bi < blocks.size(); ++bi)
      for (std::size_t k = 0; k < blocks[bi].size(); ++k) {
        const double h = 1e-5, x = blocks[bi][k];
        blocks[bi][k] = x + h;
        const std::vector<double> rp = eval(f, ptr);
        blocks[bi][k] = x - h;
        const std::vector<double> rm = eval(f, ptr);
        blocks[bi][k] = x;
        for (std::size_t i = 0; i < r.size(); ++i) {
          const double fd = (rp[i] - rm[i]) / (2 * h), an = jac[bi][i * blocks[bi].size() + k];
          EXPECT_NEAR(an, fd, 1e-4 * std::max(1.0, std::abs(fd))) << "block " << bi << " param " << k << " res " << i;
        }
      }
  };
  std::unique_ptr<ceres::CostFunction> lon(uneven_terms::longitudinal_cost(hill, TerrainPcaConfig{}, b));
  check(*lon, {{-0.6, -0.1, 0.3}, {-0.35, 0.0, 0.45}, {-0.1, 0.15, 0.6}, {0.4}, {0.3}});
  std::unique_ptr<ceres::CostFunction> seg(uneven_terms::segment_cost(hill, TerrainPcaConfig{}, b));
  check(*seg, {{-0.6, -0.1, 0.3}, {-0.35, 0.0, 0.7}, {0.4}});
  // The derivative with respect to the position is the terrain's: non-zero at rest.
  std::vector<std::vector<double>> jac;
  const double dt = 0.5;
  const Pose3 q{-0.5, 0.2, 0.1};
  eval(*lon, {q.data(), q.data(), q.data(), &dt, &dt}, &jac);
  EXPECT_GT(std::abs(jac[1][0]) + std::abs(jac[1][1]), 0.1);
}

PlanningProblem problem(const TerrainMap& map, double gx, double gy) {
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = {0.0, 0.0, 0.0};
  pb.goal_x = gx;
  pb.goal_y = gy;
  return pb;
}

// The old form (no gravity-augmented or curvature bounds, RMS sigma) plans exactly as
// before these bounds existed; the default adds residual blocks, which changes the
// sparse solves' rounding, and the band's speed hinge is soft (weight 10): after 4 x 5
// LM iterations the plan's top speed moves by about 0.1 m/s either way on such changes,
// in either form (planning the same start and goals at other headings and over a hill,
// both forms exceed v_max + 0.03 in some plans). So the default gets a looser speed check.
TEST(UnevenPlanner, FlatWorldWithTreesFeasibleFromItsOwnFrontEnd) {
  const TerrainMap map = forest_map(-4, -4, 12, testing::scattered_trees());
  UnevenConfig old;
  old.gravity_acc_bounds = old.curvature_bound = false;
  old.pca.sigma_form = SigmaForm::kRms;
  for (const auto& [cfg, v_tol] : std::vector<std::pair<UnevenConfig, double>>{{old, 0.03}, {UnevenConfig{}, 0.1}}) {
    UnevenPlanner up(RobotSpec{}, cfg);
    const PlanResult r = up.plan(problem(map, 6.0, 0.0));
    ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
    EXPECT_GT(up.front_path().poses.size(), 10u);  // Hybrid A* ran
    const auto& t = r.trajectory;
    EXPECT_LT(std::hypot(t.poses.back().x - 6.0, t.poses.back().y), 0.35);
    EXPECT_GT(min_clearance(map, t), 0.4);
    double v, w;
    max_rates(t, &v, &w);
    EXPECT_LT(v, 0.8 + v_tol);
    EXPECT_FALSE(up.stored_end_is_subgoal());
  }
}

namespace {

// Inner poses (away from the held ends) of the plan up a 33 deg plane whose gravity-
// augmented longitudinal acceleration exceeds 5 m/s^2, and how many were checked.
std::pair<int, int> gravity_violations(const UnevenConfig& c, double* excess = nullptr) {
  const double p = 33.0 * M_PI / 180.0;
  const TerrainMap plane = testing::plane_map(p, 0.0, -4, -4, 12, 8);
  UnevenPlanner up(RobotSpec{}, c);
  PlanningProblem pb = problem(plane, 5.0, 0.5);
  pb.state.pose.yaw = std::atan2(0.5, 5.0);
  const PlanResult r = up.plan(pb);
  EXPECT_EQ(r.status, PlanStatus::kOk) << r.message;
  const auto& t = r.trajectory;
  int bad = 0, all = 0;
  for (std::size_t k = 3; k + 3 < t.poses.size(); ++k, ++all) {
    const Pose2& q = t.poses[k];
    const double v1 = std::hypot(q.x - t.poses[k - 1].x, q.y - t.poses[k - 1].y) / t.dt[k - 1];
    const double v2 = std::hypot(t.poses[k + 1].x - q.x, t.poses[k + 1].y - q.y) / t.dt[k];
    const TerrainAttitude a = terrain_pca(plane, q, c.pca).attitude(q.yaw);
    const double ax = 2.0 * (v2 - v1) / (t.dt[k - 1] + t.dt[k]) * a.inv_cos_varphi_x + 9.81 * a.sin_phi_x;
    bad += std::abs(ax) > 5.0;
    if (excess) *excess += std::max(0.0, std::abs(ax) - 5.0);
  }
  return {bad, all};
}

}  // namespace

// On a 33 deg plane, straight up is beyond the gravity bound (9.81 sin(33) = 5.34 >
// 4.95 with the margin): the default keeps most of the band's inner poses within it
// (turned off the fall line or braking), the old form none.
TEST(UnevenPlanner, GravityBoundTurnsTheBandOffTheFallLine) {
  UnevenConfig old;
  old.gravity_acc_bounds = false;
  const auto [bad_old, n_old] = gravity_violations(old);
  const auto [bad_new, n_new] = gravity_violations(UnevenConfig{});
  EXPECT_GT(n_old, 10);
  EXPECT_EQ(bad_old, n_old);  // every inner pose beyond the bound
  EXPECT_LT(2 * bad_new, n_new) << bad_new << " of " << n_new;
}

// The same climb with constraint_method = alm: the multipliers grow where the bound is
// violated, so fewer inner poses end beyond it than with the penalty hinge. Measured
// with the default 4 x 5 LM iterations: penalty 12 of 31, alm 2 of 34.
TEST(UnevenPlanner, AugmentedLagrangianLeavesFewerPosesBeyondTheGravityBound) {
  const auto [bad_pen, n_pen] = gravity_violations(UnevenConfig{});
  UnevenConfig alm;
  alm.set("constraint_method", "alm");
  const auto [bad_alm, n_alm] = gravity_violations(alm);
  EXPECT_GT(n_alm, 10);
  EXPECT_LE(2 * bad_alm, bad_pen) << "penalty " << bad_pen << " of " << n_pen << ", alm " << bad_alm << " of " << n_alm;
  EXPECT_LT(5 * bad_alm, n_alm);
}

// The defect of the first version: target only, the goal beyond the local map was
// clamped into a tree, Hybrid A* rejected that goal (infeasible_start) and the robot
// never moved.
TEST(UnevenPlanner, ClampedGoalInsideATreeMovesToAFreePoint) {
  const TerrainMap map = forest_map(-4, -4, 8, {{3.7, 0.0, 0.2}});  // the clamp point of goal (10, 0)
  UnevenPlanner up(RobotSpec{});
  const PlanResult r = up.plan(problem(map, 10.0, 0.0));
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_TRUE(up.stored_end_is_subgoal());
  const Pose2& end = up.front_path().poses.back();
  EXPECT_GT(map.clearance(end.x, end.y), 0.5 * RobotSpec{}.body_width);
  EXPECT_LE(std::hypot(end.x - 3.7, end.y), up.config().goal_search_m + 0.35);
  EXPECT_GT(end.x, 2.0);
  EXPECT_GT(min_clearance(map, r.trajectory), 0.35);
  UnevenConfig off;
  off.goal_search_m = 0.0;
  UnevenPlanner kept(RobotSpec{}, off);
  EXPECT_EQ(kept.plan(problem(map, 10.0, 0.0)).status, PlanStatus::kInfeasibleStart);
}

TEST(UnevenPlanner, TargetOnlyFlatWorldWithScatteredTreesReachesTheGoalOnAMovingMap) {
  const Heightfield world = testing::flat_forest(16.0, testing::trees_on_the_clamp_point());
  UnevenPlanner up(RobotSpec{});
  const auto run = testing::roll_out_moving(up, world, {1.0, 8.0, 0.0}, 15.0, 8.0, 400);
  EXPECT_EQ(run.first_status, PlanStatus::kOk);
  EXPECT_TRUE(run.reached) << "ended at " << run.visited.back().x << ", " << run.visited.back().y;
  EXPECT_GT(up.plans_made(), 1);  // sub-goals at the map edge
  const TerrainMap whole(world);
  TimedTrajectory t;
  t.poses = run.visited;
  t.dt.assign(run.visited.size() - 1, 0.1);
  EXPECT_GT(min_clearance(whole, t), 0.35);
}

TEST(UnevenPlanner, PlansOnceAndRetimesTheStoredTrajectory) {
  const TerrainMap map = forest_map(-4, -4, 12, testing::scattered_trees());
  UnevenPlanner up(RobotSpec{});
  PlanningProblem pb = problem(map, 6.0, 0.0);
  const PlanResult r1 = up.plan(pb);
  ASSERT_EQ(r1.status, PlanStatus::kOk);
  pb.state.t = 2.0;
  pb.state.pose = {0.5, -0.2, 0.1};  // wherever the robot is: the plan is not redone
  const PlanResult r2 = up.plan(pb);
  ASSERT_EQ(r2.status, PlanStatus::kOk);
  EXPECT_EQ(up.plans_made(), 1);
  const Pose2 expect = r1.trajectory.at_time(2.0);
  EXPECT_NEAR(r2.trajectory.poses.front().x, expect.x, 1e-12);
  EXPECT_NEAR(r2.trajectory.poses.front().y, expect.y, 1e-12);
  EXPECT_NEAR(r2.trajectory.duration(), r1.trajectory.duration() - 2.0, 1e-9);
  // A new goal is planned anew.
  pb.goal_y = 3.0;
  const PlanResult r3 = up.plan(pb);
  ASSERT_EQ(r3.status, PlanStatus::kOk) << r3.message;
  EXPECT_EQ(up.plans_made(), 2);
}

TEST(UnevenPlanner, SlowsDownOnATiltAndKeepsCosXi) {
  // 25 deg plane, driving straight up it: cos(xi) = 0.906 >= 0.8 is allowed, the
  // corrected speed bound is 0.8 cos(25 deg) = 0.725 m/s in the plane.
  const double slope = 25.0 * M_PI / 180.0;
  const TerrainMap map = testing::plane_map(slope, 0.0, -4, -4, 12, 8);
  UnevenPlanner up(RobotSpec{});
  const PlanResult r = up.plan(problem(map, 6.0, 0.0));
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  double v, w;
  max_rates(r.trajectory, &v, &w);
  EXPECT_LT(v, 0.8 * std::cos(slope) + 0.02);
  for (const auto& p : r.trajectory.poses) EXPECT_GT(terrain_pca(map, p, up.config().pca).cos_xi(), 0.8);
}

TEST(UnevenPlanner, ForestDefaultTaskWithGlobalPath) {
  const World w = load_world(CAPBENCH_SOURCE_DIR "/worlds/forest.yaml");
  const TerrainMap world_map(w.mapped_heights());
  const Task& task = w.tasks.front();
  auto src = make_global_path_source("hybrid_astar", RobotSpec{}, 1);
  const GlobalPlanResult gp = src->plan(world_map, task.start, task.goal_x, task.goal_y);
  ASSERT_EQ(gp.status, PlanStatus::kOk) << gp.message;
  const TerrainMap local(w.mapped_heights().crop(task.start.x, task.start.y, 8.0, 8.0));
  PlanningProblem pb;
  pb.map = &local;
  pb.state.pose = task.start;
  pb.goal_x = task.goal_x;
  pb.goal_y = task.goal_y;
  pb.global_path = &gp.path;
  UnevenPlanner up(RobotSpec{});
  const PlanResult r = up.plan(pb);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_TRUE(up.stored_end_is_subgoal());
  EXPECT_GT(r.trajectory.length(), 2.5);
  EXPECT_GT(min_clearance(local, r.trajectory), 0.4);
}

TEST(UnevenPlanner, ConfigErrors) {
  UnevenConfig c;
  EXPECT_THROW(c.set("cos_xi_min", "1.5"), InputError);
  EXPECT_THROW(c.set("front.nope", "1"), InputError);
  c.set("front.heading_bins", "36");
  EXPECT_EQ(c.front.heading_bins, 36);
  try {
    c.set("sigma_max", "-1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "uneven.sigma_max");
  }
  try {
    c.set("front.step_m", "0.1");  // not beyond front.xy_resolution_m (0.2)
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "uneven.front.step_m");
  }
  try {
    c.set("sigma_margin", "0.05");  // not below sigma_max
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "uneven.sigma_margin");
  }
  try {
    c.set("pca_samples_lat", "1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "uneven.pca_samples_lat");
  }
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{{"sigma_form", "metres"},
                                                                                 {"a_lon_max", "0"},
                                                                                 {"a_lat_max", "-1"},
                                                                                 {"gravity", "-9.81"},
                                                                                 {"curvature_max", "0"},
                                                                                 {"curvature_delta", "0"},
                                                                                 {"w_dynamics", "-1"},
                                                                                 {"gravity_acc_bounds", "2"},
                                                                                 {"front.preset", "car"}}) {
    try {
      c.set(key, value);
      FAIL() << key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "uneven." + key);
      EXPECT_EQ(e.file(), "<cli>");
    }
  }
  // The original's forms are the defaults, the old ones a switch away.
  const UnevenConfig d;
  EXPECT_EQ(d.pca.sigma_form, SigmaForm::kRatio);
  EXPECT_TRUE(d.gravity_acc_bounds);
  EXPECT_TRUE(d.curvature_bound);
  EXPECT_DOUBLE_EQ(d.a_lon_max, 5.0);
  EXPECT_DOUBLE_EQ(d.a_lat_max, 10.0);
  EXPECT_DOUBLE_EQ(d.curvature_max, 2.1);
  EXPECT_DOUBLE_EQ(d.sigma_max, 0.05);
  c.set("sigma_form", "rms");
  c.set("gravity_acc_bounds", "false");
  c.set("curvature_bound", "false");
  EXPECT_EQ(c.pca.sigma_form, SigmaForm::kRms);
  EXPECT_FALSE(c.gravity_acc_bounds || c.curvature_bound);
  c.set("front.preset", "uneven");
  EXPECT_EQ(c.front.preset_name, "uneven");
  EXPECT_EQ(c.front.heading_bins, 2);
}

TEST(UnevenPlanner, SettingsDeclareEveryFieldAndRoundTrip) {
  UnevenConfig c;
  const auto keys = settings::keys(settings::of(c), "");
  TebConfig teb;
  const std::size_t teb_keys = settings::keys(settings::of(teb), "").size();
  EXPECT_EQ(keys.size(), teb_keys + 10u + 21u + 43u);  // TEB, PCA, own, front
  for (const char* k : {"dt_ref", "solver", "pca_length_m", "pca_samples_lat", "sigma_form", "cos_xi_min",
                        "subgoal_reach_m", "prior_map", "gravity_acc_bounds", "a_lon_max", "a_lat_max", "gravity",
                        "curvature_bound", "curvature_max", "curvature_delta", "w_dynamics", "front.preset",
                        "front.analytic_heading_offsets_deg", "front.turn_in_place", "front.path_spacing_m"})
    EXPECT_TRUE(testing::has_key(keys, k)) << k;
  testing::expect_unknown_key([&] { c.set("front.nope", "1"); }, "uneven.front.nope");
  testing::expect_unknown_key([&] { c.set("cos_xi", "0.9"); }, "uneven.cos_xi");
  // The old spelling of the solver.
  c.set("band_lm", "1");
  EXPECT_EQ(c.teb.solver, TebSolver::kBandLm);
  c.set("band_lm", "0");
  EXPECT_EQ(c.teb.solver, TebSolver::kCeres);
  try {
    c.set("band_lm", "2");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "uneven.band_lm");
  }
  c.set("solver", "band_lm");
  c.set("front.preset", "uneven");  // replaces the front config, the keys after it still apply
  c.set("front.analytic_heading_offsets_deg", "[0, 15, -15]");
  c.set("sigma_form", "rms");
  c.set("curvature_bound", "false");
  c.set("a_lon_max", "4");
  c.set("front.analytic_allow_reverse", "true");
  c.set("pca_samples_long", "9");
  c.set("w_terrain", "500");
  c.set("v_max", "0.7");
  testing::expect_round_trip(c, [](UnevenConfig& d, const std::string& k, const std::string& v) { d.set(k, v); });
}

// Target only, the original's setting: one plan on the prior global map, to the goal
// itself (beyond the 8 m local map), kept for the whole approach; with prior_map off,
// sub-goals clamped to the local map, replanned as the robot nears each.
TEST(UnevenPlanner, TargetOnlyPlansOnceOnThePriorMap) {
  const TerrainMap local = forest_map(-4, -4, 8, {});
  const TerrainMap prior = forest_map(-4, -4, 20, {});
  UnevenPlanner up(RobotSpec{});
  EXPECT_TRUE(up.uses_prior_map());
  PlanningProblem pb = problem(local, 12.0, 0.0);
  pb.prior_map = &prior;
  const PlanResult r = up.plan(pb);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_FALSE(up.stored_end_is_subgoal());
  EXPECT_NEAR(up.stored().poses.back().x, 12.0, 1e-9);
  EXPECT_NEAR(up.stored().poses.back().y, 0.0, 1e-9);
  pb.state.pose = up.stored().at_time(3.0);  // still inside the local map
  pb.state.t = 3.0;
  ASSERT_EQ(up.plan(pb).status, PlanStatus::kOk);
  EXPECT_EQ(up.plans_made(), 1);

  UnevenConfig off;
  off.set("prior_map", "false");
  UnevenPlanner local_only(RobotSpec{}, off);
  EXPECT_FALSE(local_only.uses_prior_map());
  pb = problem(local, 12.0, 0.0);
  pb.prior_map = &prior;  // given, not used
  const PlanResult lr = local_only.plan(pb);
  ASSERT_EQ(lr.status, PlanStatus::kOk) << lr.message;
  EXPECT_TRUE(local_only.stored_end_is_subgoal());
  EXPECT_LT(local_only.stored().poses.back().x, 4.0);
}

// Integral of sigma^2 dt along a trajectory (PCA at each segment's midpoint).
double sigma_sq_integral(const TerrainMap& map, const TimedTrajectory& t, const TerrainPcaConfig& pca) {
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < t.poses.size(); ++k) {
    const Pose2 &a = t.poses[k], &b = t.poses[k + 1];
    const TerrainSe3 q = terrain_pca(map, {0.5 * (a.x + b.x), 0.5 * (a.y + b.y), a.yaw + 0.5 * wrap_angle(b.yaw - a.yaw)}, pca);
    if (q.ok) s += q.sigma * q.sigma * t.dt[k];
  }
  return s;
}

// w_roughness_cost (the original's rho_ter * integral of sigma^2 dt): a band laid
// straight along the lower edge of a bumpy patch, rough but within sigma_max, is
// pulled off it, the more the larger the weight; at 0 the term is absent.
TEST(UnevenPlanner, RoughnessCostPullsTheBandOffRoughGround) {
  const auto bumps = [](double x, double y) {
    if (std::abs(x - 4.0) > 1.2 || y < 3.7 || y > 5.3) return 0.0;
    return 0.04 * std::sin(2.0 * M_PI * x / 0.5) * std::sin(2.0 * M_PI * y / 0.5);
  };
  const TerrainMap map = testing::make_map(8.0, 0.05, bumps);
  GlobalPath path;
  path.spacing = 0.1;
  for (int k = 0; k <= 60; ++k) path.poses.push_back({1.0 + 0.1 * k, 4.0, 0.0});
  const auto plan = [&](double w, double* integral) {
    UnevenConfig c;
    c.w_roughness_cost = w;
    UnevenPlanner up(RobotSpec{}, c);
    PlanningProblem pb;
    pb.map = &map;
    pb.state.pose = {1.0, 4.0, 0.0};
    pb.goal_x = 7.0;
    pb.goal_y = 4.0;
    pb.global_path = &path;
    const PlanResult r = up.plan(pb);
    EXPECT_EQ(r.status, PlanStatus::kOk) << r.message;
    *integral = sigma_sq_integral(map, r.trajectory, c.pca);
    double off = 0.0;
    for (const auto& p : r.trajectory.poses) off = std::max(off, 4.0 - p.y);
    return off;
  };
  double i0 = 0, i10 = 0, i1000 = 0;
  const double off0 = plan(0.0, &i0), off10 = plan(10.0, &i10), off1000 = plan(1000.0, &i1000);
  // Measured: integral 1.02e-4 s at w 0, 1.01e-4 at 10 (the original's rho_ter: against
  // the band's time and via-point terms it barely moves the band), 6.25e-5 at 1000 with
  // the band 0.046 m further off the patch's side.
  EXPECT_GT(i0, 0.0);
  EXPECT_LE(i10, i0);
  EXPECT_LT(i1000, 0.8 * i0);
  EXPECT_GE(off10, off0);
  EXPECT_GT(off1000, off0 + 0.02);
}

// pca_footprint = ellipsoid (the original's): on a plane the exact normal and height at
// any heading; the ellipse lies 0.12 m AHEAD of the pose (semi-axes 0.2 x 0.1 m), so at
// x = -0.2 m before a ramp that starts at x = 0 it sees the ramp facing it (its points
// reach x = 0.12) and only flat ground facing away (they end at x = -0.12), where
// capbench's centred 0.93 m rectangle sees the kink either way.
TEST(TerrainPca, EllipsoidFootprintLiesAheadOfThePose) {
  TerrainPcaConfig e;
  e.footprint = PcaFootprint::kEllipsoid;
  const double tilt = 20.0 * M_PI / 180.0;
  const TerrainMap plane = testing::plane_map(tilt, 0.3, -4, -4, 8, 8);
  for (double yaw : {0.0, 1.0, 2.5, -2.0}) {
    const TerrainSe3 t = terrain_pca(plane, {0.4, -0.3, yaw}, e);
    ASSERT_TRUE(t.ok);
    const TerrainSe3 r = terrain_pca(plane, {0.4, -0.3, yaw}, TerrainPcaConfig{});
    EXPECT_NEAR(t.cos_xi(), r.cos_xi(), 1e-9) << yaw;
    EXPECT_NEAR(t.z, r.z, 1e-9) << yaw;
    EXPECT_NEAR(t.sigma, 0.0, 1e-9) << yaw;
  }
  const TerrainMap ramp = testing::make_map(4.0, 0.02, [](double x, double) { return x > 2.0 ? 0.5 * (x - 2.0) : 0.0; });
  const TerrainSe3 facing = terrain_pca(ramp, {1.8, 2.0, 0.0}, e), away = terrain_pca(ramp, {1.8, 2.0, M_PI}, e);
  ASSERT_TRUE(facing.ok && away.ok);
  EXPECT_GT(facing.sigma, 1e-3);
  EXPECT_LT(facing.cos_xi(), 1.0 - 1e-4);
  EXPECT_NEAR(away.sigma, 0.0, 1e-12);
  EXPECT_NEAR(away.cos_xi(), 1.0, 1e-12);
  const TerrainPcaConfig scout;
  EXPECT_GT(terrain_pca(ramp, {1.8, 2.0, M_PI}, scout).sigma, 1e-3);
  // One fit (level ground) vs the original's two (the second in the first's plane): on
  // the kink they differ, on the plane above they agree.
  TerrainPcaConfig once = e;
  once.iterations = 1;
  EXPECT_NE(terrain_pca(ramp, {1.8, 2.0, 0.0}, once).sigma, facing.sigma);
  // The keys, through the planner and the search.
  UnevenConfig u;
  u.set("pca_footprint", "ellipsoid");
  u.set("front.pca_footprint", "ellipsoid");
  EXPECT_EQ(u.pca.footprint, PcaFootprint::kEllipsoid);
  EXPECT_EQ(u.front.pca.footprint, PcaFootprint::kEllipsoid);
  EXPECT_THROW(u.set("pca_footprint", "circle"), InputError);
  EXPECT_THROW(u.set("pca_iterations", "0"), InputError);
  HybridAStarConfig h;
  h.set("pca_footprint", "ellipsoid");
  EXPECT_EQ(h.pca.footprint, PcaFootprint::kEllipsoid);
}

}  // namespace
}  // namespace capbench
