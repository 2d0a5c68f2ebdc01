#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <thread>
#include <vector>

#include "capbench/worlds/error.hpp"
#include "capbench/worlds/heightfield.hpp"
#include "capbench/worlds/terrain_map.hpp"

using namespace capbench;

namespace {
Heightfield plane_grid(double gx, double gy, int nx, int ny, double res) {
  GridGeometry g{1.0, -2.0, res, nx, ny};
  std::vector<double> h;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) h.push_back(0.5 + gx * g.x_of(i) + gy * g.y_of(j));
  return Heightfield(g, h);
}
}  // namespace

// GridGeometry::round_index replaces std::lround in the grid lookups; it must give the
// same index for every input, halves, signs, non-finite values and huge ones included.
TEST(GridGeometry, RoundIndexIsLroundForEveryInput) {
  std::vector<double> v{0.0, -0.0, 0.5, 1.5, 2.5, -0.5, -1.5, 0.49999999999999994, 0.5000000000000001,
                        1073741823.5, 1073741824.0, 1073741824.5, 4.5e9, -4.5e9, 1e300, -1e300,
                        std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::denorm_min()};
  // And a sweep of grid-like offsets: (x - origin) / resolution as the lookups compute it.
  for (int k = -2000; k <= 200000; ++k) v.push_back((k * 0.005 - (-3.2)) / 0.1), v.push_back(k * 0.25);
  for (double x : v)
    EXPECT_EQ(GridGeometry::round_index(x), static_cast<int>(std::lround(x))) << std::hexfloat << x;
}

TEST(Heightfield, PlaneIsExactEverywhere) {
  const Heightfield hf = plane_grid(0.3, -0.2, 21, 11, 0.25);
  for (double x = 1.0; x <= hf.geometry().x_max(); x += 0.173) {
    for (double y = -2.0; y <= hf.geometry().y_max(); y += 0.191) {
      EXPECT_NEAR(hf.height(x, y), 0.5 + 0.3 * x - 0.2 * y, 1e-12);
      const Eigen::Vector2d g = hf.gradient(x, y);
      EXPECT_NEAR(g.x(), 0.3, 1e-12);
      EXPECT_NEAR(g.y(), -0.2, 1e-12);
      const Eigen::Vector3d n = hf.normal(x, y);
      EXPECT_NEAR(n.norm(), 1.0, 1e-12);
      EXPECT_NEAR(n.x(), -0.3 / std::sqrt(1 + 0.09 + 0.04), 1e-12);
      EXPECT_NEAR(hf.slope_rad(x, y), std::atan(std::sqrt(0.13)), 1e-12);
    }
  }
}

