#include <gtest/gtest.h>

#include <cmath>

#include "../support/temp_dir.hpp"
#include "capbench/worlds/generators.hpp"
#include "capbench/worlds/world.hpp"
#include "capbench/worlds/yaml_reader.hpp"

using namespace capbench;
using capbench::testing::TempDir;

namespace {
GeneratedTerrain gen(const std::string& yaml) {
  YamlReader r(YAML::Load(yaml), "<test>", "terrain");
  GeneratedTerrain t = generate_terrain(r);
  r.finish();
  return t;
}

// The field an InputError names for a terrain, or "no error".
std::string field_of(const std::string& yaml) {
  try {
    gen(yaml);
  } catch (const InputError& e) {
    return e.field();
  }
  return "no error";
}

double max_normal_error(const GeneratedTerrain& t) {
  double err = 0;
  const auto& g = t.ground.geometry();
  for (double x = 1.0; x < g.x_max() - 1; x += 0.37)
    for (double y = 1.0; y < g.y_max() - 1; y += 0.41)
      err = std::max(err, (t.ground.normal(x, y) - t.surface->normal(x, y)).norm());
  return err;
}
double max_height_error(const GeneratedTerrain& t) {
  double err = 0;
  const auto& g = t.ground.geometry();
  for (double x = 0.0; x <= g.x_max(); x += 0.37)
    for (double y = 0.0; y <= g.y_max(); y += 0.41)
      err = std::max(err, std::fabs(t.ground.height(x, y) - t.surface->height(x, y)));
  return err;
}
}  // namespace

TEST(Generators, PlaneMatchesClosedFormExactly) {
  const auto t = gen("{generator: plane, size: [10, 8], resolution: 0.1, slope_deg: 20, slope_azimuth_deg: 90}");
  ASSERT_TRUE(t.surface);
  EXPECT_EQ(t.ground.nx(), 101);
  EXPECT_EQ(t.ground.ny(), 81);
  EXPECT_LT(max_height_error(t), 1e-12);
  EXPECT_LT(max_normal_error(t), 1e-12);
  // Steepest ascent towards +y (azimuth 90 deg counter-clockwise from +x).
  EXPECT_NEAR(t.ground.gradient(5, 4).y(), std::tan(20 * M_PI / 180), 1e-12);
  EXPECT_NEAR(t.ground.gradient(5, 4).x(), 0.0, 1e-12);
  EXPECT_NEAR(t.ground.slope_rad(3, 3), 20 * M_PI / 180, 1e-12);
}

TEST(Generators, SmoothSurfacesConvergeWithResolution) {
  for (const std::string body : {"generator: gaussian_hill, height: 2, sigma: 1.5", "generator: sine, amplitude: 0.4, wavelength: 3, direction_deg: 30",
                                 "generator: saddle, curvature: 0.04"}) {
    const auto coarse = gen("{" + body + ", size: [10, 10], resolution: 0.2}");
    const auto fine = gen("{" + body + ", size: [10, 10], resolution: 0.05}");
    SCOPED_TRACE(body);
    EXPECT_LT(max_height_error(fine), max_height_error(coarse) + 1e-15);
    EXPECT_LT(max_normal_error(fine), 0.5 * max_normal_error(coarse) + 1e-12);
    EXPECT_LT(max_height_error(fine), 5e-3);
    EXPECT_LT(max_normal_error(fine), 5e-3);
  }
}

TEST(Generators, UnknownGeneratorNamesTheField) {
  try {
    gen("{generator: volcano, size: [10, 10]}");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "terrain.generator");
    EXPECT_NE(std::string(e.what()).find("volcano"), std::string::npos);
  }
}

TEST(Generators, UnknownGeneratorKeyIsAnError) {
  EXPECT_THROW(gen("{generator: plane, size: [10, 10], slope_degrees: 5}"), InputError);
}

