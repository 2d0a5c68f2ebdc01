// `capbench render --episode DIR --at T | --at-event` and the snapshot library: an
// episode folder written by hand (summary.json, timeseries.csv, trajectories.csv in
// episode_output.cpp's formats) on a flat world, rendered through real EGL, pixels
// read back from the PNG at points projected with the CLI's own camera.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../support/run_cli.hpp"
#include "capbench/experiments/snapshots.hpp"
#include "capbench/render/renderer.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/png_io.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {
namespace {

using testing::count_lines;
using testing::run_cli;
using testing::source_dir;
using testing::TempDir;

constexpr int kSize = 400;  // [px] square snapshots
constexpr double kPi = 3.14159265358979323846;

std::string flat_world_yaml(const std::string& name = "flat20") {
  return "name: " + name + "\nrobot: " + source_dir() +
         "/worlds/robots/scout2.yaml\nterrain: {generator: plane, size: [20, 20], resolution: 0.1}\n"
         "tasks:\n  - {name: default, start: [2, 10, 0], goal: [18, 10]}\n";
}

// The robot drives along y = 10 from x = 4 at 1.2 m/s for 10 s (z = the CoM height
// on flat ground); plan 0 (t = 0) runs along y = 6, plan 1 (t = 5) along y = 14, and
// plan 2 at t = 7 failed (it has no poses, so plan 1 stays the tracked one).
struct EpisodeFixture {
  TempDir tmp;
  std::string world, dir;

  explicit EpisodeFixture(const std::string& status = "tipped_over", const std::string& world_name = "flat20") {
    world = tmp.write("flat.yaml", flat_world_yaml());
    dir = tmp.file("ep");
    std::filesystem::create_directories(dir);
    nlohmann::ordered_json s;
    s["status"] = status;
    s["success"] = status == "reached";
    s["world"] = world_name;
    s["planner"] = "cap";
    s["metrics"] = {{"episode_time_s", 10.0},
                    {"time_to_goal_s", status == "reached" ? nlohmann::ordered_json(10.0) : nlohmann::ordered_json()}};
    tmp.write("ep/summary.json", s.dump(2));
    std::ostringstream ts;
    ts << "t,x,y,z,roll,pitch,yaw,v,omega,cmd_v,cmd_omega,stability_margin,H\n";
    for (int k = 0; k <= 500; ++k) {
      const double t = 0.02 * k;
      ts << t << "," << 4.0 + 1.2 * t << ",10,0.35,0,0,0,1.2,0,1.2,0,0.5,1\n";
    }
    tmp.write("ep/timeseries.csv", ts.str());
    std::ostringstream tr;
    tr << "replan,t_plan,status,k,t,x,y,yaw\n";
    for (int plan = 0; plan < 2; ++plan)
      for (int k = 0; k <= 24; ++k)
        tr << plan << "," << (plan == 0 ? 0 : 5) << ",ok," << k << "," << 0.5 * k << "," << 4.0 + 0.5 * k << ","
           << (plan == 0 ? 6 : 14) << ",0\n";
    tr << "2,7,no_solution,,,,,\n";
    tmp.write("ep/trajectories.csv", tr.str());
  }
};

struct Projector {
  render::Camera camera;
  explicit Projector(const std::string& world_file) {
    const World w = load_world(world_file);
    camera = render::top_camera(w.ground.geometry(), w.ground.z_min(), w.ground.z_max(), 1.0);
  }
  std::pair<int, int> px(double x, double y, double z = 0.0) const {
    const auto q = camera.project({x, y, z}, kSize, kSize);
    EXPECT_TRUE(q.has_value());
    return {static_cast<int>(q->x), static_cast<int>(q->y)};
  }
};

bool yellowish(const PngImage& img, int x, int y) {
  const int r = img.at(x, y, 0), g = img.at(x, y, 1), b = img.at(x, y, 2);
  return r > 100 && g > 0.55 * r && g < 0.95 * r && b < 0.35 * r;
}

// A pixel within `radius` of (x, y) that has `want` (0..1) up to `tol` per channel.
bool colour_within(const PngImage& img, std::pair<int, int> at, const render::Rgb& want, int radius = 2,
                   int tol = 12) {
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = at.first + dx, y = at.second + dy;
      if (x < 0 || y < 0 || x >= img.width || y >= img.height) continue;
      bool ok = true;
      for (int c = 0; c < 3; ++c) ok = ok && std::abs(img.at(x, y, c) - static_cast<int>(std::lround(want[c] * 255))) <= tol;
      if (ok) return true;
    }
  return false;
}

