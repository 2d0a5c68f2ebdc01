// CAP's tilt-excess term (cap_terms.hpp) and the tip margin of the traversable-
// orientation test.
#include <gtest/gtest.h>

#include <cmath>

#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/cap_terms.hpp"
#include "capbench/planners/traversable_orientation.hpp"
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

}  // namespace
}  // namespace capbench