TEST(Generators, ScenesAreDeterministic) {
  const auto a = gen("{generator: hilliness, size: [20, 20], resolution: 0.2, seed: 3, hill_x: 12, hill_y: 10}");
  const auto b = gen("{generator: hilliness, size: [20, 20], resolution: 0.2, seed: 3, hill_x: 12, hill_y: 10}");
  const auto c = gen("{generator: hilliness, size: [20, 20], resolution: 0.2, seed: 4, hill_x: 12, hill_y: 10}");
  EXPECT_EQ(a.ground.data(), b.ground.data());
  EXPECT_NE(a.ground.data(), c.ground.data());
  const auto f1 = gen("{generator: forest, size: [20, 20], resolution: 0.2, seed: 5, trees: 10}");
  const auto f2 = gen("{generator: forest, size: [20, 20], resolution: 0.2, seed: 5, trees: 10}");
  EXPECT_EQ(f1.ground.data(), f2.ground.data());
  ASSERT_EQ(f1.trees.size(), 10u);
  for (std::size_t k = 0; k < f1.trees.size(); ++k) EXPECT_EQ(f1.trees[k].x, f2.trees[k].x);
}

namespace {
double max_slope_deg_on_segment(const Heightfield& h, double x0, double y0, double x1, double y1) {
  double m = 0;
  for (int k = 0; k <= 400; ++k) {
    const double t = k / 400.0;
    m = std::max(m, h.slope_rad(x0 + t * (x1 - x0), y0 + t * (y1 - y0)) * 180 / M_PI);
  }
  return m;
}
}  // namespace

TEST(BuiltInWorlds, HillinessHasTheDesignedHazards) {
  const World w = load_world(capbench::testing::source_dir() + "/worlds/hilliness.yaml");
  ASSERT_GE(w.tasks.size(), 3u);
  EXPECT_EQ(w.tasks[0].name, "default");
  const Task& t = w.task("default");
  // The straight line from the start to the hill top crosses a face steeper than 40 deg.
  EXPECT_GT(max_slope_deg_on_segment(w.ground, t.start.x, t.start.y, t.goal_x, t.goal_y), 40.0);
  // The ramp up from the south stays under 20 deg along its fall line.
  const double az = -95.0 * M_PI / 180.0;
  EXPECT_LT(max_slope_deg_on_segment(w.ground, t.goal_x + 15.5 * std::cos(az), t.goal_y + 15.5 * std::sin(az), t.goal_x,
                                     t.goal_y),
            20.0);
  // The hill top is the highest region and is flat.
  EXPECT_LT(w.ground.slope_rad(t.goal_x, t.goal_y) * 180 / M_PI, 5.0);
  EXPECT_GT(w.ground.height(t.goal_x, t.goal_y), w.ground.height(t.start.x, t.start.y) + 2.0);
  // Some ground lies at 30-40 deg, where safety depends on the heading.
  int heading_dependent = 0;
  const auto& g = w.ground.geometry();
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double s = std::atan(w.ground.sample_gradient(i, j).norm()) * 180 / M_PI;
      heading_dependent += (s > 30 && s < 40);
    }
  EXPECT_GT(heading_dependent, 500);
  for (const auto& task : w.tasks) {
    const double len = std::hypot(task.goal_x - task.start.x, task.goal_y - task.start.y);
    EXPECT_GE(len, 12.0) << task.name;
    EXPECT_LE(len, 25.0) << task.name;
  }
}

TEST(BuiltInWorlds, ForestHasTreesAcrossTheDefaultTask) {
  const World w = load_world(capbench::testing::source_dir() + "/worlds/forest.yaml");
  EXPECT_GE(w.trees.size(), 30u);
  ASSERT_GE(w.tasks.size(), 3u);
  EXPECT_EQ(w.tasks[0].name, "default");
  const Task& t = w.tasks[0];
  // At least one trunk blocks the straight line for a 0.7 m wide robot.
  int blocking = 0;
  for (const auto& tree : w.trees) {
    const double ax = t.goal_x - t.start.x, ay = t.goal_y - t.start.y;
    const double s = std::clamp(((tree.x - t.start.x) * ax + (tree.y - t.start.y) * ay) / (ax * ax + ay * ay), 0.0, 1.0);
    const double d = std::hypot(t.start.x + s * ax - tree.x, t.start.y + s * ay - tree.y);
    blocking += d < tree.radius + 0.35;
  }
  EXPECT_GE(blocking, 1);
  for (const auto& task : w.tasks) {
    w.check_position(task.start.x, task.start.y, 0.5, "start");
    w.check_position(task.goal_x, task.goal_y, 0.5, "goal");
  }
}

