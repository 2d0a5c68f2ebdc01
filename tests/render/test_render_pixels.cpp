// Renders small known scenes through EGL and checks pixels. There is no skip: a
// machine without a usable EGL display fails these tests, with EGL's reason.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>

#include "capbench/render/geometry.hpp"
#include "capbench/render/renderer.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kW = 320, kH = 240;

// z = a x + b y + c on [0, size]^2 at 0.1 m.
Heightfield plane(double size, double a, double b = 0.0, double c = 0.0) {
  GridGeometry g;
  g.resolution = 0.1;
  g.nx = g.ny = static_cast<int>(std::lround(size / g.resolution)) + 1;
  std::vector<double> h(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) h[static_cast<std::size_t>(j) * g.nx + i] = a * g.x_of(i) + b * g.y_of(j) + c;
  return Heightfield(g, h);
}

std::array<int, 3> rgb8(const Rgb& c) {
  return {static_cast<int>(std::lround(c[0] * 255)), static_cast<int>(std::lround(c[1] * 255)),
          static_cast<int>(std::lround(c[2] * 255))};
}

::testing::AssertionResult colour_near(const Image& img, double x, double y, const Rgb& want, int tol = 3) {
  const int px = static_cast<int>(std::floor(x)), py = static_cast<int>(std::floor(y));
  if (px < 0 || py < 0 || px >= img.width || py >= img.height)
    return ::testing::AssertionFailure() << "pixel (" << px << ", " << py << ") is outside the image";
  const auto got = img.at(px, py);
  const auto w = rgb8(want);
  for (int k = 0; k < 3; ++k)
    if (std::abs(got[k] - w[k]) > tol)
      return ::testing::AssertionFailure() << "pixel (" << px << ", " << py << ") is (" << int(got[0]) << ", "
                                           << int(got[1]) << ", " << int(got[2]) << "), want (" << w[0] << ", "
                                           << w[1] << ", " << w[2] << ") +- " << tol;
  return ::testing::AssertionSuccess();
}

RenderConfig small(int samples = 4) {
  RenderConfig c;
  c.width = kW;
  c.height = kH;
  c.samples = samples;
  return c;
}

Camera top_view(const Heightfield& h) {
  return top_camera(h.geometry(), h.z_min(), h.z_max(), static_cast<double>(kW) / kH);
}

TEST(RenderEgl, OpensAnOffscreenCoreContext) {
  Renderer r(small());
  std::cout << "EGL platform: " << r.info().platform << ", vendor: " << r.info().vendor
            << ", GL_RENDERER: " << r.info().renderer << ", GL_VERSION: " << r.info().version << "\n";
  EXPECT_FALSE(r.info().renderer.empty());
  // A 3.3 core context reports "3.3 (Core Profile)" or a later version.
  const int major = std::stoi(r.info().version);
  const int minor = std::stoi(r.info().version.substr(r.info().version.find('.') + 1));
  EXPECT_GE(major * 10 + minor, 33) << r.info().version;
}

TEST(RenderPixels, BackgroundWhereNothingIsAndTerrainWhereItIs) {
  Renderer r(small());
  const Heightfield ground = plane(10.0, 0.0);
  Scene s;
  s.terrain = &ground;
  s.camera = top_view(ground);  // a square world in a 4:3 image leaves margins left and right
  const Image img = r.render(s);
  ASSERT_EQ(img.width, kW);
  ASSERT_EQ(img.height, kH);
  const Style& st = r.config().style;
  EXPECT_TRUE(colour_near(img, 3, kH / 2, st.background, 1));
  EXPECT_TRUE(colour_near(img, kW - 4, kH / 2, st.background, 1));
  // The flat ground is lit: its colour scales terrain_flat, so it is not the sky.
  const auto c = img.at(kW / 2, kH / 2);
  const auto flat = rgb8(st.terrain_flat);
  const double scale = static_cast<double>(c[1]) / flat[1];
  EXPECT_GT(scale, 0.5);
  EXPECT_NEAR(c[0], flat[0] * scale, 4);
  EXPECT_NEAR(c[2], flat[2] * scale, 4);
  EXPECT_FALSE(colour_near(img, kW / 2, kH / 2, st.background, 10));
}

