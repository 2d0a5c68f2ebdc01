#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "../baselines/local_world.hpp"
#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/homotopy.hpp"
#include "plane_map.hpp"

namespace capbench {
namespace {

constexpr double kPi = 3.14159265358979323846;

// TEB's own settings (TebPlannerConfig::teb_defaults in baselines): velocity 2,
// acceleration 1, no via points, BandLm.
TebConfig teb_like() {
  TebConfig t = cap_teb_defaults();
  t.w_velocity = 2.0;
  t.w_acceleration = 1.0;
  t.via_spacing = 0.0;
  return t;
}

PlanningProblem problem(const TerrainMap& map, Pose2 start, double gx, double gy) {
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = start;
  pb.goal_x = gx;
  pb.goal_y = gy;
  return pb;
}

bool same_band(const Band& a, const Band& b) { return a.poses == b.poses && a.dt == b.dt; }

// The smallest distance [m] of the band's poses from (x, y).
double closest(const Band& b, double x, double y) {
  double d = 1e9;
  for (const auto& p : b.poses) d = std::min(d, std::hypot(p[0] - x, p[1] - y));
  return d;
}

// The band's y [m] where it crosses x (linear between poses).
double y_at(const Band& b, double x) {
  for (std::size_t k = 0; k + 1 < b.size(); ++k) {
    const auto &p = b.poses[k], &q = b.poses[k + 1];
    if ((p[0] - x) * (q[0] - x) <= 0.0 && p[0] != q[0]) return p[1] + (x - p[0]) / (q[0] - p[0]) * (q[1] - p[1]);
  }
  return std::nan("");
}

TEST(Homotopy, ClustersAreTreesAtTheirCentres) {
  const TerrainMap map = testing::forest_map(-2, -4, 8, {{2.0, 0.15, 0.3}, {1.0, 2.5, 0.2}});
  const auto c = obstacle_clusters(map);
  ASSERT_EQ(c.size(), 2u);
  // Grid order of the first sample: the tree at y = 0.15 comes first.
  EXPECT_NEAR(c[0].x, 2.0, 0.02);
  EXPECT_NEAR(c[0].y, 0.15, 0.06);
  EXPECT_NEAR(c[1].x, 1.0, 0.02);
  EXPECT_NEAR(c[1].y, 2.5, 0.02);
  EXPECT_LE(c[0].radius, 0.3 + 1e-9);
  EXPECT_GE(c[0].radius, 0.2);
  EXPECT_TRUE(obstacle_clusters(testing::forest_map(-2, -4, 8, {})).empty());
}

TEST(Homotopy, WindingAnglesAreHandComputed) {
  ObstacleCluster o;
  o.x = 2.0;
  o.y = 0.0;
  // Straight through (0, -1) -> (4, -1) below the point: the angle between (-2, -1)
  // and (2, -1), counter-clockwise: pi - 2 atan(1/2).
  const auto below = winding_signature({{0, -1}, {4, -1}}, {o});
  EXPECT_NEAR(below[0], kPi - 2 * std::atan(0.5), 1e-12);
  // From (0, 0) to (4, 0) round the point above and below: -pi and +pi.
  EXPECT_NEAR(winding_signature({{0, 0}, {2, 1}, {4, 0}}, {o})[0], -kPi, 1e-12);
  EXPECT_NEAR(winding_signature({{0, 0}, {2, -1}, {4, 0}}, {o})[0], kPi, 1e-12);
  EXPECT_FALSE(same_class({kPi}, {-kPi}));
  EXPECT_TRUE(same_class({kPi}, {kPi - 0.5}));
}

TEST(Homotopy, SplitMixIsTheReferenceSequence) {
  // splitmix64 from seed 0: the reference generator's first output.
  SplitMix64 r(0);
  EXPECT_EQ(r.next(), 0xE220A8397B1DCDAFull);
  SplitMix64 a(7), b(7);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.uniform(), b.uniform());
}

// One tree on the start-goal line, 0.15 m to the left: exactly the two classes (forward
// roadmap edges cannot wind round it), and the band round each side optimised.
TEST(Homotopy, OneTreeGivesTwoClassesBothOptimised) {
  const double c = 0.15;
  const TerrainMap map = testing::forest_map(-2, -4, 8, {{2.0, c, 0.3}});
  const auto clusters = obstacle_clusters(map);
  ASSERT_EQ(clusters.size(), 1u);
  HomotopyPlanner h(teb_like(), HomotopyConfig{});
  const PlanningProblem pb = problem(map, {0, 0, 0}, 4, 0);
  const TebSolveInfo info = h.plan(pb, {4, 0, 0}, false, {}, nullptr);
  ASSERT_FALSE(info.numerical_failure);
  ASSERT_EQ(h.size(), 2u);
  // From (0, 0) to (4, 0) about the centroid (cx, cy) (about (2, 0.15)): the straight
  // line's winding angle theta, the angle from (-cx, -cy) to (4 - cx, -cy) (for
  // (2, 0.15): atan2(0.6, -3.9775) = 2.9918 rad), and the other side's theta - 2 pi.
  const double cx = clusters[0].x, cy = clusters[0].y;
  const double ax = -cx, ay = -cy, bx = 4 - cx, by = -cy;
  const double theta = std::atan2(ax * by - ay * bx, ax * bx + ay * by);
  EXPECT_NEAR(theta, 2.9918, 1e-3);
  std::vector<double> w{h.signature(0)[0], h.signature(1)[0]};
  std::sort(w.begin(), w.end());
  EXPECT_NEAR(w[0], theta - 2 * kPi, 1e-9);
  EXPECT_NEAR(w[1], theta, 1e-9);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(std::isfinite(h.cost(i)));
    EXPECT_GT(closest(h.band(i).band(), cx, cy), 0.5 + 0.3 - 0.2) << i;  // clear of the trunk
    EXPECT_GE(h.band(i).band().size(), 5u);
  }
  // One band passes right of (below) the tree, the other left of it, each clear of it.
  const std::size_t below = h.signature(0)[0] > 0.0 ? 0 : 1;
  EXPECT_LT(y_at(h.band(below).band(), 2.0), cy - 0.3 - 0.4);
  EXPECT_GT(y_at(h.band(1 - below).band(), 2.0), cy + 0.3 + 0.4);
}

