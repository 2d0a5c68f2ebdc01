// TebCore's switchable departures from teb_local_planner, on hand-built maps with known
// answers: TEB's obstacle association (which samples get a term), the inflation
// residual, one-pass resizing with TEB's recheck, g2o's LM step rule through TebCore's
// validation, and the feasibility check on a band through a tree.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <tuple>
#include <vector>

#include "capbench/planners/teb_core.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {
namespace {

// A flat 6 x 6 m map (0.1 m samples, origin 0) with the listed samples raised 1 m: each
// raised sample, and only it, is an obstacle sample (a 1 m step over 0.1 m).
TerrainMap map_with_samples(const std::vector<std::pair<int, int>>& raised) {
  GridGeometry g;
  g.resolution = 0.1;
  g.nx = g.ny = 61;
  std::vector<double> h(static_cast<std::size_t>(g.nx * g.ny), 0.0);
  for (const auto& [i, j] : raised) h[static_cast<std::size_t>(j * g.nx + i)] = 1.0;
  return TerrainMap(Heightfield(g, std::move(h), "<test>"));
}

// The same flat map with a disc of radius r [m] around (cx, cy) raised (a trunk).
TerrainMap map_with_tree(double cx, double cy, double r) {
  std::vector<std::pair<int, int>> raised;
  for (int j = 0; j <= 60; ++j)
    for (int i = 0; i <= 60; ++i)
      if (std::hypot(0.1 * i - cx, 0.1 * j - cy) <= r + 1e-9) raised.emplace_back(i, j);
  return map_with_samples(raised);
}

TEST(TebObstacleAssociation, TebRuleLinksTheCloseSamplesAndTheNearestOnEachSide) {
  // Pose (3, 3) heading +x, min_obstacle_dist 0.5: forced below 0.75 m, cut-off 2.5 m.
  //   B (3.0, 2.4) d 0.60 forced; A (3.5, 3.0) d 0.50 forced (on the heading line);
  //   C (3.0, 4.0) d 1.00 left; D (2.0, 4.5) d 1.80 left, farther than C;
  //   E (4.5, 2.0) d 1.80 right; G (5.0, 3.0) d 2.00 on the heading line: right, farther than E;
  //   F (1.0, 1.0) d 2.83 beyond the cut-off.
  const TerrainMap map = map_with_samples({{35, 30}, {30, 24}, {30, 40}, {20, 45}, {45, 20}, {50, 30}, {10, 10}});
  ASSERT_EQ(map.obstacle_count(), 7u);
  TebConfig c;
  ASSERT_EQ(c.obstacle_association, TebObstacleAssociation::kTeb);  // the default
  const std::array<double, 3> pose{3.0, 3.0, 0.0};
  const auto got = TebCore(c).associated_obstacles(map, pose);
  // Forced ones in row order (B's row 24 before A's row 30), then left, then right.
  const std::vector<Eigen::Vector2d> want{{3.0, 2.4}, {3.5, 3.0}, {3.0, 4.0}, {4.5, 2.0}};
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) {
    EXPECT_NEAR(got[k].x(), want[k].x(), 1e-12) << k;
    EXPECT_NEAR(got[k].y(), want[k].y(), 1e-12) << k;
  }
  // Turned to -x, the sides swap: left (y < 3) holds E, right C (D and G, the latter on
  // the heading line, are farther): the same samples, the side pair in the other order.
  const auto turned = TebCore(c).associated_obstacles(map, {3.0, 3.0, M_PI});
  ASSERT_EQ(turned.size(), 4u);
  EXPECT_NEAR(turned[2].x(), 4.5, 1e-12);  // left: E
  EXPECT_NEAR(turned[2].y(), 2.0, 1e-12);
  EXPECT_NEAR(turned[3].x(), 3.0, 1e-12);  // right: C
  EXPECT_NEAR(turned[3].y(), 4.0, 1e-12);
  // Factors: inclusion 2.5 (1.25 m) also forces C; cut-off 1.5 (0.75 m) drops D, E, G.
  c.obstacle_inclusion_factor = 2.5;
  c.obstacle_cutoff_factor = 1.5;
  const auto wide = TebCore(c).associated_obstacles(map, pose);
  ASSERT_EQ(wide.size(), 3u);  // B, A, C, no side candidates left
  EXPECT_NEAR(wide[2].y(), 4.0, 1e-12);
  // nearest: A alone.
  c.obstacle_association = TebObstacleAssociation::kNearest;
  const auto one = TebCore(c).associated_obstacles(map, pose);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0].x(), 3.5, 1e-12);
  EXPECT_NEAR(one[0].y(), 3.0, 1e-12);
}