std::string render_args(const EpisodeFixture& f, const std::string& when, const std::string& out,
                        const std::string& extra = "--pies 0") {
  return "render " + f.world + " --episode " + f.dir + " " + when + " --camera top --size " + std::to_string(kSize) +
         "x" + std::to_string(kSize) + " --samples 1 " + extra + " --out " + out;
}

const render::Style kStyle{};

TEST(RenderEpisode, RobotIsDrawnWhereTheLogSaysAtTheRequestedTime) {
  EpisodeFixture f;
  const Projector p(f.world);
  for (const double t : {2.0, 8.0}) {
    const std::string out = f.tmp.file("t" + std::to_string(static_cast<int>(t)) + ".png");
    const auto r = run_cli(render_args(f, "--at " + std::to_string(t), out));
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["episode"]["t"].get<double>(), t, 1e-9);
    const PngImage img = read_png(out);
    const double x_now = 4.0 + 1.2 * t, x_other = 4.0 + 1.2 * (10.0 - t);
    // Behind the heading stripe at the front: the middle of the body's top.
    const auto [ax, ay] = p.px(x_now - 0.1, 10.0, 0.348);
    EXPECT_TRUE(yellowish(img, ax, ay)) << "t = " << t << ": no robot at x = " << x_now;
    const auto [bx, by] = p.px(x_other - 0.1, 10.0, 0.348);
    EXPECT_FALSE(yellowish(img, bx, by)) << "t = " << t << ": a robot at x = " << x_other;
  }
}

TEST(RenderEpisode, RedTrajectoryIsThePlanTrackedAtThatTime) {
  EpisodeFixture f;
  const Projector p(f.world);
  // Plan 0 is tracked until plan 1 arrives at t = 5; the failed plan at t = 7 changes nothing.
  struct Case {
    double t;
    double y_red, y_none;
  };
  for (const Case c : {Case{3.0, 6.0, 14.0}, Case{6.0, 14.0, 6.0}, Case{9.0, 14.0, 6.0}}) {
    const std::string out = f.tmp.file("plan.png");
    const auto r = run_cli(render_args(f, "--at " + std::to_string(c.t), out, "--pies 0 --arrows 0"));
    ASSERT_EQ(r.code, 0) << r.err;
    const PngImage img = read_png(out);
    for (const double x : {6.3, 11.7, 15.2}) {
      EXPECT_TRUE(colour_within(img, p.px(x, c.y_red), kStyle.planned)) << "t = " << c.t << ", x = " << x;
      EXPECT_FALSE(colour_within(img, p.px(x, c.y_none), kStyle.planned)) << "t = " << c.t << ", x = " << x;
    }
  }
}

TEST(RenderEpisode, ExecutedPathIsBlueUpToTheRequestedTimeOnly) {
  EpisodeFixture f;
  const Projector p(f.world);
  const std::string out = f.tmp.file("exec.png");
  const auto r = run_cli(render_args(f, "--at 5", out));  // the robot is at x = 10
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["episode"]["executed_samples"], 251);
  const PngImage img = read_png(out);
  EXPECT_TRUE(colour_within(img, p.px(6.0, 10.0), kStyle.executed));
  EXPECT_TRUE(colour_within(img, p.px(8.5, 10.0), kStyle.executed));
  EXPECT_FALSE(colour_within(img, p.px(12.5, 10.0), kStyle.executed));
  EXPECT_FALSE(colour_within(img, p.px(15.0, 10.0), kStyle.executed));
}