TEST(RenderPixels, EmptySceneIsAllBackground) {
  Renderer r(small(1));
  Scene s;
  const Image img = r.render(s);
  const auto bg = rgb8(r.config().style.background);
  for (int y = 0; y < img.height; y += 7)
    for (int x = 0; x < img.width; x += 7) {
      const auto c = img.at(x, y);
      ASSERT_EQ(c[0], bg[0]);
      ASSERT_EQ(c[1], bg[1]);
      ASSERT_EQ(c[2], bg[2]);
    }
}

TEST(RenderPixels, PlannedTrajectoryIsRedAtItsProjectedPoint) {
  Renderer r(small());
  const Heightfield ground = plane(10.0, 0.05, 0.02, 1.0);  // a gentle tilt, so z matters
  for (const bool perspective : {false, true}) {
    Scene s;
    s.terrain = &ground;
    for (int k = 0; k <= 12; ++k) {
      const double x = 2.0 + 0.5 * k, y = 3.0 + 0.25 * k;
      s.planned.push_back({{x, y, 0.0}, std::atan2(0.25, 0.5), false});
    }
    s.camera = perspective ? orbit_camera({5, 5, 1.3}, 5.5, -70.0, 50.0) : top_view(ground);
    const Image img = r.render(s);
    // A point on the path, between two poses, on the draped ribbon.
    const Eigen::Vector3d p(4.25, 4.125, ground.height(4.25, 4.125) + r.config().lift);
    const auto q = s.camera.project(p, kW, kH);
    ASSERT_TRUE(q.has_value());
    EXPECT_TRUE(colour_near(img, q->x, q->y, r.config().style.planned)) << (perspective ? "orbit" : "top");
    // Off the path, 1 m to the side, the ground shows.
    const Eigen::Vector3d off(4.0, 5.5, ground.height(4.0, 5.5));
    const auto qo = s.camera.project(off, kW, kH);
    ASSERT_TRUE(qo.has_value());
    EXPECT_FALSE(colour_near(img, qo->x, qo->y, r.config().style.planned, 40));
  }
}

TEST(RenderPixels, PoseArrowsAreDrawnAlongTheirYaw) {
  Renderer r(small());
  const Heightfield ground = plane(10.0, 0.0);
  Scene s;
  s.terrain = &ground;
  s.planned = {{{5, 2, 0}, kPi / 2, true}, {{5, 2.01, 0}, kPi / 2, false}};
  s.camera = top_view(ground);
  const Image img = r.render(s);
  // The arrow points +y: its shaft covers (5, 2.3), nothing covers (5, 1.7).
  const auto ahead = s.camera.project({5, 2.3, 0.09}, kW, kH);
  const auto behind = s.camera.project({5, 1.7, 0.09}, kW, kH);
  ASSERT_TRUE(ahead && behind);
  EXPECT_TRUE(colour_near(img, ahead->x, ahead->y, r.config().style.arrow));
  EXPECT_FALSE(colour_near(img, behind->x, behind->y, r.config().style.arrow, 40));
}

// The traversable-orientation closed form (the paper's Eq. 2-8, for a w x l contact
// rectangle): the gravity line meets the contact plane L = h tan(xi) downhill of the
// centre; a heading phi from the uphill direction is stable iff that point lies
// inside the rectangle: |L cos phi| < l/2 and |L sin phi| < w/2.
bool closed_form_traversable(const Eigen::Vector3d& n, double yaw, double w, double l, double h) {
  const double xi = std::acos(n.normalized().z());
  const double L = h * std::tan(xi);
  const double uphill = std::atan2(-n.y(), -n.x());
  const double phi = yaw - uphill;
  return std::abs(L * std::cos(phi)) < 0.5 * l && std::abs(L * std::sin(phi)) < 0.5 * w;
}

