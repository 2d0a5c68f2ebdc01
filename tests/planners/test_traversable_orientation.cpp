#include <gtest/gtest.h>

#include <cmath>

#include "capbench/planners/stability.hpp"
#include "capbench/planners/traversable_orientation.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/pose.hpp"

namespace capbench {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

const RobotModel kContact{0.583, 0.498, 0.35};  // w > l
const RobotModel kPaper{0.7, 0.93, 0.35};       // w < l

// Unit normal of a plane tilted by xi, uphill towards world yaw `dir`.
Eigen::Vector3d normal_of(double xi, double dir) {
  return Eigen::Vector3d(-std::sin(xi) * std::cos(dir), -std::sin(xi) * std::sin(dir), std::cos(xi));
}
// World yaw of the heading whose in-plane angle from uphill is phi.
double yaw_of(double phi, double xi, double dir) {
  return wrap_angle(dir + std::atan2(std::sin(phi), std::cos(phi) * std::cos(xi)));
}
// xi at which L = h tan(xi) equals `L`.
double xi_for(double L, const RobotModel& m) { return std::atan(L / m.h); }

TEST(TraversableOrientation, FlatGroundEverythingTraversable) {
  const TraversableOrientation to(Eigen::Vector3d::UnitZ(), kContact);
  EXPECT_DOUBLE_EQ(to.tilt(), 0.0);
  EXPECT_DOUBLE_EQ(to.L(), 0.0);
  EXPECT_TRUE(to.all_traversable());
  for (double y = -3.1; y < 3.2; y += 0.1) {
    EXPECT_EQ(to.H(y), 1.0);
    EXPECT_DOUBLE_EQ(to.theta_c(y), wrap_angle(y));
  }
}

TEST(TraversableOrientation, TiltLAndGradientDirection) {
  const double xi = 20 * kDeg, dir = 0.7;
  const TraversableOrientation to(normal_of(xi, dir), kContact);
  EXPECT_NEAR(to.tilt(), xi, 1e-12);
  EXPECT_NEAR(to.L(), 0.35 * std::tan(xi), 1e-12);
  EXPECT_NEAR(to.gradient_direction(), dir, 1e-12);
}

// Regime L < min(w, l)/2: every heading.
TEST(TraversableOrientation, RegimeBelowBothHalfSides) {
  for (const RobotModel& m : {kContact, kPaper}) {
    const double xi = xi_for(0.99 * 0.5 * std::min(m.w, m.l), m);
    const TraversableOrientation to(normal_of(xi, 0.3), m);
    EXPECT_TRUE(to.all_traversable());
    for (double phi = -kPi; phi < kPi; phi += 0.05) EXPECT_EQ(to.H(yaw_of(phi, xi, 0.3)), 1.0);
  }
}

// w < l, w/2 <= L < l/2 (Eq. 6 of the paper): |phi| < asin(w/2L) or |phi| > pi - asin(w/2L).
TEST(TraversableOrientation, RegimeNarrowRobotPaperEq6) {
  const double L = 0.4, xi = xi_for(L, kPaper), dir = -1.1;
  const double tr = std::asin(kPaper.w / (2 * L));
  const TraversableOrientation to(normal_of(xi, dir), kPaper);
  EXPECT_FALSE(to.all_traversable());
  EXPECT_FALSE(to.none_traversable());
  ASSERT_EQ(to.intervals().size(), 2u);
  for (double phi = -kPi + 0.01; phi < kPi; phi += 0.01) {
    const double a = std::abs(phi);
    if (std::abs(a - tr) < 1e-3 || std::abs(a - (kPi - tr)) < 1e-3) continue;
    const bool expect = a < tr || a > kPi - tr;
    EXPECT_EQ(to.H(yaw_of(phi, xi, dir)), expect ? 1.0 : 0.0) << phi;
  }
  // Interval edges are open.
  EXPECT_EQ(to.H(yaw_of(tr - 1e-7, xi, dir)), 1.0);
  EXPECT_EQ(to.H(yaw_of(tr + 1e-7, xi, dir)), 0.0);
  EXPECT_EQ(to.H(yaw_of(kPi - tr + 1e-7, xi, dir)), 1.0);
  EXPECT_EQ(to.H(yaw_of(kPi - tr - 1e-7, xi, dir)), 0.0);
}

// w > l (the Scout's contacts), l/2 <= L < w/2: the fall line is excluded both ways:
// acos(l/2L) < |phi| < pi - acos(l/2L).
TEST(TraversableOrientation, RegimeWideRobotGeneralised) {
  const double L = 0.27, xi = xi_for(L, kContact), dir = 2.0;
  const double a = std::acos(kContact.l / (2 * L));
  const TraversableOrientation to(normal_of(xi, dir), kContact);
  ASSERT_EQ(to.intervals().size(), 2u);
  for (double phi = -kPi + 0.01; phi < kPi; phi += 0.01) {
    const double p = std::abs(phi);
    if (std::abs(p - a) < 1e-3 || std::abs(p - (kPi - a)) < 1e-3) continue;
    EXPECT_EQ(to.H(yaw_of(phi, xi, dir)), (p > a && p < kPi - a) ? 1.0 : 0.0) << phi;
  }
  EXPECT_EQ(to.H(yaw_of(a + 1e-7, xi, dir)), 1.0);
  EXPECT_EQ(to.H(yaw_of(a - 1e-7, xi, dir)), 0.0);
  EXPECT_EQ(to.H(yaw_of(-(kPi - a) + 1e-7, xi, dir)), 1.0);
  EXPECT_EQ(to.H(yaw_of(-(kPi - a) - 1e-7, xi, dir)), 0.0);
}

// max(w, l)/2 <= L < sqrt(w^2 + l^2)/2 (Eq. 7): acos(l/2L) < |phi| < asin(w/2L) and the mirror.
TEST(TraversableOrientation, RegimeBothSidesEq7) {
  for (const RobotModel& m : {kContact, kPaper}) {
    const double L = 0.5 * (0.5 * std::max(m.w, m.l) + 0.5 * std::hypot(m.w, m.l));
    const double xi = xi_for(L, m), dir = 0.4;
    const double r1 = std::asin(m.w / (2 * L)), r2 = std::acos(m.l / (2 * L));
    ASSERT_LT(r2, r1);
    const TraversableOrientation to(normal_of(xi, dir), m);
    ASSERT_EQ(to.intervals().size(), 4u);
    for (double phi = -kPi + 0.005; phi < kPi; phi += 0.005) {
      const double p = std::abs(phi);
      if (std::abs(p - r1) < 1e-3 || std::abs(p - r2) < 1e-3 || std::abs(p - (kPi - r1)) < 1e-3 ||
          std::abs(p - (kPi - r2)) < 1e-3)
        continue;
      const bool expect = (p > r2 && p < r1) || (p > kPi - r1 && p < kPi - r2);
      EXPECT_EQ(to.H(yaw_of(phi, xi, dir)), expect ? 1.0 : 0.0) << phi;
    }
    EXPECT_EQ(to.H(yaw_of(r2 + 1e-7, xi, dir)), 1.0);
    EXPECT_EQ(to.H(yaw_of(r2 - 1e-7, xi, dir)), 0.0);
    EXPECT_EQ(to.H(yaw_of(r1 - 1e-7, xi, dir)), 1.0);
    EXPECT_EQ(to.H(yaw_of(r1 + 1e-7, xi, dir)), 0.0);
  }
}

TEST(TraversableOrientation, RegimeBeyondTheDiagonalNothing) {
  for (const RobotModel& m : {kContact, kPaper}) {
    const double xi = xi_for(1.001 * 0.5 * std::hypot(m.w, m.l), m);
    const TraversableOrientation to(normal_of(xi, 0.0), m);
    EXPECT_TRUE(to.none_traversable());
    EXPECT_TRUE(to.intervals().empty());
    for (double y = -3.1; y < 3.2; y += 0.05) {
      EXPECT_EQ(to.H(y), 0.0);
      EXPECT_TRUE(std::isfinite(to.theta_c(y)));
    }
  }
}

// The generalised Eq. 8 is exactly the sign of the stability pyramid's margin (Eq. 1).
TEST(TraversableOrientation, AgreesWithStabilityPyramid) {
  int checked = 0;
  for (const RobotModel& m : {kContact, kPaper}) {
    for (double xi = 0; xi < 60 * kDeg; xi += 0.5 * kDeg) {
      const Eigen::Vector3d n = normal_of(xi, 0.9);
      const TraversableOrientation to(n, m);
      for (double yaw = -kPi; yaw < kPi; yaw += 0.013) {
        const double margin = stability_margin(n, yaw, m);
        if (std::abs(margin) < 1e-9) continue;
        EXPECT_EQ(to.traversable(yaw), margin > 0) << "xi " << xi << " yaw " << yaw << " margin " << margin;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 50000);
}

TEST(TraversableOrientation, ThetaCLiesInsideItsInterval) {
  for (const RobotModel& m : {kContact, kPaper}) {
    for (double xi = 30 * kDeg; xi < 55 * kDeg; xi += 1 * kDeg) {
      const TraversableOrientation to(normal_of(xi, -0.5), m);
      if (to.all_traversable() || to.none_traversable()) continue;
      for (double yaw = -kPi; yaw < kPi; yaw += 0.03) {
        const double c = to.theta_c(yaw);
        EXPECT_TRUE(to.traversable(c)) << xi << " " << yaw;
        // Inside an interval, theta_c is that interval's own centre.
        if (to.traversable(yaw)) {
          bool same = false;
          for (const auto& [lo, hi] : to.intervals()) {
            const double d = wrap_angle(yaw - lo), dc = wrap_angle(c - lo);
            const double dd = d < 0 ? d + 2 * kPi : d, ddc = dc < 0 ? dc + 2 * kPi : dc;
            if (dd <= hi - lo && ddc <= hi - lo) {
              same = true;
              EXPECT_NEAR(ddc, 0.5 * (hi - lo), 1e-9);
            }
          }
          EXPECT_TRUE(same);
        }
      }
    }
  }
}

TEST(Stability, ClosedForms) {
  // Flat: the smaller of the two static tip angles.
  EXPECT_NEAR(stability_margin(Eigen::Vector3d::UnitZ(), 0.3, kContact), std::atan2(0.249, 0.35), 1e-12);
  // Heading uphill on a plane of xi: the rear edge's angle shrinks by xi.
  const double xi = 20 * kDeg;
  EXPECT_NEAR(stability_margin(normal_of(xi, 0.0), 0.0, kContact), std::atan2(0.249, 0.35) - xi, 1e-12);
  // Across the slope: the downhill side edge's angle shrinks by xi.
  EXPECT_NEAR(stability_margin(normal_of(xi, 0.0), kPi / 2, kContact),
              std::min(std::atan2(0.2915, 0.35) - xi, std::atan2(0.249, 0.35)), 1e-12);
  // Per-edge angles, either winding.
  std::array<Eigen::Vector3d, 4> p = {Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(-1, 1, 0), Eigen::Vector3d(-1, -1, 0),
                                      Eigen::Vector3d(1, -1, 0)};
  const auto a = tipover_angles(p, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -9.81));
  for (double v : a) EXPECT_NEAR(v, kPi / 4, 1e-12);
  std::swap(p[1], p[3]);
  const auto b = tipover_angles(p, Eigen::Vector3d(0.5, 0, 1), Eigen::Vector3d(0, 0, -1));
  EXPECT_NEAR(*std::min_element(b.begin(), b.end()), std::atan2(0.5, 1.0), 1e-12);
  // CoM beyond an edge: negative.
  EXPECT_LT(stability_margin(p, Eigen::Vector3d(1.5, 0, 1), Eigen::Vector3d(0, 0, -1)), 0.0);
}

TEST(RobotModel, PresetsAndValidation) {
  RobotSpec spec;
  const RobotModel c = RobotModel::preset("contact", spec);
  EXPECT_DOUBLE_EQ(c.w, spec.track);
  EXPECT_DOUBLE_EQ(c.l, spec.wheelbase);
  EXPECT_DOUBLE_EQ(c.h, spec.com_height);
  const RobotModel p = RobotModel::preset("paper", spec);
  EXPECT_DOUBLE_EQ(p.w, 0.7);
  EXPECT_DOUBLE_EQ(p.l, 0.93);
  EXPECT_THROW(RobotModel::preset("body", spec), InputError);
  RobotModel bad = c;
  bad.l = 0.0;
  try {
    bad.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "l");
  }
}

}  // namespace
}  // namespace capbench
