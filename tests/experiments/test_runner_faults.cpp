// Faults during a sweep: a planner that throws, returns NaN or hangs becomes that
// episode's status while the sweep goes on; an unwritable or full output folder; and
// kill -9 at random moments of `capbench run experiments/smoke.yaml`, each followed by
// --resume: no finished episode lost or rewritten, no corrupt file, the same table.
//
// The faulty planners exist only in this test binary: they reach the runner through
// RunOptions::make_planner, never through the planner factory or the experiment file.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "../support/run_cli.hpp"
#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/runner.hpp"
#include "capbench/worlds/rng.hpp"
#include "sweep_fixtures.hpp"

namespace capbench {
namespace {

namespace fs = std::filesystem;
using testing::count_lines;
using testing::read_file;
using testing::run_cli;
using testing::TempDir;

// A straight line to the goal at 0.5 m/s ("ok"), or one of the faults.
class FaultPlanner : public LocalPlanner {
 public:
  enum class Mode { kOk, kThrow, kNan, kHang };
  explicit FaultPlanner(Mode m) : mode_(m) {}
  std::string name() const override { return "fault"; }
  MotionLimits limits() const override { return {0.8, 0.3, 1.0, 1.0}; }
  void reset() override {}
  PlanResult plan(const PlanningProblem& p) override {
    if (mode_ == Mode::kThrow) throw std::runtime_error("injected planner exception");
    if (mode_ == Mode::kHang)
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));  // never returns
    PlanResult r;
    r.status = PlanStatus::kOk;
    const Pose2 a = p.state.pose;
    const double dx = p.goal_x - a.x, dy = p.goal_y - a.y, d = std::hypot(dx, dy), yaw = std::atan2(dy, dx);
    const int n = 10;
    for (int k = 0; k <= n; ++k) r.trajectory.poses.push_back({a.x + dx * k / n, a.y + dy * k / n, yaw});
    r.trajectory.dt.assign(n, std::max(d / n / 0.5, 0.05));
    if (mode_ == Mode::kNan) r.trajectory.poses[3].x = std::numeric_limits<double>::quiet_NaN();
    return r;
  }

 private:
  Mode mode_;
};

LocalPlannerInstance make_fault_planner(const ExperimentPlanner& pl, const RobotSpec&) {
  static const std::map<std::string, FaultPlanner::Mode> modes = {{"ok", FaultPlanner::Mode::kOk},
                                                                   {"throws", FaultPlanner::Mode::kThrow},
                                                                   {"nan", FaultPlanner::Mode::kNan},
                                                                   {"hangs", FaultPlanner::Mode::kHang}};
  LocalPlannerInstance out;
  out.planner = std::make_unique<FaultPlanner>(modes.at(pl.name));
  out.config = {{"fault", pl.name}};
  return out;
}

nlohmann::json summary_of(const std::string& dir, const std::string& id) {
  return nlohmann::json::parse(read_file(dir + "/episodes/" + id + "/summary.json"));
}

// The planner entries name the fault; the file itself asks for the real cap planner
// (so that it loads as any experiment file does).
std::string write_fault_experiment(const TempDir& d, const std::string& names) {
  testing::write_flat_world(d);
  std::string planners = "[";
  for (std::size_t a = 0, b; a < names.size(); a = b + 1) {
    b = names.find(',', a);
    if (b == std::string::npos) b = names.size();
    planners += (a ? ", " : "") + std::string("{planner: cap, name: ") + names.substr(a, b - a) + "}";
  }
  planners += "]";
  return testing::write_experiment(d, "faults.yaml", 1, "[{source: none}]", planners);
}