// Records the cost functions TebCore adds.
class RecordingSink final : public TermSink {
 public:
  void add(ceres::CostFunction* cost, std::initializer_list<double*>) override { costs.emplace_back(cost); }
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
};

TEST(TebObstacleTerms, InflationResidualIsTebsBufferZone) {
  // One sample at (3.5, 3.0); band pose 1 at (3.1, 3.0): d = 0.4.
  const TerrainMap map = map_with_samples({{35, 30}});
  TebConfig c;
  TebCore core(c);
  core.band().poses = {{2.0, 3.0, 0.0}, {3.1, 3.0, 0.0}, {4.5, 3.0, 0.0}};
  core.band().dt = {0.3, 0.3};
  RecordingSink sink;
  core.add_obstacle_terms(sink, map, 1, 50.0);
  ASSERT_EQ(sink.costs.size(), 1u);
  ASSERT_EQ(sink.costs[0]->num_residuals(), 2);
  double r[2];
  const double* p[] = {core.band().poses[1].data()};
  ASSERT_TRUE(sink.costs[0]->Evaluate(p, r, nullptr));
  // sqrt(50) (0.5 + 0.05 - 0.4) and sqrt(0.1) (0.6 - 0.4): no margin on the inflation.
  EXPECT_NEAR(r[0], std::sqrt(50.0) * 0.15, 1e-9);
  EXPECT_NEAR(r[1], std::sqrt(0.1) * 0.2, 1e-9);
  // At d = 0.58: the clearance hinge is off (0.58 > 0.55), the buffer still on.
  core.band().poses[1] = {2.92, 3.0, 0.0};
  ASSERT_TRUE(sink.costs[0]->Evaluate(p, r, nullptr));
  EXPECT_EQ(r[0], 0.0);
  EXPECT_NEAR(r[1], std::sqrt(0.1) * 0.02, 1e-9);
  // As TEB: no inflation residual when inflation_dist <= min_obstacle_dist, nor (here)
  // with w_inflation 0.
  for (const auto& [dist, w] : std::vector<std::pair<double, double>>{{0.5, 0.1}, {0.6, 0.0}}) {
    TebConfig d = c;
    d.inflation_dist = dist;
    d.w_inflation = w;
    TebCore plain(d);
    plain.band() = core.band();
    RecordingSink s2;
    plain.add_obstacle_terms(s2, map, 1, 50.0);
    ASSERT_EQ(s2.costs.size(), 1u);
    EXPECT_EQ(s2.costs[0]->num_residuals(), 1);
  }
}

// On a map without obstacle samples, association and inflation add nothing: the plan is
// the same, bit for bit, with the defaults as with nearest and w_inflation 0; with
// trees, the two differ (so the comparison can fail).
TEST(TebObstacleTerms, ObstacleFreePlansAreBitwiseThoseOfTheEarlierRule) {
  const TerrainMap flat = map_with_samples({});
  const TerrainMap tree = map_with_tree(3.0, 3.1, 0.2);
  for (TebSolver solver : {TebSolver::kCeres, TebSolver::kBandLm}) {
    for (const TerrainMap* map : {&flat, &tree}) {
      TebConfig now;
      now.solver = solver;
      TebConfig before = now;
      before.obstacle_association = TebObstacleAssociation::kNearest;
      before.w_inflation = 0.0;
      PlanningProblem pb;
      pb.map = map;
      pb.state.pose = {1.0, 3.0, 0.0};
      pb.goal_x = 5.0;
      pb.goal_y = 3.0;
      const auto plan = [&](const TebConfig& c) {
        TebCore core(c);
        core.initialise(pb.state, {pb.goal_x, pb.goal_y, 0.0}, false);
        const TebSolveInfo info = core.optimise(pb, false, nullptr);
        EXPECT_FALSE(info.numerical_failure);
        return core.band();
      };
      const Band a = plan(now), b = plan(before);
      const bool same = a.poses == b.poses && a.dt == b.dt;
      if (map == &flat) {
        EXPECT_TRUE(same) << "solver " << static_cast<int>(solver);
      } else {
        EXPECT_FALSE(same) << "solver " << static_cast<int>(solver);
      }
    }
  }
}