TEST(RenderPixels, PieSectorsAreGreenWhereTraversableAndRedWhereNot) {
  Renderer r(small());
  // A 38 deg slope rising towards +x: L = 0.35 tan 38 = 0.273 m lies between l/2 =
  // 0.249 and w/2 = 0.2915, so the Scout's contacts forbid the fall line both ways
  // and allow the cross-slope headings.
  const double slope = 38.0 * kPi / 180.0;
  const Heightfield ground = plane(10.0, std::tan(slope));
  const Eigen::Vector3d n = Eigen::Vector3d(-std::tan(slope), 0.0, 1.0).normalized();
  const double w = 0.583, l = 0.498, h = 0.35;
  Pie pie;
  pie.centre = {5.0, 5.0, ground.height(5.0, 5.0)};
  pie.normal = n;
  pie.radius = 1.5;
  const int sectors = 16;
  for (int k = 0; k < sectors; ++k)
    pie.sector_traversable.push_back(closed_form_traversable(n, 2.0 * kPi * (k + 0.5) / sectors, w, l, h));
  // Sector 0 ([0, 22.5) deg) faces uphill: not traversable; sector 4 ([90, 112.5)) is across.
  ASSERT_FALSE(pie.sector_traversable[0]);
  ASSERT_TRUE(pie.sector_traversable[4]);
  ASSERT_FALSE(pie.sector_traversable[8]);
  ASSERT_TRUE(pie.sector_traversable[12]);

  Scene s;
  s.terrain = &ground;
  s.hazard_slope_deg = 35.0;
  s.pies.push_back(pie);
  s.camera = top_view(ground);
  s.camera.ortho_height = 4.0;  // zoom in on the pie
  s.camera.target = pie.centre;
  s.camera.eye = pie.centre + Eigen::Vector3d(0, 0, 20);
  s.camera.far_m = 40.0;
  const Image img = r.render(s);
  const Style& st = r.config().style;
  for (int k = 0; k < sectors; ++k) {
    const double yaw = 2.0 * kPi * (k + 0.5) / sectors;
    const Eigen::Vector3d p = pie.centre + r.config().lift * n + 0.6 * pie.radius * heading_in_plane(yaw, n);
    const auto q = s.camera.project(p, kW, kH);
    ASSERT_TRUE(q.has_value());
    EXPECT_TRUE(colour_near(img, q->x, q->y, pie.sector_traversable[k] ? st.pie_ok : st.pie_bad)) << "sector " << k;
  }
  // The terrain around is steeper than the hazard limit: red-lit, not the pie's colours.
  const auto far = s.camera.project({5.0, 6.8, ground.height(5.0, 6.8)}, kW, kH);
  ASSERT_TRUE(far.has_value());
  const auto c = img.at(static_cast<int>(far->x), static_cast<int>(far->y));
  const auto hz = rgb8(st.terrain_hazard);
  const double scale = static_cast<double>(c[0]) / hz[0];
  EXPECT_NEAR(c[1], hz[1] * scale, 4);
  EXPECT_NEAR(c[2], hz[2] * scale, 4);
}

RobotBody robot_at(double x, double y, double z, double yaw) {
  RobotBody b;
  b.position = {x, y, z};
  b.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return b;
}

// The body's yellow under any lighting: its hue, not its brightness. Terrain colours
// (flat, steep, hazard) and the sky all fail it.
bool yellowish(const std::array<std::uint8_t, 3>& c) {
  return c[0] > 100 && c[1] > 0.55 * c[0] && c[1] < 0.95 * c[0] && c[2] < 0.35 * c[0];
}

TEST(RenderPixels, RobotIsInFrontOfTheGroundItStandsOn) {
  Renderer r(small());
  const Heightfield ground = plane(10.0, 0.0);
  Scene s;
  s.terrain = &ground;
  s.robot = robot_at(5, 5, 0, 0.3);
  s.camera = top_view(ground);
  const Image img = r.render(s);
  // The middle of the body's top (the heading stripe is at the front).
  const auto q = s.camera.project({5, 5, s.robot->body_height}, kW, kH);
  ASSERT_TRUE(q.has_value());
  const auto c = img.at(static_cast<int>(q->x), static_cast<int>(q->y));
  EXPECT_TRUE(yellowish(c)) << int(c[0]) << "," << int(c[1]) << "," << int(c[2]);
  // Two metres away: ground.
  const auto g = s.camera.project({7, 5, 0}, kW, kH);
  EXPECT_FALSE(yellowish(img.at(static_cast<int>(g->x), static_cast<int>(g->y))));
}