// Which side wins: the band below passes the trunk (y in [-0.15, 0.45] at x = 2) at
// about y = -0.65, the one above at about 0.95, so the one above is 2 (hypot(2, 0.95) -
// hypot(2, 0.65)) = 0.22 m longer. With time weighing as the CAP authors' Scout
// settings have it (weight_optimaltime 80), the final costs differ by that time: the
// side with more room wins. (At TEB's default w_time 1 the time term is weak, and the
// residual obstacle penalty, 8 times grown, decides either way.)
TEST(Homotopy, OneTreeTheSideWithMoreRoomWins) {
  const TerrainMap map = testing::forest_map(-2, -4, 8, {{2.0, 0.15, 0.3}});
  TebConfig t = teb_like();
  t.w_time = 80.0;
  HomotopyPlanner h(t, HomotopyConfig{});
  const PlanningProblem pb = problem(map, {0, 0, 0}, 4, 0);
  for (int k = 0; k < 3; ++k) {
    ASSERT_FALSE(h.plan(pb, {4, 0, 0}, false, {}, nullptr).numerical_failure);
    ASSERT_EQ(h.size(), 2u) << k;
    const std::size_t s = h.selected_index();
    EXPECT_GT(h.signature(s)[0], 0.0) << k;  // the class below (the straight line's)
    EXPECT_LT(y_at(h.band(s).band(), 2.0), 0.15 - 0.3 - 0.4) << k;
    EXPECT_LT(h.cost(s), h.cost(1 - s)) << k;
  }
}

// With a global path the band along it comes first (the original's initial plan), in
// the path's class, and the roadmap adds the other side.
TEST(Homotopy, TheGlobalPathsBandIsACandidate) {
  const TerrainMap map = testing::forest_map(-2, -4, 8, {{2.0, 0.15, 0.3}});
  GlobalPath gp;
  std::vector<Pose2> way;
  std::vector<std::array<double, 2>> poly;
  for (int i = 0; i <= 40; ++i) {
    const double x = 0.1 * i, y = 1.2 * std::sin(kPi * x / 4.0);  // above the tree
    gp.poses.push_back({x, y, 0.0});
    poly.push_back({x, y});
    if (i > 0 && i < 40) way.push_back({x, y, 0.0});
  }
  gp.spacing = 0.1;
  PlanningProblem pb = problem(map, {0, 0, 0}, 4, 0);
  pb.global_path = &gp;
  HomotopyPlanner h(teb_like(), HomotopyConfig{});
  ASSERT_FALSE(h.plan(pb, {4, 0, 0}, false, way, nullptr).numerical_failure);
  ASSERT_EQ(h.size(), 2u);
  const auto path_class = winding_signature(poly, obstacle_clusters(map));
  EXPECT_LT(path_class[0], 0.0);  // clockwise: above
  EXPECT_TRUE(same_class(h.signature(0), path_class));
  EXPECT_FALSE(same_class(h.signature(1), path_class));
}

