#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "capbench/planners/ground_normal_field.hpp"
#include "capbench/planners/se2_to_se3.hpp"
#include "capbench/worlds/error.hpp"
#include "plane_map.hpp"

namespace capbench {
namespace {

constexpr double kPi = 3.14159265358979323846;

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Bilinear interpolation of the per-cell normals (the scheme Kriging must beat).
Eigen::Vector3d bilinear_normal(const GroundNormalField& f, double x, double y) {
  const auto& g = f.geometry();
  const double u = (x - g.origin_x) / g.resolution, v = (y - g.origin_y) / g.resolution;
  const int i = std::clamp(static_cast<int>(std::floor(u)), 0, g.nx - 2);
  const int j = std::clamp(static_cast<int>(std::floor(v)), 0, g.ny - 2);
  const double a = u - i, b = v - j;
  const Eigen::Vector3d n = (1 - a) * (1 - b) * f.cell_normal(i, j) + a * (1 - b) * f.cell_normal(i + 1, j) +
                            (1 - a) * b * f.cell_normal(i, j + 1) + a * b * f.cell_normal(i + 1, j + 1);
  return n.normalized();
}

TEST(GroundNormalField, ExactAtCellCentres) {
  const TerrainMap map(testing::sampled(0, 0, 4, 4, 0.1, [](double x, double y) {
    return 0.3 * std::sin(1.3 * x) * std::cos(0.9 * y) + 0.05 * x;
  }));
  const GroundNormalField f(map);
  for (int j = 0; j < 41; j += 3) {
    for (int i = 0; i < 41; i += 3) {
      const auto s = f.at(map.geometry().x_of(i), map.geometry().y_of(j));
      // Exact up to the conditioning of the long-range Gaussian variogram.
      EXPECT_NEAR(s.z, map.heightfield().at(i, j), 1e-9);
      EXPECT_NEAR(s.z, f.cell_z(i, j), 1e-9);
      EXPECT_LT((s.normal - f.cell_normal(i, j)).norm(), 1e-9);
    }
  }
}

TEST(GroundNormalField, TiltedPlaneNormalsExact) {
  const double slope = 30 * kPi / 180, dir = 0.8;
  const TerrainMap map = testing::plane_map(slope, dir, -2, -1, 5, 4, 0.1);
  const GroundNormalField f(map);
  const Eigen::Vector3d n(-std::sin(slope) * std::cos(dir), -std::sin(slope) * std::sin(dir), std::cos(slope));
  double worst = 0, worst_z_centre = 0, worst_z = 0;
  for (double y = -1; y <= 3; y += 0.0137) {
    for (double x = -2; x <= 3; x += 0.0173) {
      const auto s = f.at(x, y);
      worst = std::max(worst, (s.normal - n).norm());
      worst_z = std::max(worst_z, std::abs(s.z - std::tan(slope) * (std::cos(dir) * x + std::sin(dir) * y)));
    }
  }
  for (int j = 0; j < map.geometry().ny; ++j)
    for (int i = 0; i < map.geometry().nx; ++i)
      worst_z_centre = std::max(worst_z_centre, std::abs(f.at(map.geometry().x_of(i), map.geometry().y_of(j)).z -
                                                         map.heightfield().at(i, j)));
  std::printf("plane: worst normal error %.3g, worst z error at centres %.3g, anywhere %.3g\n", worst,
              worst_z_centre, worst_z);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_z, 1e-9);
  EXPECT_LT(worst_z_centre, 1e-9);
}

// On a Gaussian hill: Kriging beats a bilinear interpolation of the same per-cell
// normals, jumps across cell borders are small, and every normal is a unit vector.
TEST(GroundNormalField, GaussianHill) {
  const auto hill = [](double x, double y) { return 1.5 * std::exp(-(x * x + y * y) / (2 * 1.2 * 1.2)); };
  const auto exact_normal = [](double x, double y) {
    const double e = 1.5 * std::exp(-(x * x + y * y) / (2 * 1.2 * 1.2));
    const double gx = -x / (1.2 * 1.2) * e, gy = -y / (1.2 * 1.2) * e;
    return Eigen::Vector3d(-gx, -gy, 1.0).normalized();
  };
  const double res = 0.1;
  const TerrainMap map(testing::sampled(-4, -4, 8, 8, res, hill));
  const GroundNormalField f(map);
  double sk = 0, sb = 0, unit = 0;
  int n = 0;
  for (double y = -3.5; y <= 3.5; y += 0.0371) {
    for (double x = -3.5; x <= 3.5; x += 0.0433) {
      const Eigen::Vector3d ne = exact_normal(x, y);
      const auto s = f.at(x, y);
      sk += std::pow(angle_between(s.normal, ne), 2);
      sb += std::pow(angle_between(bilinear_normal(f, x, y), ne), 2);
      unit = std::max(unit, std::abs(s.normal.norm() - 1.0));
      ++n;
    }
  }
  const double rk = std::sqrt(sk / n), rb = std::sqrt(sb / n);
  // Jumps: just either side of every vertical cell border along a few lines.
  double jump_n = 0, jump_z = 0;
  for (double y = -3.3; y <= 3.3; y += 0.37) {
    for (int i = 6; i < 75; ++i) {
      const double xb = map.geometry().x_of(i) + 0.5 * res;
      const auto a = f.at(xb - 1e-9, y), b = f.at(xb + 1e-9, y);
      jump_n = std::max(jump_n, angle_between(a.normal, b.normal));
      jump_z = std::max(jump_z, std::abs(a.z - b.z));
    }
  }
  std::printf("hill: normal RMS error kriging %.3g rad, bilinear %.3g rad; max border jump %.3g rad, %.3g m\n", rk,
              rb, jump_n, jump_z);
  EXPECT_LT(unit, 1e-12);
  EXPECT_LT(rk, rb);
  EXPECT_LT(jump_n, 0.2 * 3.14159 / 180);  // stated bound: 0.2 deg
  EXPECT_LT(jump_z, 1e-3);                 // and 1 mm
}

// normal_gradient: its normal is normal_at's to the bit, and its derivatives are the
// field's own within a cell's support: fine central differences (1e-4 m, away from any
// cell border) on a Gaussian hill and on the flank of a bowl, in both axes. Outside the
// map the clamped coordinate has none. A wrong sign or a missing dq would fail the
// first check; a derivative taken of the unnormalised sum would fail it too.
TEST(GroundNormalField, NormalGradientIsTheExactDerivativeWithinACell) {
  const double res = 0.1;
  const TerrainMap hill(testing::sampled(-4, -4, 8, 8, res, [](double x, double y) {
    return 1.5 * std::exp(-(x * x + y * y) / (2 * 1.2 * 1.2));
  }));
  const TerrainMap bowl(testing::sampled(-4, -4, 8, 8, res, [](double x, double y) { return 0.3 * (x * x + y * y); }));
  const double h = 1e-4;  // finer steps drown in the Kriging system's rounding (~1e-12)
  double worst = 0.0;
  int checked = 0;
  for (const TerrainMap* map : {&hill, &bowl}) {
    const GroundNormalField f(*map);
    for (double y = -3.3; y <= 3.3; y += 0.517) {
      for (double x = -3.4; x <= 3.4; x += 0.433) {
        // Stay 1e-3 m away from the borders between supports (half-cell offsets).
        const auto off_border = [&](double v) {
          const double u = (v + 4.0) / res - 0.5;
          return std::abs(u - std::round(u)) > 1e-2;
        };
        if (!off_border(x) || !off_border(y)) continue;
        const GroundNormalField::NormalGradient g = f.normal_gradient(x, y);
        const Eigen::Vector3d n = f.normal_at(x, y);
        ASSERT_EQ(g.n.x(), n.x());
        ASSERT_EQ(g.n.y(), n.y());
        ASSERT_EQ(g.n.z(), n.z());
        const Eigen::Vector3d fdx = (f.normal_at(x + h, y) - f.normal_at(x - h, y)) / (2 * h);
        const Eigen::Vector3d fdy = (f.normal_at(x, y + h) - f.normal_at(x, y - h)) / (2 * h);
        const double scale = std::max(1.0, fdx.norm() + fdy.norm());
        worst = std::max({worst, (g.dx - fdx).norm() / scale, (g.dy - fdy).norm() / scale});
        EXPECT_LT((g.dx - fdx).norm(), 1e-6 * scale) << x << ", " << y;
        EXPECT_LT((g.dy - fdy).norm(), 1e-6 * scale) << x << ", " << y;
        // The unit normal's derivative is perpendicular to it.
        EXPECT_LT(std::abs(g.dx.dot(g.n)), 1e-12 * scale);
        ++checked;
      }
    }
    // Beyond the map's x edge the normal does not change with x, but still with y.
    const GroundNormalField::NormalGradient out = f.normal_gradient(5.0, 1.23);
    const Eigen::Vector3d out_fdy = (f.normal_at(5.0, 1.23 + h) - f.normal_at(5.0, 1.23 - h)) / (2 * h);
    EXPECT_EQ(out.dx.norm(), 0.0);
    EXPECT_GT(out.dy.norm(), 1e-3);
    EXPECT_LT((out.dy - out_fdy).norm(), 1e-6 * std::max(1.0, out_fdy.norm()));
  }
  std::printf("normal_gradient: %d points, worst relative error against differences %.3g\n", checked, worst);
  EXPECT_GT(checked, 350);
}

TEST(GroundNormalField, TooSmallMapAndBadConfig) {
  const TerrainMap tiny(testing::sampled(0, 0, 0.1, 0.1, 0.1, [](double, double) { return 0.0; }));
  EXPECT_THROW(GroundNormalField{tiny}, InputError);
  const TerrainMap ok = testing::plane_map(0, 0, 0, 0, 1, 1);
  GroundNormalFieldConfig c;
  c.variogram_range_cells = -1;
  EXPECT_THROW(GroundNormalField(ok, c), InputError);
}

TEST(SE2ToSE3, RollPitchOnAPlane) {
  const double slope = 25 * kPi / 180;
  const TerrainMap map = testing::plane_map(slope, 0.0, -3, -3, 6, 6);  // uphill +x
  const GroundNormalField f(map);
  const RobotModel m{0.583, 0.498, 0.35};
  const Pose3 up = map_se2_to_se3({0.5, 0.2, 0.0}, f, m);
  EXPECT_NEAR(up.p.z(), std::tan(slope) * 0.5, 1e-9);
  EXPECT_NEAR(up.pitch, -slope, 1e-9);  // nose up: negative pitch (ZYX, y to the left)
  EXPECT_NEAR(up.roll, 0.0, 1e-9);
  const Pose3 across = map_se2_to_se3({0.5, 0.2, kPi / 2}, f, m);
  EXPECT_NEAR(across.roll, -slope, 1e-9);  // uphill on the right: left side down, roll < 0 about x
  EXPECT_NEAR(across.pitch, 0.0, 1e-9);
  // The frame is a rotation and b_x follows the yaw.
  EXPECT_LT((up.R * up.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(std::atan2(across.R(1, 0), across.R(0, 0)), kPi / 2, 1e-12);
}

}  // namespace
}  // namespace capbench