TEST(Heightfield, BilinearBetweenSamples) {
  GridGeometry g{0, 0, 1.0, 2, 2};
  const Heightfield hf(g, {0.0, 1.0, 2.0, 4.0});
  EXPECT_DOUBLE_EQ(hf.height(0.5, 0.5), (0 + 1 + 2 + 4) / 4.0);
  EXPECT_DOUBLE_EQ(hf.height(1.0, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(hf.height(5.0, -3.0), 1.0);  // clamped to the corner (1, 0)
  EXPECT_DOUBLE_EQ(hf.z_min(), 0.0);
  EXPECT_DOUBLE_EQ(hf.z_max(), 4.0);
}

TEST(Heightfield, RejectsNonFiniteAndBadGeometry) {
  GridGeometry g{0, 0, 0.1, 2, 2};
  EXPECT_THROW(Heightfield(g, {0.0, NAN, 0.0, 0.0}), InputError);
  EXPECT_THROW(Heightfield(g, {0.0, INFINITY, 0.0, 0.0}), InputError);
  EXPECT_THROW(Heightfield(g, {0.0, 0.0, 0.0}), InputError);
  GridGeometry neg{0, 0, -0.1, 2, 2};
  try {
    Heightfield(neg, {0.0, 0.0, 0.0, 0.0}, "x.asc");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "x.asc");
    EXPECT_EQ(e.field(), "resolution");
  }
}

TEST(Heightfield, CropIsALocalWindowOnTheSameGrid) {
  const Heightfield hf = plane_grid(0.1, 0.2, 101, 81, 0.1);
  const Heightfield c = hf.crop(4.0, 1.0, 2.0, 1.0);
  EXPECT_EQ(c.nx(), 21);
  EXPECT_EQ(c.ny(), 11);
  EXPECT_NEAR(c.geometry().origin_x, 3.0, 1e-12);
  EXPECT_NEAR(c.geometry().origin_y, 0.5, 1e-12);
  for (int j = 0; j < c.ny(); ++j)
    for (int i = 0; i < c.nx(); ++i)
      EXPECT_DOUBLE_EQ(c.at(i, j), hf.height(c.geometry().x_of(i), c.geometry().y_of(j)));
  // Clipped at the border.
  const Heightfield e = hf.crop(1.0, -2.0, 2.0, 2.0);
  EXPECT_NEAR(e.geometry().origin_x, 1.0, 1e-12);
  EXPECT_EQ(e.nx(), 11);
  EXPECT_THROW(hf.crop(100, 100, 1, 1), InputError);
}

TEST(TerrainMap, FindsTallCellsAndDistances) {
  GridGeometry g{0, 0, 0.1, 41, 41};
  std::vector<double> h(41 * 41, 0.0);
  h[20 * 41 + 20] = 3.0;  // a one-sample "tree" at (2, 2)
  const TerrainMap m(Heightfield(g, h));
  EXPECT_EQ(m.obstacle_count(), 1u);
  EXPECT_TRUE(m.is_obstacle(2.0, 2.0));
  EXPECT_FALSE(m.is_obstacle(2.1, 2.0));
  EXPECT_NEAR(m.clearance(3.0, 2.0), 1.0, 1e-9);
  EXPECT_NEAR(m.clearance(0.0, 0.0), std::hypot(2.0, 2.0), 1e-9);
}

TEST(TerrainMap, SteepButNaturalSlopeIsNotAnObstacle) {
  const Heightfield hf = plane_grid(std::tan(60 * M_PI / 180), 0.0, 41, 41, 0.1);
  const TerrainMap m(hf);
  EXPECT_EQ(m.obstacle_count(), 0u);
  EXPECT_TRUE(std::isinf(m.clearance(1, 1)));
}

// The classification by its definition (a neighbour within obstacle_radius_m lower by
// more than max(obstacle_step_m, tan(obstacle_slope_deg) * distance)), cell by cell,
// against the map's (which first rules cells out with square minima).
TEST(TerrainMap, ObstacleCellsMatchTheDefinitionOnRoughGround) {
  const int n = 61;
  const double res = 0.1;
  GridGeometry g{0, 0, res, n, n};
  std::vector<double> h(static_cast<std::size_t>(n * n));
  std::uint64_t s = 12345;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      const double noise = static_cast<double>(s >> 11) / 9007199254740992.0;  // [0, 1)
      // Slopes from 0 to about 60 deg, roughness, and a few posts and steps.
      double z = 0.5 * std::sin(0.15 * i) * std::cos(0.11 * j) * (1 + i / 20.0) + 0.03 * noise;
      if ((i * 7 + j * 13) % 53 == 0) z += 0.6;
      if (i > 40 && j > 30) z += 0.17;
      h[static_cast<std::size_t>(j * n + i)] = z;
    }
  const TerrainMapOptions o;
  const TerrainMap m(Heightfield(g, h), o);
  const int r = static_cast<int>(std::ceil(o.obstacle_radius_m / res));
  const double tan_lim = std::tan(o.obstacle_slope_deg * M_PI / 180.0);
  std::size_t count = 0, mismatches = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      bool obs = false;
      for (int dj = -r; dj <= r && !obs; ++dj)
        for (int di = -r; di <= r && !obs; ++di) {
          const int ii = i + di, jj = j + dj;
          if ((di == 0 && dj == 0) || di * di + dj * dj > r * r || ii < 0 || jj < 0 || ii >= n || jj >= n) continue;
          const double thr = std::max(o.obstacle_step_m, tan_lim * std::sqrt(double(di * di + dj * dj)) * res);
          obs = h[static_cast<std::size_t>(j * n + i)] - h[static_cast<std::size_t>(jj * n + ii)] > thr;
        }
      count += obs;
      mismatches += obs != m.obstacle_cell(i, j);
    }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(m.obstacle_count(), count);
  EXPECT_GT(count, 20u);               // the posts and the step's edge
  EXPECT_LT(count, 3u * 3721u / 10u);  // but not the slopes
}

TEST(TerrainMap, ConcurrentQueriesAgree) {
  GridGeometry g{0, 0, 0.1, 81, 81};
  std::vector<double> h(81 * 81);
  for (int k = 0; k < 81 * 81; ++k) h[k] = std::sin(0.05 * k) * 0.1 + (k % 97 == 0 ? 2.0 : 0.0);
  const TerrainMap m(Heightfield(g, h));
  double ref = 0;
  for (int k = 0; k < 2000; ++k) ref += m.clearance(0.004 * k, 0.003 * k) + m.height(0.004 * k, 0.002 * k);
  std::vector<double> got(4);
  std::vector<std::thread> ts;
  for (int t = 0; t < 4; ++t)
    ts.emplace_back([&, t] {
      double s = 0;
      for (int k = 0; k < 2000; ++k) s += m.clearance(0.004 * k, 0.003 * k) + m.height(0.004 * k, 0.002 * k);
      got[t] = s;
    });
  for (auto& t : ts) t.join();
  for (double s : got) EXPECT_EQ(s, ref);
}