TEST(RenderEpisode, PiesSitAlongTheTrackedPlanAndAreGreenOnFlatGround) {
  EpisodeFixture f;
  const Projector p(f.world);
  const std::string out = f.tmp.file("pies.png");
  const auto r = run_cli(render_args(f, "--at 3", out, "--pies 3 --arrows 0"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["pies"], 3);
  const PngImage img = read_png(out);
  // Pies at the plan's first, middle and last pose (x = 4, 10, 16 on y = 6), beside the line.
  for (const double x : {4.0, 10.0, 16.0}) {
    EXPECT_TRUE(colour_within(img, p.px(x, 6.3), kStyle.pie_ok, 1)) << x;
    EXPECT_FALSE(colour_within(img, p.px(x, 14.3), kStyle.pie_ok, 1)) << x;
  }
  EXPECT_FALSE(colour_within(img, p.px(7.0, 6.3), kStyle.pie_ok, 1));  // between pies
}

TEST(RenderEpisode, AtEventShowsTheEndEventOfTheSummary) {
  EpisodeFixture f("tipped_over");
  const Projector p(f.world);
  const std::string out = f.tmp.file("event.png");
  const auto r = run_cli(render_args(f, "--at-event", out));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["episode"]["status"], "tipped_over");
  EXPECT_NEAR(j["episode"]["t"].get<double>(), 10.0, 1e-9);
  const PngImage img = read_png(out);
  const auto [x, y] = p.px(16.0 - 0.1, 10.0, 0.348);
  EXPECT_TRUE(yellowish(img, x, y));
}