TEST(TebResize, OnePassWithTebsRecheckSplitsAGapFully) {
  // One gap of 1.3 s (dt_ref 0.3, hysteresis 0.1): TEB's pass splits 1.3 -> 0.65 + 0.65,
  // rechecks gap 0 and splits it to 0.325 + 0.325, then splits the last 0.65: four gaps
  // of 0.325 s, poses every 0.325 m along x.
  const auto run = [](int passes, TebResizeRule rule, std::vector<double> dt) {
    TebConfig c;
    c.resize_passes = passes;
    c.resize_rule = rule;
    TebCore core(c);
    double x = 0.0;
    core.band().poses = {{0.0, 0.0, 0.0}};
    for (double d : dt) x += d, core.band().poses.push_back({x, 0.0, 0.0});
    core.band().dt = dt;
    core.resize();
    return core.band();
  };
  const Band teb = run(1, TebResizeRule::kTeb, {1.3});
  EXPECT_EQ(teb.dt, (std::vector<double>{0.325, 0.325, 0.325, 0.325}));
  ASSERT_EQ(teb.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(teb.poses[k][0], 0.325 * static_cast<double>(k), 1e-12);
  // capbench's pass has no recheck: 1.3 -> 0.65 + 0.65, then the second 0.65 splits.
  EXPECT_EQ(run(1, TebResizeRule::kCapbench, {1.3}).dt, (std::vector<double>{0.65, 0.325, 0.325}));
  // Its default 100 passes reach TEB's single pass here.
  EXPECT_EQ(run(100, TebResizeRule::kCapbench, {1.3}).dt, teb.dt);
  // The last gap's surplus: TEB sets the gap to dt_ref (0.5 -> 0.3), capbench keeps it.
  EXPECT_EQ(run(1, TebResizeRule::kTeb, {0.3, 0.5}).dt, (std::vector<double>{0.3, 0.3}));
  EXPECT_EQ(run(1, TebResizeRule::kCapbench, {0.3, 0.5}).dt, (std::vector<double>{0.3, 0.5}));
  // A surplus moves on from gap to gap, and TEB drops it at the end.
  EXPECT_EQ(run(1, TebResizeRule::kTeb, {0.5, 0.3, 0.3}).dt, (std::vector<double>{0.3, 0.3, 0.3}));
  const Band kept = run(1, TebResizeRule::kCapbench, {0.5, 0.3, 0.3});
  ASSERT_EQ(kept.dt.size(), 3u);
  EXPECT_EQ(kept.dt[1], 0.3);
  EXPECT_NEAR(kept.dt[2], 0.5, 1e-15);
}

TEST(TebConfigRules, QuadraticLineSearchNeedsBandLmsCeresRule) {
  TebConfig c;
  c.lm_line_search = LmLineSearch::kQuadratic;
  for (const auto& [solver, rule, ok] : {std::tuple{TebSolver::kCeres, LmStepRule::kCeres, false},
                                         std::tuple{TebSolver::kBandLm, LmStepRule::kG2o, false},
                                         std::tuple{TebSolver::kBandLm, LmStepRule::kCeres, true}}) {
    c.solver = solver;
    c.lm_step_rule = rule;
    if (ok) {
      EXPECT_NO_THROW(c.validate("cap"));
      continue;
    }
    try {
      c.validate("cap");
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "cap.lm_line_search");
    }
  }
}

TEST(TebConfigRules, G2oStepRuleNeedsBandLm) {
  TebConfig c;
  c.lm_step_rule = LmStepRule::kG2o;
  c.solver = TebSolver::kCeres;
  try {
    c.validate("teb");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "teb.lm_step_rule");
  }
  c.solver = TebSolver::kBandLm;
  EXPECT_NO_THROW(c.validate("cap"));
  // And it plans: a straight band on a flat map, ending at the goal.
  const TerrainMap flat = map_with_samples({});
  PlanningProblem pb;
  pb.map = &flat;
  pb.state.pose = {1.0, 3.0, 0.0};
  TebCore core(c);
  core.initialise(pb.state, {4.0, 3.0, 0.0}, false);
  const TebSolveInfo info = core.optimise(pb, false, nullptr);
  EXPECT_FALSE(info.numerical_failure);
  EXPECT_GT(info.lm_iterations, 0);
  EXPECT_NEAR(core.band().poses.back()[0], 4.0, 1e-12);
}