TEST(RenderPixels, RidgeHidesTheRobotBehindIt) {
  // Ground rising into a 2 m ridge across x = 5; the robot stands at x = 7 behind it,
  // seen from x = 1 at eye height 1 m.
  GridGeometry g;
  g.nx = g.ny = 101;
  std::vector<double> hr(static_cast<std::size_t>(g.nx) * g.ny), hf(hr.size(), 0.0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) hr[static_cast<std::size_t>(j) * g.nx + i] = std::max(0.0, 2.0 - 2.0 * std::abs(g.x_of(i) - 5.0));
  const Heightfield ridge(g, hr), flat(g, hf);
  Renderer r(small());
  Scene s;
  s.robot = robot_at(7, 5, 0, kPi / 2);
  s.camera.eye = {1, 5, 1.0};
  s.camera.target = {7, 5, 0.25};
  s.camera.fov_y_deg = 30;
  const auto q = s.camera.project({7, 5, 0.25}, kW, kH);
  ASSERT_TRUE(q.has_value());

  s.terrain = &flat;
  const Image seen = r.render(s);
  const auto c_seen = seen.at(static_cast<int>(q->x), static_cast<int>(q->y));
  EXPECT_TRUE(yellowish(c_seen)) << int(c_seen[0]) << "," << int(c_seen[1]) << "," << int(c_seen[2]);

  s.terrain = &ridge;
  const Image hidden = r.render(s);
  const auto c_hidden = hidden.at(static_cast<int>(q->x), static_cast<int>(q->y));
  EXPECT_FALSE(yellowish(c_hidden)) << int(c_hidden[0]) << "," << int(c_hidden[1]) << "," << int(c_hidden[2]);
  // It is the ridge (the ground's colours), not the sky.
  EXPECT_FALSE(colour_near(hidden, q->x, q->y, r.config().style.background, 10));
}

TEST(RenderPixels, SameSceneGivesIdenticalImages) {
  Renderer r(small());
  const Heightfield ground = plane(10.0, 0.1, -0.05);
  Scene s;
  s.terrain = &ground;
  s.robot = robot_at(4, 4, ground.height(4, 4), 0.5);
  s.trees.push_back({6, 6, 0.2, 4.0, ""});
  s.executed_path = {{1, 1, 0}, {4, 4, 0}};
  s.camera = chase_camera(s.robot->position, 0.5);
  const Image a = r.render(s);
  r.clear_cache();
  const Image b = r.render(s);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_GT(r.last_triangle_count(), 0u);
}

TEST(RenderPixels, ExecutedPathIsBlue) {
  Renderer r(small());
  const Heightfield ground = plane(10.0, 0.0);
  Scene s;
  s.terrain = &ground;
  s.executed_path = {{1, 8, 0}, {9, 8, 0}};
  s.camera = top_view(ground);
  const Image img = r.render(s);
  const auto q = s.camera.project({5, 8, r.config().lift}, kW, kH);
  ASSERT_TRUE(q.has_value());
  EXPECT_TRUE(colour_near(img, q->x, q->y, r.config().style.executed));
}

TEST(RenderConfigTest, RejectsBadFieldsByName) {
  RenderConfig c;
  c.width = 0;
  try {
    c.validate();
    FAIL() << "width = 0 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "width");
  }
  c = RenderConfig{};
  c.samples = 0;
  EXPECT_THROW(c.validate(), InputError);
  c = RenderConfig{};
  c.line_width = -1;
  EXPECT_THROW(Renderer{c}, InputError);
}

}  // namespace
}  // namespace capbench::render
