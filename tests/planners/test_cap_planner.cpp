#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/cap_terms.hpp"
#include "capbench/planners/traversable_orientation.hpp"
#include "capbench/worlds/error.hpp"
#include "plane_map.hpp"

namespace capbench {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct PlanRun {
  PlanResult res;
  std::vector<CapPoseInfo> diag;
  double traversable_fraction() const {
    int n = 0;
    for (const auto& d : diag) n += d.H > 0;
    return diag.empty() ? 0.0 : static_cast<double>(n) / diag.size();
  }
};

PlanRun plan_once(const TerrainMap& map, const RobotModel& m, const CapConfig& c, Pose2 start, double gx, double gy,
                  std::optional<double> gyaw = std::nullopt) {
  CapPlanner p(m, c);
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = start;
  pb.goal_x = gx;
  pb.goal_y = gy;
  pb.goal_yaw = gyaw;
  PlanRun r;
  r.res = p.plan(pb);
  r.diag = p.diagnostics();
  return r;
}

void print(const PlanRun& r, const char* label) {
  std::printf("%s: status %s poses %zu duration %.3f length %.3f trav %.3f\n", label, to_string(r.res.status).c_str(),
              r.res.trajectory.poses.size(), r.res.trajectory.duration(), r.res.trajectory.length(),
              r.traversable_fraction());
}

TEST(CapPlanner, FlatGroundStraightAndTimed) {
  const TerrainMap map = testing::plane_map(0.0, 0.0, 0, 0, 12, 4);
  const CapConfig c;
  const PlanRun r = plan_once(map, RobotModel{}, c, {1, 2, 0}, 11, 2, 0.0);
  print(r, "flat");
  ASSERT_EQ(r.res.status, PlanStatus::kOk);
  const auto& tr = r.res.trajectory;
  double lateral = 0;
  for (const auto& p : tr.poses) lateral = std::max(lateral, std::abs(p.y - 2.0));
  EXPECT_LT(lateral, 0.05);
  const double ideal = 10.0 / 0.8 + 0.8 / 0.5;  // cruise at v_max plus the two ramps' lost time
  EXPECT_NEAR(tr.duration(), ideal, 0.1 * ideal);
  double vmax = 0, amax = 0;
  std::vector<double> v;
  v.push_back(0.0);
  for (std::size_t k = 0; k < tr.dt.size(); ++k)
    v.push_back(std::hypot(tr.poses[k + 1].x - tr.poses[k].x, tr.poses[k + 1].y - tr.poses[k].y) / tr.dt[k]);
  v.push_back(0.0);
  for (double x : v) vmax = std::max(vmax, x);
  for (std::size_t k = 0; k + 1 < tr.dt.size(); ++k)
    amax = std::max(amax, std::abs(v[k + 2] - v[k + 1]) * 2.0 / (tr.dt[k] + tr.dt[k + 1]));
  amax = std::max({amax, v[1] / tr.dt.front(), v[v.size() - 2] / tr.dt.back()});
  std::printf("flat: duration %.3f ideal %.3f lateral %.4f vmax %.4f amax %.4f\n", tr.duration(), ideal, lateral, vmax,
              amax);
  EXPECT_LE(vmax, 0.8);
  EXPECT_LE(amax, 0.5);
}

TEST(CapPlanner, SteepPlaneCapsizingTermMakesTheDifference) {
  const double slope = 37.0 * kPi / 180.0;
  const TerrainMap map = testing::plane_map(slope, kPi / 2, -5, -1, 10, 10);
  const Pose2 start{0, 0, kPi / 2 + 0.6};
  // tip_margin 0 is the paper's term exactly; with the default margin the band aims at
  // the narrower intervals of a plane 37 deg + the margin steep, and a few poses near
  // the fixed start heading may stay outside Eq. 8's set.
  for (const double margin : {0.0, CapConfig{}.tip_margin})
    for (const char* preset : {"contact", "paper"}) {
      const RobotModel m = RobotModel::preset(preset, RobotSpec{});
      CapConfig cap;
      cap.tip_margin = margin;
      CapConfig teb = cap;
      teb.w_capsize = 0.0;
      const PlanRun a = plan_once(map, m, cap, start, 0, 8);
      const PlanRun b = plan_once(map, m, teb, start, 0, 8);
      std::printf("[%s, tip_margin %.2f]\n", preset, margin);
      print(a, "  cap");
      print(b, "  w_capsize=0");
      ASSERT_EQ(a.res.status, PlanStatus::kOk);
      ASSERT_EQ(b.res.status, PlanStatus::kOk);
      if (std::string(preset) == "contact") {
        if (margin == 0.0) {
          EXPECT_EQ(a.traversable_fraction(), 1.0);
        } else {
          EXPECT_GE(a.traversable_fraction(), 0.9);
        }
        EXPECT_LT(b.traversable_fraction(), 0.1);
      } else {
        // The paper's body size believes every heading safe at 37 deg (L < w/2 < l/2).
        EXPECT_EQ(a.traversable_fraction(), 1.0);
        EXPECT_EQ(b.traversable_fraction(), 1.0);
      }
      EXPECT_NEAR(a.res.trajectory.poses.back().x, 0.0, 1e-9);
      EXPECT_NEAR(a.res.trajectory.poses.back().y, 8.0, 1e-9);
    }
}

TEST(CapPlanner, DeterministicAndWarmStarted) {
  const TerrainMap map = testing::plane_map(0.2, 0.5, 0, 0, 8, 8);
  CapPlanner a(RobotModel{}, CapConfig{}), b(RobotModel{}, CapConfig{});
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = {1, 1, 0.3};
  pb.goal_x = 7;
  pb.goal_y = 6;
  const auto ra = a.plan(pb), rb = b.plan(pb);
  ASSERT_EQ(ra.status, PlanStatus::kOk);
  ASSERT_EQ(ra.trajectory.poses.size(), rb.trajectory.poses.size());
  for (std::size_t k = 0; k < ra.trajectory.poses.size(); ++k) {
    EXPECT_EQ(ra.trajectory.poses[k].x, rb.trajectory.poses[k].x);
    EXPECT_EQ(ra.trajectory.poses[k].yaw, rb.trajectory.poses[k].yaw);
  }
  // Replan 1 s later from the band's own pose: the warm start keeps the goal and the
  // remaining duration shrinks by about that second.
  PlanningProblem next = pb;
  next.state.pose = ra.trajectory.at_time(1.0);
  const Pose2 p0 = ra.trajectory.at_time(0.95), p1 = ra.trajectory.at_time(1.05);
  next.state.v = std::hypot(p1.x - p0.x, p1.y - p0.y) / 0.1;  // the robot is moving
  const auto rn = a.plan(next);
  ASSERT_EQ(rn.status, PlanStatus::kOk);
  EXPECT_NEAR(rn.trajectory.poses.back().x, 7, 1e-9);
  EXPECT_NEAR(rn.trajectory.poses.back().y, 6, 1e-9);
  EXPECT_NEAR(rn.trajectory.duration(), ra.trajectory.duration() - 1.0, 0.3);
  EXPECT_EQ(rn.trajectory.poses.front().x, next.state.pose.x);
}

TEST(CapPlanner, GoalBeyondTheLocalMapIsClampedToItsEdge) {
  const TerrainMap map = testing::plane_map(0.0, 0.0, 0, 0, 8, 8);
  CapPlanner p(RobotModel{}, CapConfig{});
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = {4, 4, 0};
  pb.goal_x = 14;
  pb.goal_y = 4;
  const auto r = p.plan(pb);
  ASSERT_EQ(r.status, PlanStatus::kOk);
  EXPECT_TRUE(p.goal_clamped());
  EXPECT_NEAR(p.local_goal().x, 8 - CapConfig{}.goal.margin, 1e-9);
  EXPECT_NEAR(r.trajectory.poses.back().x, p.local_goal().x, 1e-9);
}

TEST(CapPlanner, BadInputIsAStatusOrAnInputError) {
  const TerrainMap map = testing::plane_map(0.0, 0.0, 0, 0, 8, 8);
  CapPlanner p(RobotModel{}, CapConfig{});
  PlanningProblem pb;
  pb.state.pose = {4, 4, 0};
  pb.goal_x = 6;
  pb.goal_y = 4;
  EXPECT_EQ(p.plan(pb).status, PlanStatus::kInfeasibleStart);  // no map
  pb.map = &map;
  pb.state.pose.x = std::nan("");
  EXPECT_EQ(p.plan(pb).status, PlanStatus::kInfeasibleStart);
  pb.state.pose = {-3, 4, 0};
  const auto off = p.plan(pb);
  EXPECT_EQ(off.status, PlanStatus::kInfeasibleStart);
  EXPECT_NE(off.message.find("outside"), std::string::npos);
  pb.state.pose = {4, 4, 0};
  pb.goal_x = std::numeric_limits<double>::infinity();
  EXPECT_EQ(p.plan(pb).status, PlanStatus::kNoSolution);
  // NaN in a map cannot get that far: the heightfield refuses it.
  GridGeometry g;
  g.nx = g.ny = 3;
  std::vector<double> h(9, 0.0);
  h[4] = std::nan("");
  EXPECT_THROW(Heightfield(g, h, "<test>"), InputError);
  // Non-positive robot dimension, negative weight.
  RobotModel bad{0.583, -0.5, 0.35};
  EXPECT_THROW(CapPlanner(bad, CapConfig{}), InputError);
  CapConfig c;
  c.w_capsize = -1;
  try {
    CapPlanner q(RobotModel{}, c);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "cap.w_capsize");
  }
}