TEST(RunnerFaults, PlannerFaultsBecomeStatusesAndTheSweepGoesOn) {
  TempDir d;
  const Experiment e = load_experiment(write_fault_experiment(d, "throws,nan,hangs,ok"));
  RunOptions opt;
  opt.out_dir = d.file("out");
  opt.jobs = 2;
  opt.make_planner = make_fault_planner;
  // Short, so the test does not wait long; the healthy episodes end well within it.
  opt.episode_wall_limit_s = 20.0;
  const RunReport rep = run_experiment(e, opt);
  EXPECT_EQ(rep.total, 4u);
  EXPECT_EQ(rep.ran, 4u);
  const std::string base = "flat__short__none__";
  const auto thrown = summary_of(opt.out_dir, base + "throws__r00");
  EXPECT_EQ(thrown["status"], "planner_failure") << thrown.dump(2);
  EXPECT_NE(thrown.dump().find("injected planner exception"), std::string::npos) << thrown.dump(2);
  const auto nan = summary_of(opt.out_dir, base + "nan__r00");
  EXPECT_NE(nan["status"], "reached") << nan.dump(2);
  EXPECT_TRUE(nan["status"] == "numerical_failure" || nan["status"] == "planner_failure") << nan.dump(2);
  const auto hung = summary_of(opt.out_dir, base + "hangs__r00");
  EXPECT_EQ(hung["status"], "timeout") << hung.dump(2);
  EXPECT_NE(hung["detail"].get<std::string>().find("wall-clock limit of 20 s"), std::string::npos) << hung.dump(2);
  EXPECT_EQ(hung["success"], false);
  const auto ok = summary_of(opt.out_dir, base + "ok__r00");
  EXPECT_EQ(ok["status"], "reached") << ok.dump(2);
  // No temporary folder left by the abandoned episode.
  for (const auto& entry : fs::directory_iterator(opt.out_dir + "/episodes"))
    EXPECT_NE(entry.path().filename().string().rfind(".tmp-", 0), 0u) << entry.path();

  // The limit does not change a healthy episode: the same one under the default limit.
  TempDir d2;
  const Experiment e2 = load_experiment(write_fault_experiment(d2, "ok"));
  RunOptions opt2;
  opt2.out_dir = d2.file("out");
  opt2.make_planner = make_fault_planner;
  run_experiment(e2, opt2);
  auto a = summary_of(opt.out_dir, base + "ok__r00"), b = summary_of(opt2.out_dir, base + "ok__r00");
  for (auto* j : {&a, &b}) {
    j->erase("timing");
    j->erase("experiment_hash");  // the experiments differ in their planner lists
    j->erase("world_file");       // and sit in different temporary folders
  }
  EXPECT_EQ(a, b);
  EXPECT_EQ(read_file(opt.out_dir + "/episodes/" + base + "ok__r00/timeseries.csv"),
            read_file(opt2.out_dir + "/episodes/" + base + "ok__r00/timeseries.csv"));
}

// Runs a shell command line, capturing stdout, stderr and the exit code.
testing::CliResult shell(const std::string& cmd, const TempDir& d) {
  const std::string err = d.file("shell.err");
  testing::CliResult r;
  FILE* p = ::popen((cmd + " 2>" + err).c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, got);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.err = read_file(err);
  fs::remove(err);
  return r;
}

// Exit 2 with one line naming --out, before any episode ran.
void expect_refused_folder(const testing::CliResult& r) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("[1/"), std::string::npos) << "an episode ran: " << r.err;
}

bool have_private_mounts() { return std::system("unshare -rm true >/dev/null 2>&1") == 0; }