TEST(Homotopy, TwoTreesGiveUpToThreeClasses) {
  const TerrainMap map = testing::forest_map(-2, -4, 8, {{1.3, 0.1, 0.25}, {3.6, -0.1, 0.25}});
  // A dense roadmap (60 samples, not 15) so that the search meets every way round.
  HomotopyConfig cfg;
  cfg.roadmap_samples = 60;
  HomotopyPlanner all(teb_like(), cfg);
  cfg.classes = 3;
  HomotopyPlanner h(teb_like(), cfg);
  const PlanningProblem pb = problem(map, {0, 0, 0}, 5, 0);
  ASSERT_FALSE(h.plan(pb, {5, 0, 0}, false, {}, nullptr).numerical_failure);
  EXPECT_EQ(h.size(), 3u);
  // Without the cap: below or above each tree, at most 4 ways, at least the 3 above.
  ASSERT_FALSE(all.plan(pb, {5, 0, 0}, false, {}, nullptr).numerical_failure);
  EXPECT_GE(all.size(), 3u);
  EXPECT_LE(all.size(), 4u);
  for (std::size_t i = 0; i < h.size(); ++i)
    for (std::size_t j = i + 1; j < h.size(); ++j) EXPECT_FALSE(same_class(h.signature(i), h.signature(j)));
  // Each entry is a winding about a tree with common ends: +-(about pi), never a full turn.
  for (std::size_t i = 0; i < h.size(); ++i)
    for (double a : h.signature(i)) EXPECT_LT(std::abs(a), 1.2 * kPi);
}

// Replans a few cycles, the robot placed on the selected band's third pose.
std::vector<Band> cycles(HomotopyPlanner& h, const TerrainMap& map, double gx, double gy, int n) {
  std::vector<Band> out;
  Pose2 robot{0, 0, 0};
  for (int k = 0; k < n; ++k) {
    PlanningProblem pb = problem(map, robot, gx, gy);
    pb.state.v = k == 0 ? 0.0 : 0.3;
    const TebSolveInfo info = h.plan(pb, {gx, gy, 0}, false, {}, nullptr);
    EXPECT_FALSE(info.numerical_failure);
    out.push_back(h.selected().band());
    const auto& p = h.selected().band().poses[std::min<std::size_t>(2, h.selected().band().size() - 1)];
    robot = {p[0], p[1], p[2]};
  }
  return out;
}

TEST(Homotopy, TwoPlannersRepeatBitwise) {
  const TerrainMap map = testing::forest_map(-2, -4, 8, testing::scattered_trees());
  HomotopyPlanner a(teb_like(), HomotopyConfig{}), b(teb_like(), HomotopyConfig{});
  const auto ba = cycles(a, map, 5.5, 0, 4), bb = cycles(b, map, 5.5, 0, 4);
  EXPECT_GT(a.size(), 1u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < ba.size(); ++i) EXPECT_TRUE(same_band(ba[i], bb[i])) << i;
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(same_band(a.band(i).band(), b.band(i).band())) << i;
  // reset() restarts the roadmap's seed: the same first plan again.
  a.reset();
  const auto again = cycles(a, map, 5.5, 0, 1);
  EXPECT_TRUE(same_band(again[0], ba[0]));
}

// No obstacle cluster in the exploration rectangle: bitwise the single band, as
// homotopy_classes = 1 and as a lone TebCore (the code before homotopy planning).
void expect_single(const TerrainMap& map) {
  HomotopyConfig one;
  one.classes = 1;
  HomotopyPlanner many(teb_like(), HomotopyConfig{}), single(teb_like(), one);
  TebCore core(teb_like());
  const auto bm = cycles(many, map, 4, 0, 4), bs = cycles(single, map, 4, 0, 4);
  Pose2 robot{0, 0, 0};
  for (int k = 0; k < 4; ++k) {
    PlanningProblem pb = problem(map, robot, 4, 0);
    pb.state.v = k == 0 ? 0.0 : 0.3;
    core.initialise(pb.state, {4, 0, 0}, false, {});
    core.optimise(pb, false, nullptr);
    EXPECT_TRUE(same_band(bm[k], bs[k])) << k;
    EXPECT_TRUE(same_band(bm[k], core.band())) << k;
    const auto& p = core.band().poses[std::min<std::size_t>(2, core.band().size() - 1)];
    robot = {p[0], p[1], p[2]};
  }
  EXPECT_EQ(many.size(), 1u);
}

TEST(Homotopy, NoObstacleIsTheSingleBandBitwise) { expect_single(testing::forest_map(-2, -4, 8, {})); }

TEST(Homotopy, ATreeOutsideTheAreaIsTheSingleBandBitwise) {
  // The rectangle is 5 m wide about y = 0: a tree at y = 3.2 lies outside it.
  const TerrainMap map = testing::forest_map(-2, -4, 8, {{2.0, 3.2, 0.3}});
  ASSERT_EQ(obstacle_clusters(map).size(), 1u);
  expect_single(map);
}