TEST(CapConfig, SetValidatesAndNamesTheField) {
  CapConfig c;
  c.set("w_capsize", "0");
  EXPECT_EQ(c.w_capsize, 0.0);
  c.set("outer_iterations", "6");
  EXPECT_EQ(c.teb.outer_iterations, 6);
  c.set("variogram_range_cells", "4.5");
  EXPECT_EQ(c.gnf.variogram_range_cells, 4.5);
  const auto field_of = [&](const std::string& k, const std::string& v) {
    try {
      CapConfig d;
      d.set(k, v);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "<cli>");
      return e.field();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of("dt_ref", "-0.1"), "cap.dt_ref");
  EXPECT_EQ(field_of("v_max", "fast"), "cap.v_max");
  EXPECT_EQ(field_of("outer_iterations", "2.5"), "cap.outer_iterations");
  EXPECT_EQ(field_of("no_such_key", "1"), "cap.no_such_key");
  EXPECT_EQ(field_of("w_obstacle", "-3"), "cap.w_obstacle");
  const auto keys = CapConfig::keys();
  for (const char* k : {"solver", "w_segment_rise", "segment_terms", "model", "fit_radius", "dt_ref"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
}

// cap.solver = band_lm (BandLm instead of ceres::Solve): the same terms and step rule on a
// banded factorisation. Flat ground gives the straight, timed band; on the 37 deg plane
// the capsizing term makes the difference, as with Ceres.
TEST(CapPlanner, BandLmSolverPlansTheFlatLineAndTheSteepPlane) {
  CapConfig c;
  c.set("solver", "ceres");
  EXPECT_EQ(c.teb.solver, TebSolver::kCeres);
  c.set("solver", "band_lm");
  EXPECT_EQ(c.teb.solver, TebSolver::kBandLm);
  const TerrainMap flat = testing::plane_map(0.0, 0.0, 0, 0, 12, 4);
  const PlanRun r = plan_once(flat, RobotModel{}, c, {1, 2, 0}, 11, 2, 0.0);
  print(r, "band_lm flat");
  ASSERT_EQ(r.res.status, PlanStatus::kOk);
  double lateral = 0;
  for (const auto& p : r.res.trajectory.poses) lateral = std::max(lateral, std::abs(p.y - 2.0));
  EXPECT_LT(lateral, 0.05);
  EXPECT_NEAR(r.res.trajectory.duration(), 10.0 / 0.8 + 0.8 / 0.5, 0.1 * (10.0 / 0.8 + 0.8 / 0.5));

  const TerrainMap steep = testing::plane_map(37.0 * kPi / 180.0, kPi / 2, -5, -1, 10, 10);
  c.tip_margin = 0.0;
  CapConfig off = c;
  off.w_capsize = 0.0;
  const PlanRun a = plan_once(steep, RobotModel{}, c, {0, 0, kPi / 2 + 0.6}, 0, 8);
  const PlanRun b = plan_once(steep, RobotModel{}, off, {0, 0, kPi / 2 + 0.6}, 0, 8);
  print(a, "band_lm steep cap");
  print(b, "band_lm steep w_capsize=0");
  ASSERT_EQ(a.res.status, PlanStatus::kOk);
  EXPECT_EQ(a.traversable_fraction(), 1.0);
  EXPECT_LT(b.traversable_fraction(), 0.1);
  EXPECT_THROW(c.set("solver", "gauss_newton"), InputError);
  // The previous release's spelling stays an alias: 0 = ceres, 1 = band_lm.
  c.set("band_lm", "0");
  EXPECT_EQ(c.teb.solver, TebSolver::kCeres);
  c.set("band_lm", "1");
  EXPECT_EQ(c.teb.solver, TebSolver::kBandLm);
  EXPECT_THROW(c.set("band_lm", "2"), InputError);
}

bool same_plan(const PlanResult& a, const PlanResult& b) {
  if (a.status != b.status || a.trajectory.poses.size() != b.trajectory.poses.size()) return false;
  for (std::size_t k = 0; k < a.trajectory.poses.size(); ++k) {
    const Pose2 &p = a.trajectory.poses[k], &q = b.trajectory.poses[k];
    if (p.x != q.x || p.y != q.y || p.yaw != q.yaw) return false;
  }
  return a.trajectory.dt == b.trajectory.dt;
}

// Ridges across the way, 0.5 m apart (about the Scout's wheelbase, 0.498 m), 9 cm high:
// the Kriged normal under the pose centre tilts up to 41 deg along x, the plane of the
// four contacts at most 2.3 deg (measured with PoseNormal along y = 4).
TerrainMap corrugated() {
  return TerrainMap(
      testing::sampled(0, 0, 8, 8, 0.1, [](double x, double) { return 0.09 * std::sin(2.0 * kPi * x / 0.5); }));
}

TEST(CapPlanner, NormalKrigedIsTheDefaultPlanAndTheContactPlaneSeesPastShortRidges) {
  const TerrainMap map = corrugated();
  ASSERT_EQ(map.obstacle_count(), 0u);
  const Pose2 start{1.0, 4.0, 0.0};
  CapConfig kriged;
  kriged.set("normal", "kriged");
  CapConfig contact;
  contact.set("normal", "contact_plane");
  const PlanRun d = plan_once(map, RobotModel{}, CapConfig{}, start, 7.0, 4.0);
  const PlanRun k = plan_once(map, RobotModel{}, kriged, start, 7.0, 4.0);
  const PlanRun c = plan_once(map, RobotModel{}, contact, start, 7.0, 4.0);
  print(d, "ridges default");
  print(c, "ridges contact_plane");
  ASSERT_EQ(d.res.status, PlanStatus::kOk);
  ASSERT_EQ(c.res.status, PlanStatus::kOk);
  EXPECT_TRUE(same_plan(d.res, k.res));  // capbench's default is the Kriged normal, bitwise
  EXPECT_FALSE(same_plan(d.res, c.res));
  // On the default band the Kriged normal splits the headings of the poses on the
  // ridges' flanks (so f_theta acts there); the contact plane splits none, and its band
  // drives straight over the ridges.
  const GroundNormalField field(map, CapConfig{}.gnf);
  const PoseNormal centre(field), plane(field, RobotModel{});
  int split_centre = 0, split_plane = 0;
  for (const auto& p : d.res.trajectory.poses) {
    split_centre += !TraversableOrientation(centre(p.x, p.y, p.yaw), RobotModel{}, kriged.tip_margin).all_traversable();
    split_plane += !TraversableOrientation(plane(p.x, p.y, p.yaw), RobotModel{}, kriged.tip_margin).all_traversable();
  }
  double turn = 0.0;
  for (const auto& p : c.res.trajectory.poses) turn = std::max(turn, std::abs(wrap_angle(p.yaw)));
  std::printf("ridges: %d of %zu poses split by the Kriged normal, %d by the contact plane; contact_plane band "
              "turns at most %.3g rad\n",
              split_centre, d.res.trajectory.poses.size(), split_plane, turn);
  EXPECT_GE(split_centre, 5);
  EXPECT_EQ(split_plane, 0);
  EXPECT_LT(turn, 1e-3);
  // The paper preset is the contact plane; with the Kriged normal it plans otherwise.
  CapConfig paper_kriged = CapConfig::preset("paper");
  paper_kriged.set("normal", "kriged");
  const PlanRun p = plan_once(map, RobotModel{}, CapConfig::preset("paper"), start, 7.0, 4.0);
  const PlanRun pk = plan_once(map, RobotModel{}, paper_kriged, start, 7.0, 4.0);
  ASSERT_EQ(p.res.status, PlanStatus::kOk);
  EXPECT_FALSE(same_plan(p.res, pk.res));
}

TEST(CapPlanner, OnATiltedPlaneBothNormalsPlanTheSameBand) {
  // The 37 deg plane of SteepPlaneCapsizingTermMakesTheDifference: the contact plane is
  // the plane itself, so f_theta classifies alike and the bands agree to round-off.
  const TerrainMap map = testing::plane_map(37.0 * kPi / 180.0, kPi / 2, -5, -1, 10, 10);
  const Pose2 start{0, 0, kPi / 2 + 0.6};
  CapConfig kriged;
  kriged.tip_margin = 0.0;
  CapConfig contact = kriged;
  contact.normal = CapNormal::kContactPlane;
  const PlanRun a = plan_once(map, RobotModel{}, kriged, start, 0, 8);
  const PlanRun b = plan_once(map, RobotModel{}, contact, start, 0, 8);
  ASSERT_EQ(a.res.status, PlanStatus::kOk);
  ASSERT_EQ(b.res.status, PlanStatus::kOk);
  EXPECT_EQ(b.traversable_fraction(), 1.0);
  ASSERT_EQ(a.res.trajectory.poses.size(), b.res.trajectory.poses.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.res.trajectory.poses.size(); ++i) {
    const Pose2 &p = a.res.trajectory.poses[i], &q = b.res.trajectory.poses[i];
    worst = std::max({worst, std::hypot(p.x - q.x, p.y - q.y), std::abs(wrap_angle(p.yaw - q.yaw))});
  }
  std::printf("tilted plane: largest pose difference kriged vs contact_plane %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(CapPlanner, KeepsClearOfObstacles) {
  // A 0.4 m pillar on the straight line: the band bends around it.
  const TerrainMap map(testing::sampled(
      0, 0, 10, 4, 0.1, [](double x, double y) { return std::hypot(x - 5.0, y - 2.0) < 0.2 ? 3.0 : 0.0; }));
  ASSERT_GT(map.obstacle_count(), 0u);
  CapPlanner p(RobotModel{}, CapConfig{});
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = {1, 2.1, 0};
  pb.goal_x = 9;
  pb.goal_y = 2.1;
  const auto r = p.plan(pb);
  ASSERT_EQ(r.status, PlanStatus::kOk);
  double closest = 1e9;
  for (const auto& q : r.trajectory.poses) closest = std::min(closest, map.clearance(q.x, q.y));
  std::printf("obstacle: closest pose %.3f m from an obstacle sample\n", closest);
  EXPECT_GT(closest, 0.4);
}
}  // namespace
}  // namespace capbench