TEST(RunnerFaults, UnwritableOutputFolderExitsTwoBeforeAnyEpisode) {
  const std::string smoke = testing::source_dir() + "/experiments/smoke.yaml";
  // /proc refuses new folders even to root.
  expect_refused_folder(run_cli("run " + smoke + " --out /proc/capbench-no-such-folder/run --no-table"));
  TempDir d;
  if (::geteuid() != 0) {  // root ignores permission bits
    fs::create_directories(d.file("ro"));
    fs::permissions(d.file("ro"), fs::perms::owner_read | fs::perms::owner_exec);
    expect_refused_folder(run_cli("run " + smoke + " --out " + d.file("ro/run") + " --no-table"));
    fs::permissions(d.file("ro"), fs::perms::owner_all);
    EXPECT_FALSE(fs::exists(d.file("ro/run")));
  }
  // An existing but read-only folder: a read-only tmpfs in a private mount namespace.
  if (!have_private_mounts()) GTEST_SKIP() << "unshare -rm unavailable: read-only mount not tried";
  fs::create_directories(d.file("mnt"));
  const std::string cmd = "unshare -rm sh -c 'mount -t tmpfs -o ro,size=64k tmpfs " + d.file("mnt") + " && " +
                          CAPBENCH_CLI_PATH + " run " + smoke + " --out " + d.file("mnt") + " --no-table'";
  const auto r = shell(cmd, d);
  expect_refused_folder(r);
  EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
}

std::map<std::string, std::string> finished_summaries(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const std::string& id : finished_episodes(dir)) out[id] = read_file(dir + "/episodes/" + id + "/summary.json");
  return out;
}

// Every finished episode's summary parses, and no temporary file sits in one.
void expect_not_corrupt(const std::string& dir) {
  for (const auto& [id, text] : finished_summaries(dir)) {
    EXPECT_TRUE(nlohmann::json::accept(text)) << id;
    for (const auto& f : fs::recursive_directory_iterator(dir + "/episodes/" + id))
      EXPECT_EQ(f.path().filename().string().find(".tmp"), std::string::npos) << f.path();
  }
  if (fs::exists(dir + "/run.json")) {
    EXPECT_TRUE(nlohmann::json::accept(read_file(dir + "/run.json"))) << dir << "/run.json";
  }
}

TEST(RunnerFaults, FullDiskStopsTheRunAndResumeCompletesIt) {
  if (!have_private_mounts()) GTEST_SKIP() << "unshare -rm unavailable: no small tmpfs to fill";
  TempDir d;
  testing::write_flat_world(d);
  const std::string e = testing::write_experiment(d, "e.yaml", 2, "[{source: none}, {source: hybrid_astar}]");
  const auto whole = run_cli("run " + e + " --out " + d.file("whole") + " --no-table");
  ASSERT_EQ(whole.code, 0) << whole.err;
  // In one private namespace: a tmpfs with room for about 60 % of the run's files
  // (whole 4 KiB pages each), then grown and resumed. The states in between are copied
  // out for the checks.
  std::uintmax_t bytes = 0;
  for (const auto& f : fs::recursive_directory_iterator(d.file("whole")))
    if (f.is_regular_file()) bytes += (f.file_size() + 4095) / 4096 * 4096;
  const std::string size_k = std::to_string(bytes * 6 / 10 / 1024);
  fs::create_directories(d.file("mnt"));
  const std::string cli = CAPBENCH_CLI_PATH, m = d.file("mnt"), out = m + "/run";
  const std::string script = "mount -t tmpfs -o size=" + size_k + "k tmpfs " + m + " || exit 90; " + cli + " run " + e +
                             " --out " + out + " --jobs 1 --no-table; echo first=$? >&2; cp -r " + out + " " +
                             d.file("full") + "; mount -o remount,size=64m " + m + " || exit 91; " + cli + " run " +
                             e + " --out " + out + " --resume --no-table; echo second=$? >&2; cp -r " + out + " " +
                             d.file("resumed");
  const auto r = shell("unshare -rm sh -c '" + script + "'", d);
  ASSERT_NE(r.err.find("first="), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("first=1"), std::string::npos) << "the full disk went unnoticed: " << r.err;
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("second=0"), std::string::npos) << r.err;
  expect_not_corrupt(d.file("full"));
  const auto before = finished_summaries(d.file("full"));
  EXPECT_LT(before.size(), 4u);
  std::printf("full disk test: tmpfs of %s KiB, %zu of 4 episodes finished before the disk was full\n",
              size_k.c_str(), before.size());
  const auto after = finished_summaries(d.file("resumed"));
  EXPECT_EQ(after.size(), 4u);
  for (const auto& [id, text] : before) EXPECT_EQ(after.at(id), text) << id << " was lost or rewritten";
  const auto t1 = run_cli("table " + d.file("resumed") + " --format csv"), t2 = run_cli("table " + d.file("whole") + " --format csv");
  EXPECT_EQ(t1.code, 0) << t1.err;
  EXPECT_EQ(t1.out, t2.out);
}