TEST(Homotopy, CapPlansBothClassesAndOneClassIsTheOldPlan) {
  const TerrainMap trees = testing::forest_map(-2, -4, 8, {{2.0, 0.15, 0.3}});
  CapConfig many;
  CapConfig one;
  one.homotopy.classes = 1;
  PlanningProblem pb = problem(trees, {0, 0, 0}, 4, 0);
  CapPlanner p(RobotModel{}, many);
  ASSERT_EQ(p.plan(pb).status, PlanStatus::kOk);
  EXPECT_EQ(p.homotopy().size(), 2u);
  EXPECT_FALSE(same_class(p.homotopy().signature(0), p.homotopy().signature(1)));
  // Without trees in the area: the same trajectory with 5 classes as with 1.
  const TerrainMap flat = testing::forest_map(-2, -4, 8, {{2.0, 3.2, 0.3}});
  pb.map = &flat;
  CapPlanner a(RobotModel{}, many), b(RobotModel{}, one);
  for (int k = 0; k < 3; ++k) {
    const PlanResult ra = a.plan(pb), rb = b.plan(pb);
    ASSERT_EQ(ra.status, PlanStatus::kOk);
    ASSERT_EQ(ra.trajectory.poses.size(), rb.trajectory.poses.size());
    for (std::size_t i = 0; i < ra.trajectory.poses.size(); ++i) {
      EXPECT_EQ(ra.trajectory.poses[i].x, rb.trajectory.poses[i].x);
      EXPECT_EQ(ra.trajectory.poses[i].y, rb.trajectory.poses[i].y);
      EXPECT_EQ(ra.trajectory.poses[i].yaw, rb.trajectory.poses[i].yaw);
    }
    EXPECT_EQ(ra.trajectory.dt, rb.trajectory.dt);
    const auto& q = ra.trajectory.poses[2];
    pb.state.pose = q;
    pb.state.v = 0.3;
  }
}

// The capsizing hook acts on every band, not on the selected one only: on a plane
// tilted 0.3 rad with a tree ahead, each band with f_theta differs from the band of the
// same class without it.
TEST(Homotopy, CapsHookShapesEveryBand) {
  const TerrainMap map = testing::forest_map(-2, -4, 8, {{2.0, 0.15, 0.3}}, 0.3);
  CapConfig with = CapConfig::preset("paper");
  with.tip_margin = 0.4;
  CapConfig without = with;
  without.w_capsize = 0.0;
  CapPlanner a(RobotModel{}, with), b(RobotModel{}, without);
  const PlanningProblem pb = problem(map, {0, 0, 0}, 4, 0);
  ASSERT_EQ(a.plan(pb).status, PlanStatus::kOk);
  ASSERT_EQ(b.plan(pb).status, PlanStatus::kOk);
  ASSERT_EQ(a.homotopy().size(), 2u);
  ASSERT_EQ(b.homotopy().size(), 2u);
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t j = 0; j < 2; ++j)
      if (same_class(a.homotopy().signature(i), b.homotopy().signature(j))) {
        EXPECT_FALSE(same_band(a.homotopy().band(i).band(), b.homotopy().band(j).band())) << i << " " << j;
      }
}

// Plan time of the TEB core and of CAP with 1 and 5 classes on scattered trees
// (printed; the check is that the forest gives several classes).
TEST(Homotopy, ForestPlanTime) {
  const TerrainMap map = testing::forest_map(-2, -4, 8, testing::scattered_trees());
  for (int classes : {1, 5}) {
    HomotopyConfig hc;
    hc.classes = classes;
    HomotopyPlanner teb(teb_like(), hc);
    const auto t0 = std::chrono::steady_clock::now();
    cycles(teb, map, 5.5, 0, 10);
    const double teb_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 10;
    CapConfig cc;
    cc.homotopy = hc;
    CapPlanner cap(RobotModel{}, cc);
    PlanningProblem pb = problem(map, {0, 0, 0}, 5.5, 0);
    const auto t1 = std::chrono::steady_clock::now();
    std::size_t n = 0;
    for (int k = 0; k < 10; ++k) {
      const PlanResult r = cap.plan(pb);
      ASSERT_EQ(r.status, PlanStatus::kOk);
      n = std::max(n, cap.homotopy().size());
      pb.state.pose = r.trajectory.poses[std::min<std::size_t>(2, r.trajectory.poses.size() - 1)];
      pb.state.v = 0.3;
    }
    const double cap_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count() / 10;
    std::printf("forest, %d class(es): TEB %.1f ms/plan (%zu bands), CAP %.1f ms/plan (up to %zu bands)\n", classes,
                teb_ms, teb.size(), cap_ms, n);
    if (classes == 1) {
      EXPECT_EQ(n, 1u);
    } else {
      EXPECT_GT(n, 1u);
    }
  }
}

}  // namespace
}  // namespace capbench
