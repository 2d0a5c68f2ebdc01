// Planner and global-path plugins, through the real binary and real shared objects: the
// examples of examples/planner-plugin built out of tree against an installed capbench (a
// prefix made by `cmake --install` of this build tree, no source tree on its include
// path), run in an episode and in an experiment beside CAP and Hybrid A*, and recorded;
// the test plugins of plugins/test_plugins.cpp whose faults must be episode statuses (a
// hanging source through the runner inside this process, which hosts plugins as the
// binary does). Plugins refused as bad input (ABI, symbols, not a shared object) are
// cases of the bad-input corpus.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/fnv1a_oracle.hpp"
#include "../support/run_cli.hpp"
#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/runner.hpp"
#include "capbench/version.hpp"

using namespace capbench::testing;
namespace fs = std::filesystem;

namespace {

const std::string kWorld = source_dir() + "/experiments/worlds/smoke_hill.yaml";

std::string plugin(const std::string& name) { return std::string(CAPBENCH_TEST_PLUGIN_DIR) + "/lib" + name + ".so"; }

nlohmann::json summary_of(const std::string& dir) { return nlohmann::json::parse(read_file(dir + "/summary.json")); }


std::string quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

// A plugin's planner that throws, returns NaN or cannot be made ends its episode with a
// status, as a built-in planner would: the command succeeds and records it.
TEST(PlannerPlugin, FaultsAreEpisodeStatuses) {
  const std::pair<const char*, const char*> cases[] = {
      {"throw", "planner_failure"}, {"nan", "numerical_failure"}, {"throw_make", "error"}, {"none", "reached"}};
  for (const auto& [fault, status] : cases) {
    SCOPED_TRACE(fault);
    TempDir d;
    const CliResult r = run_cli("episode " + kWorld + " --planner-plugin " + plugin("faulty") + " --set faulty.fault=" +
                                fault + " --set episode.timeout_s=40 --out " + d.file("ep"));
    ASSERT_EQ(r.code, 0) << r.err;
    const auto s = summary_of(d.file("ep"));
    EXPECT_EQ(s["status"], status) << s.dump(2);
    EXPECT_EQ(s["local_planner"], "faulty");
    EXPECT_EQ(s["config"]["planner"]["fault"], fault);
    EXPECT_EQ(s["local_planner_plugin"]["hash"], fnv1a64_hex(read_file(plugin("faulty"))));
  }
}

// `capbench plan` and `capbench path` load plugins as `capbench episode` does: the
// plugin's planner or source plans under its name with its NAME.KEY settings (path's
// --param may leave the prefix out), and the JSON records the file and its hash.
TEST(PlannerPlugin, PlanAndPathLoadPluginsAsEpisodesDo) {
  TempDir d;
  const std::string pl = plugin("faulty"), gl = plugin("faulty_global");
  const CliResult p = run_cli("plan " + kWorld + " --planner-plugin " + pl + " --global-plugin " + gl +
                              " --set faulty.v=0.4 --set faulty_global.spacing_m=0.5 --start 2,3.5,0 --goal 9,3.5"
                              " --map whole --out " + d.file("traj.csv"));
  ASSERT_EQ(p.code, 0) << p.err;
  const auto s = nlohmann::json::parse(p.out);
  EXPECT_EQ(s["status"], "ok") << s.dump(2);
  EXPECT_EQ(s["planner"], "faulty");
  EXPECT_EQ(s["global"], "faulty_global");
  EXPECT_EQ(s["local_planner_plugin"]["hash"], fnv1a64_hex(read_file(pl)));
  EXPECT_EQ(s["global_path_plugin"]["hash"], fnv1a64_hex(read_file(gl)));
  EXPECT_EQ(s["global_path_plugin"]["abi_version"], CAPBENCH_PLANNER_PLUGIN_ABI);
  // faulty plans 20 steps of 0.1 s at faulty.v: 2 s, 0.8 m.
  EXPECT_EQ(s["poses"], 21);
  EXPECT_NEAR(s["length_m"].get<double>(), 0.8, 1e-9);
  EXPECT_EQ(count_lines(read_file(d.file("traj.csv"))), 22);  // header and 21 poses

  const CliResult g = run_cli("path " + kWorld + " --global-plugin " + gl + " --param spacing_m=0.5 --out " +
                              d.file("path.csv"));
  ASSERT_EQ(g.code, 0) << g.err;
  const auto j = nlohmann::json::parse(g.out);
  EXPECT_EQ(j["status"], "ok") << j.dump(2);
  EXPECT_EQ(j["source"], "faulty_global");
  EXPECT_EQ(j["global_path_plugin"]["hash"], fnv1a64_hex(read_file(gl)));
  // The straight line of the flank task, 7 m, at the 0.5 m asked for: 15 poses.
  EXPECT_EQ(j["poses"], 15);
  EXPECT_EQ(j["spacing_m"], 0.5);
  EXPECT_EQ(count_lines(read_file(d.file("path.csv"))), 16);
  // A path the source calls ok but that has no poses, or a NaN, is a numerical failure on
  // stdout and exit code 1 (as a built-in source's failed plan); so is a plugin
  // planner's NaN plan, and a source's defect fails `capbench plan` before it plans.
  for (const char* fault : {"empty", "nan"}) {
    SCOPED_TRACE(fault);
    const CliResult f =
        run_cli("path " + kWorld + " --global-plugin " + gl + " --param faulty_global.fault=" + fault);
    EXPECT_EQ(f.code, 1) << f.err;
    EXPECT_EQ(nlohmann::json::parse(f.out)["status"], "numerical_failure") << f.out;
    const CliResult q = run_cli("plan " + kWorld + " --global-plugin " + gl + " --set faulty_global.fault=" + fault +
                                " --start 2,3.5,0 --goal 9,3.5 --out " + d.file(std::string(fault) + ".csv"));
    EXPECT_EQ(q.code, 1) << q.err;
    EXPECT_NE(q.err.find(fault == std::string("empty") ? "no poses" : "non-finite pose"), std::string::npos) << q.err;
    EXPECT_FALSE(fs::exists(d.file(std::string(fault) + ".csv")));
  }
  const CliResult n = run_cli("plan " + kWorld + " --planner-plugin " + pl +
                              " --set faulty.fault=nan --start 2,3.5,0 --goal 9,3.5 --out " + d.file("nan.csv"));
  EXPECT_EQ(n.code, 1) << n.err;
  EXPECT_EQ(nlohmann::json::parse(n.out)["status"], "numerical_failure") << n.out;
  EXPECT_FALSE(fs::exists(d.file("nan.csv")));
}

// A global-path plugin's source that throws, returns no poses or NaN, or cannot be made
// ends its episode at the global stage (global_plan_failed), as a built-in source's
// failure does; a healthy one hands its path to the episode. One file holds both kinds:
// the planner faulty_twin drives beside the source faulty_global, both recorded.
TEST(GlobalPathPlugin, FaultsAreEpisodeStatuses) {
  const std::string so = plugin("faulty_global");
  const std::string hash = fnv1a64_hex(read_file(so));
  struct Case {
    const char* fault;
    const char* status;
    const char* detail;  // in summary.json's detail
  };
  const Case cases[] = {{"throw", "global_plan_failed", "plan() threw on purpose"},
                        {"empty", "global_plan_failed", "numerical_failure: the source returned status ok with no poses"},
                        {"nan", "global_plan_failed", "a non-finite pose (index 1)"},
                        {"throw_make", "global_plan_failed", "make_source threw on purpose"},
                        {"null_make", "global_plan_failed", "made no source"},
                        {"none", "reached", ""}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.fault);
    TempDir d;
    const CliResult r = run_cli("episode " + kWorld + " --planner-plugin " + so + " --global-plugin " + so +
                                " --set faulty_global.fault=" + c.fault +
                                " --set faulty_global.spacing_m=0.5 --set faulty_twin.v=0.4 --set episode.timeout_s=40"
                                " --out " + d.file("ep"));
    ASSERT_EQ(r.code, 0) << r.err;
    const auto s = summary_of(d.file("ep"));
    EXPECT_EQ(s["status"], c.status) << s.dump(2);
    if (*c.detail) {
      EXPECT_NE(s["detail"].get<std::string>().find(c.detail), std::string::npos) << s.dump(2);
    }
    EXPECT_EQ(s["global"], "faulty_global");
    EXPECT_EQ(s["global_plan"]["source"], "faulty_global");
    // The resolved settings where a built-in source's are, its own and its defaults.
    EXPECT_EQ(s["global_plan"]["config"]["fault"], c.fault) << s.dump(2);
    EXPECT_EQ(s["global_plan"]["config"]["spacing_m"], 0.5);
    EXPECT_EQ(s["config"]["planner"]["v"], 0.4);
    EXPECT_EQ(s["local_planner"], "faulty_twin");
    for (const char* key : {"global_path_plugin", "local_planner_plugin"}) {
      EXPECT_EQ(s[key]["file"], fs::path(so).lexically_normal().string()) << key;
      EXPECT_EQ(s[key]["hash"], hash) << key;
      EXPECT_EQ(s[key]["abi_version"], CAPBENCH_PLANNER_PLUGIN_ABI) << key;
    }
    EXPECT_EQ(s["global_path_plugin"]["name"], "faulty_global");
    EXPECT_EQ(fs::exists(d.file("ep") + "/global_path.csv"), std::string(c.fault) == "none");
    if (std::string(c.fault) != "none") continue;
    // The straight line at 0.5 m, every pose in global_path.csv (and its header line).
    EXPECT_EQ(s["global_plan"]["status"], "ok");
    EXPECT_GE(s["global_plan"]["poses"].get<int>(), 2);
    EXPECT_NEAR(s["global_plan"]["length_m"].get<double>(), 0.5 * (s["global_plan"]["poses"].get<int>() - 1), 0.5);
    const std::string csv = read_file(d.file("ep") + "/global_path.csv");
    EXPECT_EQ(static_cast<int>(std::count(csv.begin(), csv.end(), '\n')), s["global_plan"]["poses"].get<int>() + 1);
    // The record alone runs it again, to the same series; a changed plugin file is refused.
    const CliResult rp = run_cli("episode --replay " + d.file("ep") + "/summary.json --out " + d.file("replay"));
    ASSERT_EQ(rp.code, 0) << rp.err;
    EXPECT_EQ(read_file(d.file("replay") + "/timeseries.csv"), read_file(d.file("ep") + "/timeseries.csv"));
    EXPECT_EQ(read_file(d.file("replay") + "/global_path.csv"), csv);
    auto changed = s;
    changed["global_path_plugin"]["hash"] = "0123456789abcdef";
    d.write("changed.json", changed.dump(2));
    const CliResult bad = run_cli("episode --replay " + d.file("changed.json") + " --out " + d.file("bad"));
    EXPECT_EQ(bad.code, 2);
    EXPECT_EQ(count_lines(bad.err), 1) << bad.err;
    EXPECT_NE(bad.err.find("global_path_plugin.hash"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("is not the plugin the episode ran with"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(d.file("bad")));
  }
}

// A source that never returns is ended by the runner's wall-clock limit as a hung planner
// is: the episode's status is the runner's timeout, and the sweep goes on to the
// episodes of a healthy source.
TEST(GlobalPathPlugin, AHangingSourceEndsAtTheWallClockLimit) {
  TempDir d;
  d.write("exp.yaml", "name: hanging_source\nseed: 1\nrepetitions: 1\nsettings: {episode.timeout_s: 40}\n"
                      "worlds:\n  - {file: " + kWorld + ", tasks: [flank]}\n"
                      "global_sources:\n"
                      "  - {plugin: " + plugin("faulty_global") + ", name: hangs, set: {faulty_global.fault: hang}}\n"
                      "  - {plugin: " + plugin("faulty_global") + ", name: straight}\n"
                      "planners:\n  - {plugin: " + plugin("faulty") + "}\n");
  const capbench::Experiment e = capbench::load_experiment(d.file("exp.yaml"));
  capbench::RunOptions opt;
  opt.out_dir = d.file("out");
  opt.jobs = 1;
  opt.episode_wall_limit_s = 3.0;
  const capbench::RunReport rep = capbench::run_experiment(e, opt);
  EXPECT_EQ(rep.ran, 2u);
  for (const auto& entry : fs::directory_iterator(opt.out_dir + "/episodes")) {
    const auto s = summary_of(entry.path().string());
    SCOPED_TRACE(s.dump(2));
    EXPECT_EQ(s["global_path_plugin"]["name"], "faulty_global");
    if (s["global"] == "hangs") {
      EXPECT_EQ(s["status"], "timeout");
      EXPECT_NE(s["detail"].get<std::string>().find("wall-clock limit of 3 s"), std::string::npos);
      EXPECT_EQ(s["global_plan"]["source"], "faulty_global");
    } else {
      EXPECT_EQ(s["global"], "straight");
      EXPECT_EQ(s["status"], "reached");
    }
  }
}

// `capbench episode` ends a hung source at its wall-clock limit as the runner does: the
// folder and the printed summary say timeout with the runner's detail, and the process
// exits 0 although the source's thread never returns. A limit that is not a positive
// number of seconds is bad input, refused before anything is written.
TEST(GlobalPathPlugin, AHangingSourceEndsAnEpisodeCommandAtItsWallLimit) {
  TempDir d;
  const std::string common = "episode " + kWorld + " --task flank --global-plugin " + plugin("faulty_global") +
                             " --set faulty_global.fault=hang";
  const CliResult r = run_cli(common + " --wall-limit 2 --out " + d.file("ep"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto s = summary_of(d.file("ep"));
  SCOPED_TRACE(s.dump(2));
  EXPECT_EQ(s["status"], "timeout");
  EXPECT_NE(s["detail"].get<std::string>().find("wall-clock limit of 2 s exceeded"), std::string::npos);
  EXPECT_EQ(s["global_path_plugin"]["name"], "faulty_global");
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "timeout");
  for (const char* bad : {"0", "-1", "nan", "1e9"}) {
    const CliResult b = run_cli(common + " --wall-limit " + bad + " --out " + d.file("bad"));
    EXPECT_EQ(b.code, 2) << bad;
    EXPECT_EQ(count_lines(b.err), 1) << b.err;
    EXPECT_NE(b.err.find("--wall-limit"), std::string::npos) << b.err;
    EXPECT_FALSE(fs::exists(d.file("bad"))) << bad;
  }
  // A healthy source within the limit runs: its episode ends on its own (here at the
  // simulated timeout, a status of the same name but not the wall-clock one).
  const CliResult ok = run_cli("episode " + kWorld + " --task flank --global-plugin " + plugin("faulty_global") +
                               " --wall-limit 600 --timeout 2 --out " + d.file("ok"));
  ASSERT_EQ(ok.code, 0) << ok.err;
  const auto sok = summary_of(d.file("ok"));
  EXPECT_EQ(sok["detail"].get<std::string>().find("wall-clock"), std::string::npos) << sok.dump(2);
  EXPECT_GT(sok["metrics"]["episode_time_s"].get<double>(), 1.9) << sok.dump(2);
}

// The example plugins, built as a user would against an installed capbench, run in an
// episode and beside CAP and Hybrid A* in an experiment; summary.json records their
// files, content hashes and settings, and the episode replays from its record.
TEST(PlannerPlugin, ExampleBuildsAgainstTheInstalledPackage) {
  TempDir d;
  const std::string cmake = quoted(CAPBENCH_CMAKE_COMMAND);
  const std::string prefix = d.file("prefix"), build = d.file("example");
  const CliResult inst =
      run_command(cmake + " --install " + quoted(CAPBENCH_BINARY_DIR) + " --prefix " + quoted(prefix) + " >/dev/null");
  ASSERT_EQ(inst.code, 0) << inst.err;
  for (const char* f : {"lib/cmake/capbench/capbenchConfig.cmake", "lib/cmake/capbench/capbenchConfigVersion.cmake",
                        "lib/cmake/capbench/capbenchTargets.cmake", "include/capbench/experiments/plugin.hpp",
                        "include/capbench/version.hpp", "bin/capbench", "share/capbench/robots/scout2.yaml"})
    EXPECT_TRUE(fs::exists(fs::path(prefix) / f)) << f;
  // Ceres stays private: no installed header includes it.
  EXPECT_FALSE(fs::exists(fs::path(prefix) / "include/capbench/planners/teb_terms.hpp"));

  const CliResult cfg = run_command(cmake + " -S " + quoted(source_dir() + "/examples/planner-plugin") + " -B " +
                                    quoted(build) + " -DCMAKE_PREFIX_PATH=" + quoted(prefix) +
                                    " -DCMAKE_CXX_COMPILER=" + quoted(CAPBENCH_CXX_COMPILER) +
                                    " -DCMAKE_BUILD_TYPE=Release >/dev/null");
  ASSERT_EQ(cfg.code, 0) << cfg.err;
  const CliResult make = run_command(cmake + " --build " + quoted(build) + " >/dev/null");
  ASSERT_EQ(make.code, 0) << make.err;
  // Only the prefix: nothing of the source or build tree on the include path.
  const std::string flags = read_file(build + "/CMakeFiles/pure_pursuit.dir/flags.make");
  EXPECT_NE(flags.find(prefix + "/include"), std::string::npos) << flags;
  EXPECT_EQ(flags.find(source_dir()), std::string::npos) << flags;
  EXPECT_EQ(flags.find(CAPBENCH_BINARY_DIR), std::string::npos) << flags;
  const std::string so = build + "/libpure_pursuit.so", route = build + "/libstraight_route.so";
  ASSERT_TRUE(fs::exists(so));
  ASSERT_TRUE(fs::exists(route));
  const std::string hash = fnv1a64_hex(read_file(so)), route_hash = fnv1a64_hex(read_file(route));
  const std::string capbench = quoted(prefix + "/bin/capbench");

  // One episode, from the installed binary, both plugins.
  const CliResult ep = run_command(capbench + " episode " + kWorld + " --planner-plugin " + so + " --global-plugin " +
                                   route + " --set pure_pursuit.v_max=0.7 --set pure_pursuit.lookahead_m=1.5" +
                                   " --set straight_route.spacing_m=0.4 --out " + d.file("ep") + " >/dev/null");
  ASSERT_EQ(ep.code, 0) << ep.err;
  const auto s = summary_of(d.file("ep"));
  EXPECT_EQ(s["status"], "reached") << s.dump(2);
  EXPECT_EQ(s["local_planner"], "pure_pursuit");
  EXPECT_EQ(s["planner"], "pure_pursuit");
  EXPECT_EQ(s["local_planner_plugin"]["file"], fs::path(so).lexically_normal().string());
  EXPECT_EQ(s["local_planner_plugin"]["hash"], hash);
  EXPECT_EQ(s["local_planner_plugin"]["abi_version"], CAPBENCH_PLANNER_PLUGIN_ABI);
  EXPECT_EQ(s["config"]["planner"]["v_max"], 0.7);
  EXPECT_EQ(s["config"]["planner"]["lookahead_m"], 1.5);
  EXPECT_EQ(s["config"]["planner"]["horizon_s"], 3.0);  // a default, recorded too
  EXPECT_EQ(s["global"], "straight_route");
  EXPECT_EQ(s["global_path_plugin"]["file"], fs::path(route).lexically_normal().string());
  EXPECT_EQ(s["global_path_plugin"]["hash"], route_hash);
  EXPECT_EQ(s["global_path_plugin"]["abi_version"], CAPBENCH_PLANNER_PLUGIN_ABI);
  EXPECT_EQ(s["global_plan"]["status"], "ok");
  EXPECT_EQ(s["global_plan"]["config"]["spacing_m"], 0.4);
  EXPECT_EQ(s["global_plan"]["config"]["max_slope_deg"], 35.0);  // a default, recorded too
  // The record alone runs it again, to the same series.
  const CliResult rp =
      run_command(capbench + " episode --replay " + d.file("ep") + "/summary.json --out " + d.file("replay") + " >/dev/null");
  ASSERT_EQ(rp.code, 0) << rp.err;
  EXPECT_EQ(read_file(d.file("replay") + "/timeseries.csv"), read_file(d.file("ep") + "/timeseries.csv"));

  // A tiny experiment: CAP and the plugin, the plugin named relative to the experiment.
  d.write("example/exp.yaml", "name: plugin_beside_cap\nseed: 3\nrepetitions: 1\nsettings: {episode.timeout_s: 40}\n"
                              "worlds:\n  - {file: " + kWorld + ", tasks: [flank]}\n"
                              "global_sources:\n  - {source: hybrid_astar}\n"
                              "  - {plugin: libstraight_route.so, name: line, set: {straight_route.spacing_m: 0.5}}\n"
                              "planners:\n  - {planner: cap}\n"
                              "  - {plugin: libpure_pursuit.so, name: pp, set: {pure_pursuit.v_max: 0.5}}\n");
  const CliResult run = run_command(capbench + " run " + d.file("example/exp.yaml") + " --quiet --out " + d.file("run"));
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("pp"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("cap"), std::string::npos) << run.out;
  int plugins = 0, caps = 0, lines = 0;
  for (const auto& e : fs::directory_iterator(d.file("run") + "/episodes")) {
    const auto es = summary_of(e.path().string());
    SCOPED_TRACE(es.dump(2));
    EXPECT_EQ(es["status"], "reached");
    if (es["planner"] == "pp") {
      ++plugins;
      EXPECT_EQ(es["local_planner_plugin"]["file"], "libpure_pursuit.so");  // relative to the experiment
      EXPECT_EQ(es["local_planner_plugin"]["hash"], hash);
      EXPECT_EQ(es["config"]["planner"]["v_max"], 0.5);
    } else {
      ++caps;
      EXPECT_EQ(es["planner"], "cap");
      EXPECT_FALSE(es.contains("local_planner_plugin"));
    }
    if (es["global"] == "line") {
      ++lines;
      EXPECT_EQ(es["global_path_plugin"]["file"], "libstraight_route.so");
      EXPECT_EQ(es["global_path_plugin"]["hash"], route_hash);
      EXPECT_EQ(es["global_plan"]["config"]["spacing_m"], 0.5);
    } else {
      EXPECT_EQ(es["global"], "hybrid_astar");
      EXPECT_FALSE(es.contains("global_path_plugin"));
    }
  }
  EXPECT_EQ(plugins, 2);
  EXPECT_EQ(caps, 2);
  EXPECT_EQ(lines, 2);
  const auto run_json = nlohmann::json::parse(read_file(d.file("run") + "/run.json"));
  EXPECT_EQ(run_json["experiment"]["planners"][1]["plugin_hash"], hash);
  EXPECT_FALSE(run_json["experiment"]["planners"][0].contains("plugin_hash"));
  EXPECT_EQ(run_json["experiment"]["global_sources"][1]["plugin_hash"], route_hash);
  EXPECT_EQ(run_json["experiment"]["global_sources"][1]["set"]["straight_route.spacing_m"], "0.5");
  EXPECT_FALSE(run_json["experiment"]["global_sources"][0].contains("plugin_hash"));

  // Its settings listed by `capbench config list`, as a built-in source's.
  const CliResult list = run_command(capbench + " config list straight_route --format json --global-plugin " + route);
  ASSERT_EQ(list.code, 0) << list.err;
  const auto rows = nlohmann::json::parse(list.out);
  ASSERT_EQ(rows.size(), 2u) << list.out;
  EXPECT_EQ(rows[0]["key"], "straight_route.spacing_m");
  EXPECT_EQ(rows[0]["default"], 0.25);
}
