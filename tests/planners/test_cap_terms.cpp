// CAP's tilt-excess term (cap_terms.hpp) and the tip margin of the traversable-
// orientation test.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <utility>
#include <vector>

#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/cap_terms.hpp"
#include "capbench/planners/traversable_orientation.hpp"
#include "capbench/worlds/error.hpp"
#include "plane_map.hpp"

namespace capbench {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// A bowl z = c r^2: the tilt grows with the distance from its centre (atan(2 c r)).
TerrainMap bowl(double c) {
  return TerrainMap(testing::sampled(-4, -4, 8, 8, 0.1, [&](double x, double y) { return c * (x * x + y * y); }));
}

TEST(TiltExcessCost, ZeroBelowTheLimitAndLinearInTheExcessAbove) {
  const TerrainMap map = bowl(0.3);
  const GroundNormalField field(map);
  const double xi_none = 30.0 * kDeg;
  const TiltExcessCost cost(field, xi_none, 2.0);
  double r = -1;
  std::array<double, 3> p{0.2, 0.1, 0.3};
  const double* pp = p.data();
  ASSERT_TRUE(cost.Evaluate(&pp, &r, nullptr));
  EXPECT_EQ(r, 0.0);  // tilt atan(0.6 * 0.22) = 7.5 deg
  p = {2.0, 1.0, 0.0};
  ASSERT_TRUE(cost.Evaluate(&pp, &r, nullptr));
  const double tilt = std::atan(2 * 0.3 * std::hypot(2.0, 1.0));
  EXPECT_NEAR(r, 2.0 * (tilt - xi_none), 2e-3);  // the field's plane fit smooths the curvature a little
}

TEST(TiltExcessCost, JacobianAgreesWithFiniteDifferencesAndPointsDownhill) {
  const TerrainMap map = bowl(0.3);
  const GroundNormalField field(map);
  const TiltExcessCost cost(field, 30.0 * kDeg, 3.0);
  for (const auto& q : std::vector<std::array<double, 3>>{{2.0, 1.0, 0.2}, {-1.7, 2.3, -1.0}, {0.4, -2.6, 2.0}}) {
    std::array<double, 3> p = q;
    const double* pp = p.data();
    double r = 0, j[3] = {0, 0, 0};
    double* jp = j;
    ASSERT_TRUE(cost.Evaluate(&pp, &r, &jp));
    ASSERT_GT(r, 0.0);
    for (int i = 0; i < 2; ++i) {
      // A finer step than the term's own half cell, on the same field.
      const double h = 1e-3;
      std::array<double, 3> a = q, b = q;
      a[static_cast<std::size_t>(i)] += h;
      b[static_cast<std::size_t>(i)] -= h;
      double ra = 0, rb = 0;
      const double* pa = a.data();
      const double* pb = b.data();
      ASSERT_TRUE(cost.Evaluate(&pa, &ra, nullptr));
      ASSERT_TRUE(cost.Evaluate(&pb, &rb, nullptr));
      const double fd = (ra - rb) / (2 * h);
      EXPECT_NEAR(j[i], fd, 0.05 * std::abs(fd) + 1e-3) << "param " << i;
    }
    EXPECT_EQ(j[2], 0.0);  // the heading does not change the tilt
    // The residual grows away from the bowl's centre, so descending it moves the pose
    // towards the centre: downhill, off the steep part.
    EXPECT_GT(j[0] * q[0] + j[1] * q[1], 0.0);
  }
}

// The Jacobian's stencil shares the axes of its queries (the points off x share y's);
// it must still be the central difference of tilt() with the term's half-cell step, to
// the bit, also where a stencil point clamps at the map's edge or crosses a cell border.
TEST(TiltExcessCost, JacobianIsTheHalfCellCentralDifferenceOfItsOwnTiltToTheBit) {
  const TerrainMap map = bowl(0.3);
  const GroundNormalField field(map);
  const double s = 3.0, h = 0.5 * map.geometry().resolution;
  const TiltExcessCost cost(field, 30.0 * kDeg, s);
  for (const auto& q : std::vector<std::array<double, 3>>{
           {2.0, 1.0, 0.2}, {-1.7, 2.3, -1.0}, {3.98, -3.97, 0.0}, {-3.99, 3.0, 1.0}, {2.05, -2.95, 0.5}}) {
    const double* pp = q.data();
    double r = 0, j[3] = {1, 1, 1};
    double* jp = j;
    ASSERT_TRUE(cost.Evaluate(&pp, &r, &jp));
    ASSERT_GT(r, 0.0);
    const double x = q[0], y = q[1], yaw = q[2];
    EXPECT_EQ(r, s * (cost.tilt(x, y, yaw) - 30.0 * kDeg));
    EXPECT_EQ(j[0], s * (cost.tilt(x + h, y, yaw) - cost.tilt(x - h, y, yaw)) / (2.0 * h));
    EXPECT_EQ(j[1], s * (cost.tilt(x, y + h, yaw) - cost.tilt(x, y - h, yaw)) / (2.0 * h));
    EXPECT_EQ(j[2], 0.0);
  }
}

// cap.tilt_gradient = analytic: the same residual as the differenced term, and the
// tilt's exact derivative: fine differences of the residual within a cell, and within
// the half-cell stencil's smoothing of it (a few per cent on the bowl) elsewhere.
TEST(TiltExcessCost, AnalyticJacobianIsTheTiltsDerivativeAndClosesOnTheStencil) {
  const TerrainMap map = bowl(0.3);
  const GroundNormalField field(map);
  const double s = 3.0, xi_none = 30.0 * kDeg;
  const TiltExcessCost analytic(field, xi_none, s, TiltGradient::kAnalytic);
  const TiltExcessCost stencil(field, xi_none, s, TiltGradient::kDifference);
  for (const auto& q : std::vector<std::array<double, 3>>{
           {2.02, 1.01, 0.2}, {-1.71, 2.33, -1.0}, {0.42, -2.63, 2.0}, {3.11, -2.07, 0.5}}) {
    const double* pp = q.data();
    double ra = 0, rs = 0, ja[3] = {1, 1, 1}, js[3] = {1, 1, 1};
    double* jap = ja;
    double* jsp = js;
    ASSERT_TRUE(analytic.Evaluate(&pp, &ra, &jap));
    ASSERT_TRUE(stencil.Evaluate(&pp, &rs, &jsp));
    ASSERT_GT(ra, 0.0);
    EXPECT_EQ(ra, rs);
    EXPECT_EQ(ja[2], 0.0);
    for (int i = 0; i < 2; ++i) {
      const double h = 1e-4;  // finer steps drown in the Kriging system's rounding
      std::array<double, 3> a = q, b = q;
      a[static_cast<std::size_t>(i)] += h;
      b[static_cast<std::size_t>(i)] -= h;
      const double fd = s * (analytic.tilt(a[0], a[1], a[2]) - analytic.tilt(b[0], b[1], b[2])) / (2 * h);
      EXPECT_NEAR(ja[i], fd, 1e-6 * std::abs(fd)) << "param " << i;
      EXPECT_NEAR(ja[i], js[i], 0.05 * std::abs(js[i])) << "param " << i;
    }
    // Without the Jacobian the residual is the same; with it again, the memo answers.
    double r2 = 0;
    ASSERT_TRUE(analytic.Evaluate(&pp, &r2, nullptr));
    EXPECT_EQ(r2, ra);
  }
  // On the contact plane the setting changes nothing: its tilt is always differenced.
  const RobotModel m{0.583, 0.498, 0.35};
  const TiltExcessCost contact_a(PoseNormal(field, m), xi_none, s, TiltGradient::kAnalytic);
  const TiltExcessCost contact_d(PoseNormal(field, m), xi_none, s, TiltGradient::kDifference);
  const std::array<double, 3> q{2.0, 1.0, 0.4};
  const double* pp = q.data();
  double ra = 0, rd = 0, ja[3], jd[3];
  double* jap = ja;
  double* jdp = jd;
  ASSERT_TRUE(contact_a.Evaluate(&pp, &ra, &jap));
  ASSERT_TRUE(contact_d.Evaluate(&pp, &rd, &jdp));
  EXPECT_EQ(ra, rd);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(ja[i], jd[i]);
}

TEST(TraversableOrientation, TipMarginShiftsTheRegimesByTheMargin) {
  const RobotModel m{0.583, 0.498, 0.35};
  const auto normal = [](double tilt) { return Eigen::Vector3d(-std::sin(tilt), 0.0, std::cos(tilt)); };
  const double along = std::atan(0.5 * m.l / m.h);  // 35.4 deg: every heading below it
  const double margin = 10.0 * kDeg;
  EXPECT_TRUE(TraversableOrientation(normal(along - 0.01), m).all_traversable());
  EXPECT_FALSE(TraversableOrientation(normal(along - 0.01), m, margin).all_traversable());
  EXPECT_TRUE(TraversableOrientation(normal(along - margin - 0.01), m, margin).all_traversable());
  const double none = none_tilt(m, margin);
  EXPECT_NEAR(none, std::atan(0.5 * std::hypot(m.w, m.l) / m.h) - margin, 1e-12);
  EXPECT_FALSE(TraversableOrientation(normal(none - 0.01), m, margin).none_traversable());
  EXPECT_TRUE(TraversableOrientation(normal(none + 0.01), m, margin).none_traversable());
  // Flat ground stays traversable for every allowed margin.
  EXPECT_TRUE(TraversableOrientation(Eigen::Vector3d::UnitZ(), m, 0.5).all_traversable());
}

// Central differences of a cost function with two 3-vector parameter blocks.
template <typename F>
void expect_two_pose_jacobian(const F& eval, const std::array<double, 3>& a, const std::array<double, 3>& b, int nres,
                              double tol) {
  std::array<std::array<double, 3>, 2> q{a, b};
  std::vector<double> r(static_cast<std::size_t>(nres)), ja(3 * static_cast<std::size_t>(nres)),
      jb(3 * static_cast<std::size_t>(nres));
  ASSERT_TRUE(eval(q[0].data(), q[1].data(), r.data(), ja.data(), jb.data()));
  for (int blk = 0; blk < 2; ++blk) {
    for (int i = 0; i < 3; ++i) {
      const double h = 1e-4;
      auto qp = q, qm = q;
      qp[static_cast<std::size_t>(blk)][static_cast<std::size_t>(i)] += h;
      qm[static_cast<std::size_t>(blk)][static_cast<std::size_t>(i)] -= h;
      std::vector<double> rp(r.size()), rm(r.size());
      ASSERT_TRUE(eval(qp[0].data(), qp[1].data(), rp.data(), nullptr, nullptr));
      ASSERT_TRUE(eval(qm[0].data(), qm[1].data(), rm.data(), nullptr, nullptr));
      for (int k = 0; k < nres; ++k) {
        const double fd = (rp[static_cast<std::size_t>(k)] - rm[static_cast<std::size_t>(k)]) / (2 * h);
        const double an = (blk == 0 ? ja : jb)[static_cast<std::size_t>(3 * k + i)];
        EXPECT_NEAR(an, fd, tol * std::abs(fd) + 1e-3) << "block " << blk << " param " << i << " residual " << k;
      }
    }
  }
}

// expect_two_pose_jacobian for a cost function of two pose blocks.
void expect_cost_jacobian(const ceres::CostFunction& cost, const std::array<double, 3>& a,
                          const std::array<double, 3>& b, int nres, double tol) {
  expect_two_pose_jacobian(
      [&](const double* x, const double* y, double* r, double* jx, double* jy) {
        const double* p[2] = {x, y};
        double* j[2] = {jx, jy};
        return cost.Evaluate(p, r, jx ? j : nullptr);
      },
      a, b, nres, tol);
}

TEST(SegmentTiltExcessCost, IsThePointTermAtTheMidpointWithHalfItsGradientPerPose) {
  const TerrainMap map = bowl(0.3);
  const GroundNormalField field(map);
  const double xi_none = 30.0 * kDeg;
  const TiltExcessCost point(field, xi_none, 3.0);
  const SegmentTiltExcessCost seg(field, xi_none, 3.0);
  // Midpoint (2.01, 1.03): away from a cell border, where the Kriged field has its small jumps.
  const std::array<double, 3> a{1.62, 0.78, 0.1}, b{2.4, 1.28, 0.4}, m{2.01, 1.03, 0.0};
  double rs = 0, rp = 0;
  const double* ps[2] = {a.data(), b.data()};
  const double* pm = m.data();
  ASSERT_TRUE(seg.Evaluate(ps, &rs, nullptr));
  ASSERT_TRUE(point.Evaluate(&pm, &rp, nullptr));
  ASSERT_GT(rp, 0.0);
  EXPECT_DOUBLE_EQ(rs, rp);
  // Both ends on gentle ground (tilt ~ 7 deg), the midpoint too: zero.
  const std::array<double, 3> c{0.1, 0.1, 0.0}, d{0.3, 0.2, 0.0};
  const double* pz[2] = {c.data(), d.data()};
  ASSERT_TRUE(seg.Evaluate(pz, &rs, nullptr));
  EXPECT_EQ(rs, 0.0);
  expect_cost_jacobian(seg, a, b, 1, 0.05);
}

TEST(SegmentCapsizeTerm, PullsTheMeanHeadingTowardThetaCAndAgreesWithFiniteDifferences) {
  const SegmentCapsizeTerm t{2.0, 0.5, 0.7};
  const std::array<double, 3> a{0.0, 0.0, 0.2}, b{0.3, 0.1, 0.6};
  double r[2];
  ASSERT_TRUE(t(a.data(), b.data(), r));
  EXPECT_NEAR(r[0], 2.0 * (0.4 - 0.5), 1e-12);
  EXPECT_EQ(r[1], 0.7);
  // Across the +-pi seam the mean heading is taken the short way round.
  const std::array<double, 3> c{0.0, 0.0, 3.0}, d{0.3, 0.1, -3.0};
  const SegmentCapsizeTerm seam{1.0, kPi, 0.0};
  ASSERT_TRUE(seam(c.data(), d.data(), r));
  EXPECT_NEAR(std::abs(r[0]), 0.0, 1e-9);
  ceres::AutoDiffCostFunction<SegmentCapsizeTerm, 2, 3, 3> cost(new SegmentCapsizeTerm{2.0, 0.5, 0.7});
  expect_cost_jacobian(cost, a, b, 2, 1e-6);
}

double rise_residual(const SegmentRiseCost& cost, const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double* p[2] = {a.data(), b.data()};
  double r = -1;
  EXPECT_TRUE(cost.Evaluate(p, &r, nullptr));
  return r;
}

TEST(SegmentRiseCost, PenalisesOnlySegmentsThatRiseFasterThanAnyTraversablePose) {
  // A 40 deg plane rising towards +x; the limit 30 deg.
  const TerrainMap map = testing::plane_map(40.0 * kDeg, 0.0, -3, -3, 6, 6);
  const GroundNormalField field(map);
  PoseHeights heights(field);
  heights.resize(2);
  const double xi_none = 30.0 * kDeg;
  const SegmentRiseCost cost(heights, 0, xi_none, 2.0);
  // Up the fall line: pitch 40 deg, 10 deg too much; down it the same.
  EXPECT_NEAR(rise_residual(cost, {-0.5, 0.2, 0.0}, {0.5, 0.2, 0.0}), 2.0 * 10.0 * kDeg, 1e-9);
  EXPECT_NEAR(rise_residual(cost, {0.5, 0.2, 0.0}, {-0.5, 0.2, 0.0}), 2.0 * 10.0 * kDeg, 1e-9);
  // Along the contour: no rise.
  EXPECT_EQ(rise_residual(cost, {0.1, -0.5, 0.0}, {0.1, 0.5, 0.0}), 0.0);
  // Diagonally at 50 deg from the fall line: pitch atan(tan 40 cos 50) = 28.3 deg, allowed.
  const double c = std::cos(50.0 * kDeg), s = std::sin(50.0 * kDeg);
  EXPECT_EQ(rise_residual(cost, {0.0, 0.0, 0.0}, {c, s, 0.0}), 0.0);
  // At 30 deg from it: 36.0 deg.
  const double c2 = std::cos(30.0 * kDeg), s2 = std::sin(30.0 * kDeg);
  EXPECT_NEAR(rise_residual(cost, {0.0, 0.0, 0.0}, {c2, s2, 0.0}),
              2.0 * (std::atan(std::tan(40.0 * kDeg) * c2) - xi_none), 1e-9);
}

TEST(SegmentRiseCost, JacobianAgreesWithFiniteDifferencesOnCurvedGround) {
  // On the bowl the Jacobian's slope (from the Kriged normal) and the derivative of
  // the Kriged height differ by the field's smoothing only.
  const TerrainMap map = bowl(0.3);
  const GroundNormalField field(map);
  PoseHeights heights(field);
  heights.resize(2);
  const SegmentRiseCost cost(heights, 0, 20.0 * kDeg, 3.0);
  for (const auto& [a, b] : std::vector<std::pair<std::array<double, 3>, std::array<double, 3>>>{
           {{0.43, 0.12, 0.1}, {1.64, 0.57, 0.2}},
           {{-2.21, 1.33, 0.0}, {-1.12, 0.81, 1.0}},
           {{0.27, -2.58, 0.0}, {0.36, -1.37, -0.4}}}) {
    ASSERT_GT(rise_residual(cost, a, b), 0.0);
    expect_cost_jacobian(cost, a, b, 1, 0.05);
  }
}

// ---- cap.normal: the Kriged centre normal or the plane of the contacts (PoseNormal) ----

// The Scout's contact rectangle (robot_model.hpp) with its CoM height.
const RobotModel kScout{0.583, 0.498, 0.35};

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(PoseNormal, OnATiltedPlaneTheContactPlaneIsTheKrigedNormalAndClassifiesAlike) {
  // 40 deg, uphill towards yaw 0.7: between the all-headings limit (35.4 deg) and the
  // none limit (47.5 deg) of the Scout's contacts, so the headings are split.
  const double slope = 40.0 * kDeg;
  const TerrainMap map = testing::plane_map(slope, 0.7, -3, -3, 6, 6);
  const GroundNormalField field(map);
  const PoseNormal kriged(field), contact(field, kScout);
  EXPECT_FALSE(kriged.heading_dependent());
  EXPECT_TRUE(contact.heading_dependent());
  const Eigen::Vector3d truth(-std::tan(slope) * std::cos(0.7), -std::tan(slope) * std::sin(0.7), 1.0);
  double worst = 0.0;
  // Off the samples and cell borders alike, every heading.
  for (int k = 0; k < 24; ++k) {
    const double x = -1.3 + 0.117 * k, y = 0.9 - 0.083 * k, yaw = -kPi + 0.27 * k;
    const Eigen::Vector3d nk = kriged(x, y, yaw), nc = contact(x, y, yaw);
    worst = std::max({worst, angle_between(nk, nc), angle_between(nc, truth.normalized())});
    const TraversableOrientation tk(nk, kScout), tc(nc, kScout);
    ASSERT_FALSE(tk.all_traversable() || tk.none_traversable());
    EXPECT_EQ(tc.all_traversable(), tk.all_traversable());
    EXPECT_EQ(tc.none_traversable(), tk.none_traversable());
    ASSERT_EQ(tc.intervals().size(), tk.intervals().size());
    for (std::size_t i = 0; i < tk.intervals().size(); ++i) {
      EXPECT_NEAR(tc.intervals()[i].first, tk.intervals()[i].first, 1e-8);
      EXPECT_NEAR(tc.intervals()[i].second, tk.intervals()[i].second, 1e-8);
    }
    EXPECT_NEAR(tc.theta_c(yaw), tk.theta_c(yaw), 1e-8);
  }
  // The field reproduces planes, heights included: the two normals differ by the
  // Kriging's round-off only.
  std::printf("tilted plane: largest angle between the normals %.3g rad\n", worst);
  EXPECT_LT(worst, 1e-8);
}

// Two planes meeting in a crease along x = 0: flat for x < 0, rising at 55 deg for
// x > 0. Map resolution 0.05 m: the field is exact (planes reproduced) wherever a query
// and the samples its Kriging and plane fits reach (2 samples each way) lie on one
// plane, which holds at the pose centre (0.1, 0) and at its contacts below.
TerrainMap crease(double t) {
  return TerrainMap(testing::sampled(-2, -2, 4, 4, 0.05, [t](double x, double) { return std::max(0.0, t * x); }));
}

TEST(PoseNormal, AcrossACreaseTheContactPlaneIsTheContactsHeightsAndTurnsWithTheHeading) {
  const double t = std::tan(55.0 * kDeg);
  const TerrainMap map = crease(t);
  ASSERT_EQ(map.obstacle_count(), 0u);
  const GroundNormalField field(map);
  const PoseNormal kriged(field), contact(field, kScout);
  const double x = 0.1, y = 0.0;
  // The centre lies on the 55 deg face: the Kriged normal is that face's.
  EXPECT_NEAR(std::acos(kriged(x, y, 0.0).z()), 55.0 * kDeg, 1e-9);
  // Headed along x (uphill): the rear contacts at x = 0.1 - l/2 = -0.149 on the flat
  // (z = 0), the front ones at 0.349 on the face (z = 0.349 t). The four are coplanar:
  // slope 0.349 t / l along x, 45.02 deg.
  const double s0 = t * (x + 0.5 * kScout.l) / kScout.l;
  const Eigen::Vector3d n0 = contact(x, y, 0.0);
  EXPECT_NEAR(n0.x(), -s0 / std::hypot(1.0, s0), 1e-9);
  EXPECT_NEAR(n0.y(), 0.0, 1e-9);
  EXPECT_NEAR(std::acos(n0.z()), std::atan(s0), 1e-9);
  // Headed along y (across the fall line): the contacts at x = 0.1 -+ w/2, one side on
  // the flat, the other at 0.3915 t; slope 0.3915 t / w, 43.84 deg.
  const double s90 = t * (x + 0.5 * kScout.w) / kScout.w;
  EXPECT_NEAR(std::acos(contact(x, y, 0.5 * kPi).z()), std::atan(s90), 1e-9);
  EXPECT_GT(std::atan(s0) - std::atan(s90), 1.0 * kDeg);

  // Eq. 8 on each: at 55 deg no heading is traversable (above 47.5 deg); the contact
  // plane at heading 0 (45.02 deg) leaves the four sectors a < |phi| < b, phi the angle
  // from uphill within the plane, a = acos(l / 2L), b = asin(w / 2L), L = h s0.
  const TraversableOrientation tk(kriged(x, y, 0.0), kScout), tc(n0, kScout);
  EXPECT_TRUE(tk.none_traversable());
  ASSERT_FALSE(tc.all_traversable() || tc.none_traversable());
  const double L = kScout.h * s0;
  const double a = std::acos(0.5 * kScout.l / L), b = std::asin(0.5 * kScout.w / L);
  EXPECT_NEAR(a, 44.7 * kDeg, 0.1 * kDeg);
  EXPECT_NEAR(b, 56.3 * kDeg, 0.1 * kDeg);
  // Within-plane angle -> world yaw (the heading projected onto the plane, Eq. 9):
  // tan(yaw) = tan(phi) / cos(xi), gradient towards yaw 0.
  const double c = 1.0 / std::hypot(1.0, s0);  // cos(xi)
  const auto world = [c](double phi) { return std::atan2(std::sin(phi), std::cos(phi) * c); };
  std::vector<std::pair<double, double>> expect{{world(a), world(b)},
                                                {world(kPi - b), world(kPi - a)},
                                                {world(-kPi + a), world(-kPi + b)},
                                                {world(-b), world(-a)}};
  auto got = tc.intervals();
  std::sort(got.begin(), got.end());
  std::sort(expect.begin(), expect.end());
  ASSERT_EQ(got.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(got[i].first, expect[i].first, 1e-9) << i;
    EXPECT_NEAR(got[i].second, expect[i].second, 1e-9) << i;
  }
  // Uphill (yaw 0) is not traversable; the centre of the nearest sector, headed 0.1
  // to the left of uphill, is the mean of world(a) and world(b).
  EXPECT_FALSE(tc.traversable(0.0));
  EXPECT_NEAR(tc.theta_c(0.1), 0.5 * (world(a) + world(b)), 1e-9);
  EXPECT_TRUE(tc.traversable(0.5 * (world(a) + world(b))));
}

TEST(TiltExcessCost, OnTheContactPlaneItsJacobianHasAHeadingPartThatAgreesWithFiniteDifferences) {
  // Rolling ground: the plane of the contacts changes with the heading.
  const TerrainMap map(testing::sampled(-4, -4, 8, 8, 0.1, [](double x, double y) {
    return 0.5 * std::sin(1.3 * x) * std::cos(0.9 * y) + 0.1 * x * x * x / 8.0;
  }));
  const GroundNormalField field(map);
  const PoseNormal contact(field, kScout);
  const double xi_none = 5.0 * kDeg;
  const TiltExcessCost cost(contact, xi_none, 3.0);
  int heading_parts = 0;
  for (const auto& q : std::vector<std::array<double, 3>>{{0.83, 0.41, 0.3}, {-1.37, 1.12, -1.2}, {1.91, -1.63, 2.4}}) {
    std::array<double, 3> p = q;
    const double* pp = p.data();
    double r = 0, j[3] = {0, 0, 0};
    double* jp = j;
    ASSERT_TRUE(cost.Evaluate(&pp, &r, &jp));
    ASSERT_GT(r, 0.0);
    // The residual is the contact plane's tilt.
    EXPECT_NEAR(r, 3.0 * (std::acos(contact(q[0], q[1], q[2]).z()) - xi_none), 1e-12);
    for (int i = 0; i < 3; ++i) {
      const double h = 1e-3;
      std::array<double, 3> pa = q, pb = q;
      pa[static_cast<std::size_t>(i)] += h;
      pb[static_cast<std::size_t>(i)] -= h;
      double ra = 0, rb = 0;
      const double* ppa = pa.data();
      const double* ppb = pb.data();
      ASSERT_TRUE(cost.Evaluate(&ppa, &ra, nullptr));
      ASSERT_TRUE(cost.Evaluate(&ppb, &rb, nullptr));
      const double fd = (ra - rb) / (2 * h);
      EXPECT_NEAR(j[i], fd, 0.05 * std::abs(fd) + 2e-3) << "param " << i;
    }
    heading_parts += std::abs(j[2]) > 1e-2;
  }
  EXPECT_GT(heading_parts, 0);  // the heading part is there, not a zero that agrees
  // The midpoint term: the point term at the midpoint and the mean heading.
  const SegmentTiltExcessCost seg(contact, xi_none, 3.0);
  const std::array<double, 3> a{0.61, 0.33, 0.2}, b{1.07, 0.52, 0.6};
  const double* ps[2] = {a.data(), b.data()};
  double rs = 0;
  ASSERT_TRUE(seg.Evaluate(ps, &rs, nullptr));
  EXPECT_NEAR(rs, 3.0 * (std::acos(contact(0.84, 0.425, 0.4).z()) - xi_none), 1e-12);
  expect_cost_jacobian(seg, a, b, 1, 0.05);
}

TEST(CapConfig, NormalIsAValidatedChoiceAndThePaperPresetsContactPlane) {
  CapConfig c;
  EXPECT_EQ(c.normal, CapNormal::kKriged);
  EXPECT_EQ(CapConfig::preset("capbench").normal, CapNormal::kKriged);
  EXPECT_EQ(CapConfig::preset("paper").normal, CapNormal::kContactPlane);
  c.set("normal", "contact_plane");
  EXPECT_EQ(c.normal, CapNormal::kContactPlane);
  try {
    c.set("normal", "svd");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "cap.normal");
  }
  EXPECT_EQ(c.normal, CapNormal::kContactPlane);
  c.set("preset", "paper");
  EXPECT_EQ(c.normal, CapNormal::kContactPlane);
  c.set("normal", "kriged");  // a key after the preset overrides it
  EXPECT_EQ(c.normal, CapNormal::kKriged);
  const auto keys = CapConfig::keys();
  EXPECT_NE(std::find(keys.begin(), keys.end(), "normal"), keys.end());
}

TEST(CapConfig, SegmentRiseWeightIsValidated) {
  CapConfig c;
  c.set("w_segment_rise", "30");
  EXPECT_EQ(c.w_segment_rise, 30.0);
  EXPECT_THROW(c.set("w_segment_rise", "-1"), InputError);
  EXPECT_THROW(c.set("w_segment_rise", "nan"), InputError);
  EXPECT_EQ(c.w_segment_rise, 30.0);
}

TEST(CapConfig, SegmentTermsIsAValidatedSwitch) {
  CapConfig c;
  EXPECT_FALSE(c.segment_terms);
  c.set("segment_terms", "true");
  EXPECT_TRUE(c.segment_terms);
  EXPECT_THROW(c.set("segment_terms", "2"), InputError);
  EXPECT_TRUE(c.segment_terms);
}

}  // namespace
}  // namespace capbench