// Each switch in a real plan past a tree: finite, ends at the goal, clear of the trunk
// by more than the feasibility radius, and different from the default plan.
TEST(TebSwitches, EachPlansPastATreeAndChangesThePlan) {
  const TerrainMap map = map_with_tree(3.0, 3.3, 0.2);
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = {1.0, 3.0, 0.0};
  const auto plan = [&](const TebConfig& c) {
    TebCore core(c);
    core.initialise(pb.state, {5.0, 3.0, 0.0}, false);
    EXPECT_FALSE(core.optimise(pb, false, nullptr).numerical_failure);
    TebConfig check = c;
    check.feasibility_check_poses = 1000;
    TebCore checker(check);
    checker.band() = core.band();
    EXPECT_TRUE(checker.feasible(pb));
    EXPECT_NEAR(core.band().poses.back()[0], 5.0, 1e-12);
    return core.band();
  };
  TebConfig base;
  base.solver = TebSolver::kBandLm;
  const Band ref = plan(base);
  std::vector<TebConfig> variants(3, base);
  variants[0].velocity_sign = TebVelocitySign::kSmooth;
  variants[1].resize_passes = 1;
  variants[1].resize_rule = TebResizeRule::kTeb;
  variants[2].lm_step_rule = LmStepRule::kG2o;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const Band b = plan(variants[v]);
    EXPECT_FALSE(b.poses == ref.poses && b.dt == ref.dt) << v;
  }
}

TEST(TebFeasibility, ABandThroughATreeFailsFromThePoseThatTouchesIt) {
  // A trunk of radius 0.2 m at (3, 3): its samples reach x = 2.8. Poses every 0.3 m from
  // x = 1: pose 4 (x 2.2) is 0.6 m from the trunk, pose 5 (x 2.5) 0.3 m < 0.35 m.
  const TerrainMap map = map_with_tree(3.0, 3.0, 0.2);
  PlanningProblem pb;
  pb.map = &map;
  TebConfig c;
  EXPECT_EQ(c.feasibility_check_poses, 5);  // TEB's feasibility_check_no_poses
  c.feasibility_check_poses = 0;
  TebCore core(c);
  for (int k = 0; k < 14; ++k) core.band().poses.push_back({1.0 + 0.3 * k, 3.0, 0.0});
  core.band().dt.assign(13, 0.3);
  EXPECT_TRUE(core.feasible(pb));  // 0: no check
  EXPECT_TRUE(core.feasible(pb, 4));
  EXPECT_FALSE(core.feasible(pb, 5));
  EXPECT_FALSE(core.feasible(pb, 1000));  // beyond the band: every pose
  // Two poses 3 m apart on either side of the trunk, both clear: the points TEB inserts
  // between them (ceil(3 / 0.35) - 1 = 8) find it.
  core.band().poses = {{1.5, 3.0, 0.0}, {4.5, 3.0, 0.0}, {5.0, 3.0, 0.0}};
  core.band().dt = {3.0, 0.5};
  EXPECT_FALSE(core.feasible(pb, 1));
  // Tilted to (4.5, 4): the segment passes 1.5 / sqrt(10) = 0.47 m from the centre; of its
  // 9 inserted points, (3.0, 3.5) is 0.3 m from the sample (3.0, 3.2): infeasible.
  core.band().poses[1] = {4.5, 4.0, 0.0};
  EXPECT_FALSE(core.feasible(pb, 1));
  core.band().poses[1] = {4.5, 5.0, 0.0};  // 3 / sqrt(13) = 0.83 m from the centre
  EXPECT_TRUE(core.feasible(pb, 1));
  // Off the map.
  core.band().poses[1] = {6.5, 3.0, 0.0};
  EXPECT_FALSE(core.feasible(pb, 1));
  // An empty band is infeasible when checked.
  core.reset();
  EXPECT_FALSE(core.feasible(pb, 5));
}

}  // namespace
}  // namespace capbench