TEST(RenderEpisode, ErrorsExitTwoWithOneLineNamingTheFileOrField) {
  EpisodeFixture f;
  EpisodeFixture timeout("timeout");
  EpisodeFixture other("tipped_over", "elsewhere");
  const std::string out = f.tmp.file("never.png");
  struct Case {
    std::string args, must_name;
  };
  const std::vector<Case> cases = {
      {"render " + f.world + " --episode " + f.tmp.file("missing") + " --at 1", "missing"},
      {"render " + f.world + " --episode " + f.dir + " --at 50", "timeseries.csv"},
      {"render " + f.world + " --episode " + f.dir + " --at -1", "timeseries.csv"},
      {"render " + f.world + " --episode " + f.dir, "--at"},
      {"render " + f.world + " --episode " + f.dir + " --at 1 --at-event", "--at"},
      {"render " + f.world + " --at 1", "--episode"},
      {"render " + f.world + " --episode " + f.dir + " --at 1 --trajectory x.csv", "--trajectory"},
      {"render " + timeout.world + " --episode " + timeout.dir + " --at-event", "summary.json"},
      {"render " + other.world + " --episode " + other.dir + " --at 1", "world"},
      {"render " + f.world + " --episode " + f.tmp.path() + " --at 1", "summary.json"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(c.args + " --size 64x64 --out " + out);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.must_name), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
  }
  // A timeout is no event: the line says so and names the status field.
  const auto r = run_cli("render " + timeout.world + " --episode " + timeout.dir + " --at-event --out " + out);
  EXPECT_NE(r.err.find("status"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("timeout"), std::string::npos) << r.err;
}

TEST(RenderEpisode, BrokenLogFilesNameFileFieldAndLine) {
  EpisodeFixture f;
  f.tmp.write("ep/timeseries.csv", "t,x,y,z,roll,pitch,yaw\n0,1,2,0.35,0,0,0\n0.02,1,oops,0.35,0,0,0\n");
  try {
    (void)read_episode_log(f.dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("timeseries.csv"), std::string::npos);
    EXPECT_EQ(e.field(), "y");
    EXPECT_EQ(e.line(), 3);
  }
  f.tmp.write("ep/timeseries.csv", "t,x,y,roll,pitch,yaw\n0,1,2,0,0,0\n");
  try {
    (void)read_episode_log(f.dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "z");
  }
}

TEST(Snapshots, LoggedPoseGivesTheFullThreeDimensionalBody) {
  const RobotSpec spec = load_robot(source_dir() + "/worlds/robots/scout2.yaml");
  LoggedPose p;
  p.x = 3.0;
  p.y = -2.0;
  p.z = 1.5;
  p.roll = 0.3;
  p.pitch = -0.2;
  p.yaw = 1.1;
  const render::RobotBody b = body_from_log(p, spec);
  // The body axes follow the simulator's ZYX angles (roll = atan2(R21, R22), ...).
  EXPECT_NEAR(std::atan2(b.rotation(1, 0), b.rotation(0, 0)), p.yaw, 1e-12);
  EXPECT_NEAR(std::asin(-b.rotation(2, 0)), p.pitch, 1e-12);
  EXPECT_NEAR(std::atan2(b.rotation(2, 1), b.rotation(2, 2)), p.roll, 1e-12);
  // The CoM is com_height above the base origin along the body's z axis.
  const Eigen::Vector3d com = b.position + spec.com_height * b.rotation.col(2);
  EXPECT_NEAR((com - Eigen::Vector3d(p.x, p.y, p.z)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(b.body_length, spec.body_length);
}

TEST(Snapshots, TippedRobotIsDrawnOnItsSide) {
  // Rolled by +90 deg, the body's z axis points to -y and the base origin lies
  // com_height on the +y side of the CoM: seen from above, the body box (0.46 m wide
  // standing) then covers y in [10.0, 10.27] only.
  EpisodeFixture f;
  TempDir& tmp = f.tmp;
  tmp.write("ep/timeseries.csv",
            "t,x,y,z,roll,pitch,yaw\n0,10,10,0.35,0,0,0\n1,10,10,0.35," + std::to_string(kPi / 2) + ",0,0\n");
  const Projector p(f.world);
  const std::string up = tmp.file("up.png"), side = tmp.file("side.png");
  ASSERT_EQ(run_cli(render_args(f, "--at 0", up)).code, 0);
  ASSERT_EQ(run_cli(render_args(f, "--at 1", side)).code, 0);
  const PngImage a = read_png(up), b = read_png(side);
  // x = 10 lies between the front and rear wheels.
  const auto [rx, ry] = p.px(10.0, 9.85, 0.6);
  EXPECT_TRUE(yellowish(a, rx, ry));
  EXPECT_FALSE(yellowish(b, rx, ry));
  const auto [lx, ly] = p.px(10.0, 10.15, 0.6);
  EXPECT_TRUE(yellowish(a, lx, ly));
  EXPECT_TRUE(yellowish(b, lx, ly));
}

TEST(Snapshots, ParsesTimesAndEventAndRejectsGarbage) {
  const auto t = parse_snapshot_times("5, 10.5,event", "<cli>", "--snapshot");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t[0].t, 5.0);
  EXPECT_DOUBLE_EQ(t[1].t, 10.5);
  EXPECT_TRUE(t[2].event);
  EXPECT_EQ(t[1].label(), "10.5");
  for (const char* bad : {"", "5,,6", "-1", "soon", "nan"}) {
    try {
      (void)parse_snapshot_times(bad, "<cli>", "--snapshot");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "--snapshot");
    }
  }
}

TEST(Snapshots, RecordsEveryRequestAndRendersTheUsableOnes) {
  EpisodeFixture f("timeout");
  const World w = load_world(f.world);
  const RobotSpec spec = load_robot(w.robot_file);
  SnapshotConfig cfg;
  cfg.at = parse_snapshot_times("2.5,event,40", "<cli>", "--snapshot");
  cfg.width = 96;
  cfg.height = 64;
  cfg.samples = 1;
  const auto j = take_episode_snapshots(f.dir, w, spec, cfg);
  ASSERT_EQ(j["snapshots"].size(), 3u);
  EXPECT_TRUE(j["error"].is_null()) << j.dump();
  EXPECT_EQ(j["snapshots"][0]["file"], "snapshots/t0002.500.png");
  EXPECT_TRUE(j["snapshots"][0]["error"].is_null());
  EXPECT_NE(j["snapshots"][1]["error"].get<std::string>().find("timeout"), std::string::npos);
  EXPECT_NE(j["snapshots"][2]["error"].get<std::string>().find("outside"), std::string::npos);
  const PngImage img = read_png(f.dir + "/snapshots/t0002.500.png");
  EXPECT_EQ(img.width, 96);
  EXPECT_EQ(img.height, 64);
  const auto disk = nlohmann::json::parse(testing::read_file(f.dir + "/snapshots.json"));
  EXPECT_EQ(disk["snapshots"].size(), 3u);
}

}  // namespace
}  // namespace capbench
