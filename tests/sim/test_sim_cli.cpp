// capbench drive end to end: output, logs byte-identical across processes, bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../support/run_cli.hpp"
#include "../support/temp_dir.hpp"

namespace capbench::testing {
namespace {

std::string hilliness() { return source_dir() + "/worlds/hilliness.yaml"; }

TEST(SimCli, DrivePrintsOneJsonObjectAndLogsAtFiftyHertz) {
  TempDir dir;
  const std::string log = dir.file("log.csv");
  const CliResult r = run_cli("drive " + hilliness() + " --start 4,20,0 --cmd '0.8,0,2;0,0.5,1' --log " + log);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 1);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"x", "y", "z", "roll", "pitch", "yaw", "sim_time", "status", "event_time"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["status"], "running");
  EXPECT_TRUE(j["event_time"].is_null());
  EXPECT_NEAR(j["sim_time"].get<double>(), 3.0, 1e-9);
  EXPECT_GT(j["x"].get<double>(), 4.0 + 1.0);
  const std::string text = read_file(log);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t,x,y,z,roll,pitch,yaw,v,omega,contact_fl,contact_fr,contact_rl,contact_rr");
  EXPECT_EQ(count_lines(text), 1 + 151);  // header, t = 0, 0.02, ..., 3.00
  EXPECT_NE(text.find("\n0.020,"), std::string::npos);
  EXPECT_NE(text.find("\n3.000,"), std::string::npos);
}

TEST(SimCli, TwoProcessesWriteByteIdenticalLogs) {
  TempDir dir;
  const std::string args = " --start 4,20,0.1 --cmd '0.8,0.2,3;0.5,-0.4,2;0,0,1' --log ";
  const CliResult a = run_cli("drive " + hilliness() + args + dir.file("a.csv"));
  const CliResult b = run_cli("drive " + hilliness() + args + dir.file("b.csv"));
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(a.out, b.out);
  const std::string la = read_file(dir.file("a.csv")), lb = read_file(dir.file("b.csv"));
  EXPECT_GT(la.size(), 10000u);
  EXPECT_EQ(la, lb);
}

TEST(SimCli, RateAndPhysicsOptions) {
  TempDir dir;
  const CliResult r = run_cli("drive " + hilliness() + " --cmd '0.5,0,1' --rate 10 --physics-hz 240 --log " +
                              dir.file("l.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_lines(read_file(dir.file("l.csv"))), 1 + 11);
}

TEST(SimCli, EventEndsTheRunAndIsReported) {
  TempDir dir;
  // The default task's start, driving west off the map.
  const CliResult r = run_cli("drive " + hilliness() + " --start 2,20,3.14159 --cmd '1.0,0,10'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "out_of_map");
  EXPECT_GT(j["event_time"].get<double>(), 1.0);
  EXPECT_LT(j["sim_time"].get<double>(), 10.0);
}

void expect_input_error(const std::string& args, const std::string& needle) {
  TempDir dir;
  const std::string log = dir.file("never.csv");
  const CliResult r = run_cli(args + " --log " + log);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(std::filesystem::exists(log));
}

TEST(SimCli, BadInputExitsTwoWithOneLine) {
  expect_input_error("drive " + hilliness() + " --cmd '0.8,0'", "--cmd");
  expect_input_error("drive " + hilliness() + " --cmd '0.8,x,1'", "--cmd");
  expect_input_error("drive " + hilliness() + " --cmd '0.8,0,-1'", "--cmd");
  expect_input_error("drive " + hilliness() + " --cmd ';'", "--cmd");
  expect_input_error("drive " + hilliness() + " --start 50,20,0 --cmd '0.8,0,1'", "start");
  expect_input_error("drive " + hilliness() + " --start 4,20,0 --cmd '0.8,0,1' --physics-hz 0", "--physics-hz");
  expect_input_error("drive /nonexistent/world.yaml --cmd '0.8,0,1'", "world.yaml");
}

TEST(SimCli, StartInsideATreeExitsTwo) {
  TempDir dir;
  const std::string world = dir.write("w.yaml",
                                      "name: treed\n"
                                      "robot: " + source_dir() + "/worlds/robots/scout2.yaml\n"
                                      "terrain: {generator: plane, size: [10, 10], resolution: 0.1}\n"
                                      "obstacles:\n  - {x: 5.0, y: 5.0, radius: 0.3}\n"
                                      "tasks:\n  - {name: default, start: [2.0, 2.0, 0.0], goal: [8.0, 8.0]}\n");
  const CliResult ok = run_cli("drive " + world + " --cmd '0,0,0.1'");
  ASSERT_EQ(ok.code, 0) << ok.err;
  expect_input_error("drive " + world + " --start 5.1,5,0 --cmd '0.8,0,1'", "tree");
}

TEST(SimCli, BadRobotFileExitsTwo) {
  TempDir dir;
  const std::string base = read_file(source_dir() + "/worlds/robots/scout2.yaml");
  const std::string unknown = dir.write("unknown.yaml", base + "turbo: true\n");
  std::string neg = base;
  neg.replace(neg.find("mass: 62.0"), 10, "mass: -1.0");
  const std::string negative = dir.write("negative.yaml", neg);
  expect_input_error("drive " + hilliness() + " --robot " + unknown + " --cmd '0.8,0,1'", "turbo");
  expect_input_error("drive " + hilliness() + " --robot " + negative + " --cmd '0.8,0,1'", "mass");
}

}  // namespace
}  // namespace capbench::testing