// One grid limit for every world, checked before a sample is taken: a 175-byte file
// once asked for 4e8 samples (3.2 GB).
TEST(Generators, GridLimitsAreCheckedBeforeSampling) {
  const auto field = [](const std::string& yaml) {
    try {
      gen(yaml);
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(field("{generator: plane, size: [2000, 2000], resolution: 0.1}"), "terrain.size");
  EXPECT_EQ(field("{generator: plane, size: [1e300, 1e300], resolution: 1e298}"), "terrain.size");
  EXPECT_EQ(field("{generator: sine, size: [40, 40], resolution: 1e-300}"), "terrain.size");  // no int overflow
  EXPECT_EQ(field("{generator: sine, size: [40, 40], resolution: 1e300}"), "terrain.size");
  EXPECT_EQ(field("{generator: plane, size: [0.004, 0.004], resolution: 0.0005}"), "terrain.resolution");
  EXPECT_EQ(field("{generator: hilliness, size: [2000, 2000], resolution: 0.1, bumps: 2000000000}"), "terrain.bumps");
  EXPECT_EQ(field("{generator: forest, size: [30, 30], resolution: 0.1, trees: 1000000}"), "terrain.trees");
  EXPECT_EQ(field("{generator: hilliness, size: [30, 30], ramp_sharpness: 1000000000}"), "terrain.ramp_sharpness");
  // An unknown key is still reported before the grid, as the file's first problem.
  EXPECT_EQ(field("{generator: forest, size: [2000, 2000], resolutoin: 0.1}"), "terrain.resolutoin");
  EXPECT_EQ(field("{generator: plane, size: [100, 100], resolution: 0.1}"), "(accepted)");
}

// ---- the suite's families: craters, ridges, terraces ----------------------------

namespace {
// The lowest and highest sample, and the steepest sample slope [deg] (Heightfield's
// gradient), over the whole grid.
struct Extremes {
  double z_min = 1e9, z_max = -1e9, slope_deg = 0.0, x_min = 0.0, y_min = 0.0;
};
Extremes extremes(const Heightfield& h) {
  Extremes e;
  const auto& g = h.geometry();
  for (int j = 1; j + 1 < g.ny; ++j)
    for (int i = 1; i + 1 < g.nx; ++i) {
      const double x = g.x_of(i), y = g.y_of(j), z = h.height(x, y);
      if (z < e.z_min) e.z_min = z, e.x_min = x, e.y_min = y;
      e.z_max = std::max(e.z_max, z);
      e.slope_deg = std::max(e.slope_deg, h.slope_rad(x, y) * 180 / M_PI);
    }
  return e;
}
}  // namespace

TEST(Generators, CraterIsAParabolicBowlWithItsRim) {
  // One crater of radius 3 m, no noise: the bowl -d (1 - r^2/R^2) reaches its depth d at
  // the centre and the slope atan(2 d / R) at the lip; d is the nominal 0.6 m times a
  // draw in [0.7, 1].
  const auto t = gen("{generator: craters, size: [16, 16], resolution: 0.05, seed: 2, craters: 1, crater_radius: [3, 3], "
                     "crater_depth: 0.6, rim_height: 0, potholes: 0, undulation: 0, roughness: 0}");
  const Extremes e = extremes(t.ground);
  const double d = -e.z_min;
  EXPECT_GE(d, 0.42 - 1e-3);
  EXPECT_LE(d, 0.6 + 1e-9);
  EXPECT_NEAR(e.z_max, 0.0, 1e-12);
  EXPECT_NEAR(e.slope_deg, std::atan(2 * d / 3.0) * 180 / M_PI, 1.0);
  // Circular: at r = R from the deepest sample the bowl is back at 0, half-way at 3/4 d.
  EXPECT_NEAR(t.ground.height(e.x_min + 3.0, e.y_min), 0.0, 0.01);
  EXPECT_NEAR(t.ground.height(e.x_min, e.y_min - 1.5), -0.75 * d, 0.01);
  // The rim adds its height at the lip, where the bowl is 0.
  const auto rimmed = gen("{generator: craters, size: [16, 16], resolution: 0.05, seed: 2, craters: 1, "
                          "crater_radius: [3, 3], rim_height: 0.2, potholes: 0, undulation: 0, roughness: 0}");
  EXPECT_NEAR(extremes(rimmed.ground).z_max, 0.2, 1e-3);
  // Deterministic by seed.
  const auto a = gen("{generator: craters, size: [12, 12], resolution: 0.2, seed: 7}");
  const auto b = gen("{generator: craters, size: [12, 12], resolution: 0.2, seed: 7}");
  const auto c = gen("{generator: craters, size: [12, 12], resolution: 0.2, seed: 8}");
  EXPECT_EQ(a.ground.data(), b.ground.data());
  EXPECT_NE(a.ground.data(), c.ground.data());
}

TEST(Generators, RidgeFlanksAndPassesHaveTheirDesignedSlopeAndDepth) {
  // Ridges every 6 m from x = 3, 1.2 m high, half-width 1.8 m: the crest is at 1.2 m and
  // the flank's steepest slope is atan(4/3 x 1.2 / 1.8) = 41.6 deg.
  const auto t = gen("{generator: ridges, size: [18, 12], resolution: 0.05, seed: 3, ridge_spacing: 6, "
                     "ridge_height: 1.2, ridge_half_width: 1.8, ravine_depth: 0, passes: 0, undulation: 0, roughness: 0}");
  EXPECT_NEAR(t.ground.height(3.0, 6.0), 1.2, 1e-9);
  EXPECT_NEAR(t.ground.height(9.0, 2.0), 1.2, 1e-9);
  EXPECT_NEAR(t.ground.height(6.0, 6.0), 0.0, 1e-9);
  EXPECT_NEAR(extremes(t.ground).slope_deg, std::atan(4.0 / 3.0 * 1.2 / 1.8) * 180 / M_PI, 0.5);
  // One pass per ridge lowers the crest by 85 %: somewhere along the crest line x = 3 the
  // height is 0.18 m, elsewhere 1.2 m.
  const auto p = gen("{generator: ridges, size: [18, 12], resolution: 0.05, seed: 3, ridge_spacing: 6, "
                     "ridge_height: 1.2, ridge_half_width: 1.8, ravine_depth: 0.4, passes: 1, undulation: 0, roughness: 0}");
  double lo = 1e9, hi = -1e9;
  for (double y = 0.0; y <= 12.0; y += 0.05) {
    lo = std::min(lo, p.ground.height(3.0, y));
    hi = std::max(hi, p.ground.height(3.0, y));
  }
  EXPECT_NEAR(lo, 1.2 * 0.15, 1e-9);
  EXPECT_NEAR(hi, 1.2, 1e-9);
  // The ravine between two ridges: 0.4 m deep at its floor, x = 6.
  EXPECT_NEAR(p.ground.height(6.0, 6.0), -0.4, 1e-9);
}

TEST(Generators, TerracesRiseByTheirStepOnFacesOfTheirRun) {
  // Treads 3 m wide rising 0.3 m on faces of 0.4 m run (no jitter): tread k at 0.3 k m;
  // the quintic face's steepest slope is atan(15/8 x 0.3 / 0.4) = 54.6 deg.
  const auto t = gen("{generator: terraces, size: [15, 4], resolution: 0.02, seed: 1, terrace_width: 3, "
                     "step_height: 0.3, step_run: 0.4, jitter: 0, undulation: 0, roughness: 0}");
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(t.ground.height(1.5 + 3.0 * k, 2.0), 0.3 * k, 1e-12) << k;
  EXPECT_NEAR(t.ground.height(3.2, 2.0), 0.15, 1e-12);  // mid-face
  EXPECT_NEAR(extremes(t.ground).slope_deg, std::atan(15.0 / 8.0 * 0.3 / 0.4) * 180 / M_PI, 0.5);
}

TEST(Generators, FamilyKeysAreValidatedWithTheirNames) {
  EXPECT_EQ(field_of("{generator: craters, size: [10, 10], crater_radius: [3, 1]}"), "terrain.crater_radius");
  EXPECT_EQ(field_of("{generator: ridges, size: [10, 10], ridge_spacing: 2, ridge_half_width: 1.5}"),
            "terrain.ridge_half_width");
  EXPECT_EQ(field_of("{generator: terraces, size: [10, 10], terrace_width: 1, step_run: 2}"), "terrain.step_run");
  EXPECT_EQ(field_of("{generator: terraces, size: [10, 10], stairs: 3}"), "terrain.stairs");
}

TEST(Generators, AMixtureIsTheSumOfItsComponentsAndTheirTrees) {
  // A 20 deg plane plus a Gaussian hill of 1 m: the mixture's height is their sum at
  // every sample (each component on the mixture's grid; analytic ones ignore the seed).
  const std::string grid = "size: [12, 10], resolution: 0.1, seed: 3";
  const auto mix = gen("{generator: mixture, " + grid +
                       ", components: [{generator: plane, slope_deg: 20}, {generator: gaussian_hill, height: 1.0, "
                       "sigma: 2.0, height_scale: 0.5}]}");
  const auto plane = gen("{generator: plane, slope_deg: 20, " + grid + "}");
  const auto hill = gen("{generator: gaussian_hill, height: 1.0, sigma: 2.0, " + grid + "}");
  ASSERT_EQ(mix.ground.data().size(), plane.ground.data().size());
  for (std::size_t i = 0; i < mix.ground.data().size(); ++i)
    ASSERT_EQ(mix.ground.data()[i], 0.0 + 1.0 * plane.ground.data()[i] + 0.5 * hill.ground.data()[i]) << i;
  // The hill's top on the plane: 0.5 m above the plane at the centre (6, 5).
  EXPECT_NEAR(mix.ground.height(6, 5) - plane.ground.height(6, 5), 0.5, 1e-12);

  // A forest component brings its trees; a craters component its bowls, on the forest's
  // flat ground (undulation 0) exactly as alone with the same component seed.
  const auto mf = gen("{generator: mixture, size: [30, 30], resolution: 0.1, seed: 9, components: ["
                      "{generator: craters, craters: 3, potholes: 0, undulation: 0, roughness: 0}, "
                      "{generator: forest, trees: 12, undulation: 0, mounds: 0}]}");
  EXPECT_EQ(mf.trees.size(), 12u);
  EXPECT_LT(extremes(mf.ground).z_min, -0.3);  // the craters' floors (depth 0.6 x [0.7, 1])
  // Deterministic, and another seed moves the features.
  const auto again = gen("{generator: mixture, size: [30, 30], resolution: 0.1, seed: 9, components: ["
                         "{generator: craters, craters: 3, potholes: 0, undulation: 0, roughness: 0}, "
                         "{generator: forest, trees: 12, undulation: 0, mounds: 0}]}");
  EXPECT_EQ(mf.ground.data(), again.ground.data());
  const auto other = gen("{generator: mixture, size: [30, 30], resolution: 0.1, seed: 10, components: ["
                         "{generator: craters, craters: 3, potholes: 0, undulation: 0, roughness: 0}, "
                         "{generator: forest, trees: 12, undulation: 0, mounds: 0}]}");
  EXPECT_NE(mf.ground.data(), other.ground.data());
}

TEST(Generators, AMixturesKeysAreItsOwnAndItsComponentsAreChecked) {
  EXPECT_EQ(field_of("{generator: mixture, size: [10, 10]}"), "terrain.components");
  EXPECT_EQ(field_of("{generator: mixture, size: [10, 10], components: [{generator: plane, size: [5, 5]}]}"),
            "terrain.components[0].size");
  EXPECT_EQ(field_of("{generator: mixture, size: [10, 10], components: [{generator: plane}, {generator: mixture}]}"),
            "terrain.components[1].generator");
  EXPECT_EQ(field_of("{generator: mixture, size: [10, 10], components: [{generator: craters, craterz: 3}]}"),
            "terrain.components[0].craterz");
  EXPECT_EQ(field_of("{generator: mixture, size: [10, 10], components: [{generator: plane, height_scale: -1}]}"),
            "terrain.components[0].height_scale");
}