// kill -9 of `capbench run experiments/smoke.yaml` at random moments (seeded, within
// the uninterrupted run's duration), each followed by --resume.
TEST(RunnerFaults, KillNineAtRandomMomentsThenResumeGivesTheSameTable) {
  TempDir d;
  const std::string smoke = testing::source_dir() + "/experiments/smoke.yaml";
  const auto t0 = std::chrono::steady_clock::now();
  const auto whole = run_cli("run " + smoke + " --out " + d.file("whole") + " --jobs 2 --no-table");
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(whole.code, 0) << whole.err;
  const std::size_t total = finished_episodes(d.file("whole")).size();
  ASSERT_EQ(total, 8u);

  const std::string out = d.file("killed");
  Rng rng(20261214);
  std::map<std::string, std::string> seen;  // every finished episode so far, as first written
  int kills = 0;
  for (int round = 0; round < 4; ++round) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, 1);
      ::dup2(devnull, 2);
      ::execl(CAPBENCH_CLI_PATH, CAPBENCH_CLI_PATH, "run", smoke.c_str(), "--out", out.c_str(), "--jobs", "2",
              "--resume", "--no-table", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // From a little after start-up to well into the run: the moments that matter are
    // while episode folders and run.json are being written, and after the first
    // episodes have finished (so that losing one would show).
    // Scaled by the work left: a resumed run only runs the episodes not yet finished.
    const double left = static_cast<double>(total - seen.size()) / static_cast<double>(total);
    const double wait_s = rng.uniform(0.2, 0.7) * run_s * std::max(left, 0.125);
    std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFSIGNALED(status)) ++kills;
    expect_not_corrupt(out);
    const auto now = finished_summaries(out);
    for (const auto& [id, text] : seen) {
      ASSERT_TRUE(now.count(id)) << id << " was lost after kill " << kills;
      EXPECT_EQ(now.at(id), text) << id << " was rewritten";
    }
    seen = now;
  }
  EXPECT_GE(kills, 2) << "runs ended before they could be killed";
  EXPECT_GT(seen.size(), 0u) << "no episode had finished before a kill: nothing was at risk of being lost";
  const auto last = run_cli("run " + smoke + " --out " + out + " --resume --jobs 2 --no-table");
  ASSERT_EQ(last.code, 0) << last.err;
  const auto final_set = finished_summaries(out);
  EXPECT_EQ(final_set.size(), total);
  for (const auto& [id, text] : seen) EXPECT_EQ(final_set.at(id), text) << id;
  // Nothing half-written anywhere once the run has completed.
  for (const auto& f : fs::recursive_directory_iterator(out))
    EXPECT_EQ(f.path().filename().string().find(".tmp"), std::string::npos) << f.path();
  const auto t1 = run_cli("table " + out), t2 = run_cli("table " + d.file("whole"));
  EXPECT_EQ(t1.code, 0) << t1.err;
  EXPECT_EQ(t1.out, t2.out);
  const auto c1 = run_cli("table " + out + " --format csv"), c2 = run_cli("table " + d.file("whole") + " --format csv");
  EXPECT_EQ(c1.out, c2.out);
  std::printf("kill -9 test: %d kills, %zu episodes finished before the last resume, %zu in the end\n", kills,
              seen.size(), final_set.size());
}

}  // namespace
}  // namespace capbench
