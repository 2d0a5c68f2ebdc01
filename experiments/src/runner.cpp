#include "capbench/experiments/runner.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/experiments/episode.hpp"
#include "capbench/experiments/episode_job.hpp"
#include "capbench/experiments/episode_output.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/experiments/provenance.hpp"
#include "capbench/experiments/snapshots.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

nlohmann::ordered_json read_json_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw InputError(p.string(), "", "cannot be read");
  try {
    return nlohmann::ordered_json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(p.string(), "", std::string("not valid JSON: ") + e.what());
  }
}

// What a refusal to mix two runs names: the first setting where the recorded
// experiment of run.json differs from the other one.
std::string describe_difference(const nlohmann::ordered_json& run_json, const nlohmann::ordered_json& other) {
  if (!run_json.contains("experiment")) return "no recorded experiment to compare";
  const std::string at = first_difference(run_json["experiment"], other);
  return at.empty() ? "the recorded settings agree: a run of an older capbench?" : "they differ at " + at;
}

// A global plan shared by every planner of one (world, task, source, repetition):
// the first worker to need it plans, the others wait on its mutex.
struct SharedPlan {
  std::mutex m;
  bool done = false;
  GlobalPlanOutcome plan;
};

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

// Writes <stem>.npy: a little-endian float32 array of shape (ny, nx), row j = y index.
void write_npy(const fs::path& path, int nx, int ny, const std::vector<float>& data) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(ny) + ", " +
                       std::to_string(nx) + "), }";
  // Magic (6) + version (2) + length (2) + header + newline, padded to 64 bytes.
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  out += static_cast<char>(len & 0xff);
  out += static_cast<char>(len >> 8);
  out += header;
  out.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(float));
  write_text_atomic(path.string(), out);
}

// The maps the figure script draws trajectories on: slope [deg] of the bare ground,
// heights, obstacle samples (trees burnt in, as the global planners see them).
void write_world_maps(const fs::path& out, const ExperimentWorld& ew, const TerrainMap& mapped) {
  const fs::path dir = out / "maps";
  fs::create_directories(dir);
  const Heightfield& g = ew.world.ground;
  const int nx = g.nx(), ny = g.ny();
  std::vector<float> slope(static_cast<std::size_t>(nx) * ny), height(slope.size()), obst(slope.size());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * nx + i;
      const double x = g.geometry().x_of(i), y = g.geometry().y_of(j);
      slope[k] = static_cast<float>(g.slope_rad(x, y) * 180.0 / M_PI);
      height[k] = static_cast<float>(g.at(i, j));
      obst[k] = mapped.obstacle_cell(i, j) ? 1.0f : 0.0f;
    }
  const std::string stem = ew.world.name;
  const auto file = [&](const char* what) {
    const fs::path p = world_map_file(out, stem, what);
    require_inside(dir, p);
    return p;
  };
  write_npy(file("_slope.npy"), nx, ny, slope);
  write_npy(file("_height.npy"), nx, ny, height);
  write_npy(file("_obstacles.npy"), nx, ny, obst);
  nlohmann::ordered_json j;
  j["world"] = stem;
  j["origin"] = {g.geometry().origin_x, g.geometry().origin_y};
  j["resolution"] = g.geometry().resolution;
  j["shape"] = {ny, nx};
  j["roll_tip_angle_deg"] = ew.robot.roll_tip_angle() * 180.0 / M_PI;
  j["pitch_tip_angle_deg"] = ew.robot.pitch_tip_angle() * 180.0 / M_PI;
  nlohmann::ordered_json trees = nlohmann::ordered_json::array();
  for (const Tree& t : ew.world.trees) trees.push_back({t.x, t.y, t.radius});
  j["trees"] = trees;
  nlohmann::ordered_json tasks = nlohmann::ordered_json::array();
  for (const Task& t : ew.world.tasks)
    tasks.push_back({{"name", t.name}, {"start", {t.start.x, t.start.y, t.start.yaw}}, {"goal", {t.goal_x, t.goal_y}}});
  j["tasks"] = tasks;
  write_text_atomic(file(".json").string(), j.dump(2) + "\n");
}

// The hand-over between an episode's thread and the worker that waits for it with the
// wall-clock limit: whichever first claims the episode writes its folder.
struct EpisodeGuard {
  enum State { kRunning, kWriting, kDone, kAbandoned };
  std::mutex m;
  std::condition_variable cv;
  State state = kRunning;
  std::string status, error;  // error: writing failed (fatal for the sweep)
  bool success = false;

  // Called by the episode's thread before it writes: false if the worker gave up on it.
  bool begin_writing() {
    std::lock_guard<std::mutex> lk(m);
    if (state == kAbandoned) return false;
    state = kWriting;
    return true;
  }
};

// A runner status written without running the episode (the wall-clock limit).
struct ForcedStatus {
  std::string status, detail;
};

// Owned by shared pointers, and holding copies of the experiment and the options: a
// hung episode's thread, abandoned past the wall-clock limit, may still wake up after
// run_experiment has returned, and must find everything it refers to alive.
class Runner : public std::enable_shared_from_this<Runner> {
 public:
  Runner(const Experiment& e, const RunOptions& opt) : e_(e), opt_(opt), out_(opt.out_dir), hash_(e.hash()) {}

  RunReport run() {
    const auto t0 = Clock::now();
    prepare_folder();
    const std::vector<EpisodeSpec> mine = select_shard(expand_experiment(e_), opt_.shard);
    std::vector<EpisodeSpec> todo;
    RunReport rep;
    rep.total = mine.size();
    for (const auto& s : mine) {
      if (fs::exists(episode_folder(out_, s.id) / "summary.json")) ++rep.skipped;
      else todo.push_back(s);
    }
    write_run_json(rep.total);
    build_maps();

    total_ = todo.size();
    int jobs = opt_.jobs > 0 ? opt_.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    jobs = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, todo.size()))));
    if (opt_.progress) {
      std::lock_guard<std::mutex> lk(progress_m_);
      *opt_.progress << "capbench run: " << e_.name << ": " << todo.size() << " episodes to run";
      if (rep.skipped) *opt_.progress << " (" << rep.skipped << " already finished)";
      *opt_.progress << " on " << jobs << (jobs == 1 ? " thread" : " threads") << "\n";
      opt_.progress->flush();
    }
    start_ = Clock::now();
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    for (int k = 0; k < jobs; ++k)
      pool.emplace_back([&] {
        for (std::size_t i = next++; i < todo.size() && !fatal_flag_.load(); i = next++) run_one(todo[i]);
      });
    for (auto& t : pool) t.join();
    if (opt_.progress && opt_.progress_tty && total_ > 0) *opt_.progress << "\n";
    if (fatal_flag_) throw std::runtime_error(fatal_);
    rep.ran = done_;
    rep.reached = reached_;
    rep.failed = done_ - reached_;
    rep.wall_time_s = seconds_since(t0);
    return rep;
  }

 private:
  void prepare_folder() {
    std::error_code ec;
    fs::create_directories(out_ / "episodes", ec);
    if (ec) throw InputError("<cli>", "--out", "'" + out_.string() + "': cannot create the folder: " + ec.message());
    lock_ = OutputFolderLock(out_.string());
    // A probe file tells an unwritable folder apart before any episode runs.
    const fs::path probe = out_ / (".probe-" + std::to_string(::getpid()));
    {
      std::ofstream f(probe);
      f << "x";
      if (!f) throw InputError("<cli>", "--out", "'" + out_.string() + "': the folder is not writable");
    }
    fs::remove(probe, ec);
    const fs::path run_json = out_ / "run.json";
    if (fs::exists(run_json)) {
      const auto j = read_json_file(run_json);
      const std::string h = j.value("experiment_hash", std::string());
      if (h != hash_)
        throw InputError("<cli>", "--out", "'" + out_.string() + "' holds a run of another experiment (hash " + h +
                                               ", this one " + hash_ + "; " +
                                               describe_difference(j, e_.resolved()) + "): use another folder");
      previous_runs_ = j.value("runs", nlohmann::ordered_json::array());
      previous_shards_ = j.value("shards", nlohmann::ordered_json::array());
    }
    bool any_finished = false;
    for (const auto& d : fs::directory_iterator(out_ / "episodes")) {
      const std::string name = d.path().filename().string();
      if (name.rfind(".tmp-", 0) == 0) {
        // Left by an interrupted run: never a finished episode.
        fs::remove_all(d.path(), ec);
      } else if (fs::exists(d.path() / "summary.json")) {
        any_finished = true;
      }
    }
    if (any_finished && !opt_.resume)
      throw InputError("<cli>", "--out", "'" + out_.string() +
                                             "' already holds finished episodes: pass --resume to continue, or use "
                                             "another folder");
  }

  void write_run_json(std::size_t shard_total) {
    nlohmann::ordered_json j;
    j["experiment_name"] = e_.name;
    j["experiment_file"] = portable_path(e_.file, fs::current_path());
    j["experiment_hash"] = hash_;
    j["episodes_total"] = expand_experiment(e_).size();
    nlohmann::ordered_json shards = previous_shards_;
    const nlohmann::ordered_json me = {{"index", opt_.shard.index}, {"count", opt_.shard.count}, {"episodes", shard_total}};
    if (std::find(shards.begin(), shards.end(), me) == shards.end()) shards.push_back(me);
    j["shards"] = shards;
    nlohmann::ordered_json runs = previous_runs_;
    nlohmann::ordered_json prov = run_provenance(opt_.command_line);
    prov["jobs"] = opt_.jobs;
    prov["resume"] = opt_.resume;
    prov["shard"] = std::to_string(opt_.shard.index) + "/" + std::to_string(opt_.shard.count);
    runs.push_back(prov);
    j["runs"] = runs;
    j["experiment"] = e_.resolved();
    write_text_atomic((out_ / "run.json").string(), j.dump(2) + "\n");
  }

  void build_maps() {
    for (const auto& ew : e_.worlds) {
      maps_.push_back(std::make_unique<TerrainMap>(ew.world.mapped_heights()));
      write_world_maps(out_, ew, *maps_.back());
    }
  }

  std::shared_ptr<SharedPlan> plan_entry(const std::string& key) {
    std::lock_guard<std::mutex> lk(plans_m_);
    auto& p = plans_[key];
    if (!p) p = std::make_shared<SharedPlan>();
    return p;
  }

  // The global plan of `s`, planned by the first episode that needs it (once per key).
  GlobalPlanOutcome global_plan(const EpisodeSpec& s, const RobotSpec& robot) {
    auto entry = plan_entry(global_plan_key(e_, s));
    std::lock_guard<std::mutex> lk(entry->m);
    if (!entry->done) {
      const ExperimentGlobal& g = e_.globals[s.global];
      const Task& task = e_.worlds[s.world].world.task(s.task);
      entry->plan = plan_global_path(g.source, robot, s.global_seed, g.set, *maps_[s.world], s.start, task.goal_x,
                                     task.goal_y);
      entry->done = true;
    }
    return entry->plan;
  }

  double wall_limit_s() const {
    if (opt_.episode_wall_limit_s > 0) return opt_.episode_wall_limit_s;
    double timeout_s = e_.episode.timeout_s;
    for (const auto& p : e_.planners) timeout_s = std::max(timeout_s, p.episode.timeout_s);
    return default_episode_wall_limit_s(timeout_s);
  }

  // Runs the episode on a thread of its own and waits at most the wall-clock limit; a
  // thread still running then is left behind (nothing can stop a hung planner safely)
  // and the episode is written with status "timeout".
  void run_one(const EpisodeSpec& s) {
    auto guard = std::make_shared<EpisodeGuard>();
    std::thread worker([self = shared_from_this(), s, guard] {
      std::string status, error;
      bool success = false;
      try {
        status = self->run_and_write(s, &success, guard.get(), nullptr);
      } catch (const std::exception& ex) {
        error = ex.what();
      }
      std::lock_guard<std::mutex> lk(guard->m);
      if (guard->state == EpisodeGuard::kAbandoned) return;
      guard->state = EpisodeGuard::kDone;
      guard->status = status;
      guard->error = error;
      guard->success = success;
      guard->cv.notify_all();
    });
    std::unique_lock<std::mutex> lk(guard->m);
    const auto limit = std::chrono::duration<double>(wall_limit_s());
    if (!guard->cv.wait_for(lk, limit, [&] { return guard->state != EpisodeGuard::kRunning; })) {
      guard->state = EpisodeGuard::kAbandoned;
      lk.unlock();
      worker.detach();
      const ForcedStatus forced{kWallTimeout, wall_limit_detail(wall_limit_s())};
      bool success = false;
      try {
        report(s, run_and_write(s, &success, nullptr, &forced), false);
      } catch (const std::exception& ex) {
        fail(s, ex.what());
      }
      return;
    }
    guard->cv.wait(lk, [&] { return guard->state == EpisodeGuard::kDone; });
    lk.unlock();
    worker.join();
    // Only writing can fail here; stop the sweep, finished episodes stay valid.
    if (!guard->error.empty()) return fail(s, guard->error);
    report(s, guard->status, guard->success);
  }

  void fail(const EpisodeSpec& s, const std::string& what) {
    std::lock_guard<std::mutex> lk(progress_m_);
    if (!fatal_flag_) fatal_ = "episode " + s.id + ": " + what;
    fatal_flag_ = true;
  }

  // guard: null when the worker writes a forced status itself.
  std::string run_and_write(const EpisodeSpec& s, bool* success, EpisodeGuard* guard, const ForcedStatus* forced) {
    const ExperimentWorld& ew = e_.worlds[s.world];
    const ExperimentGlobal& g = e_.globals[s.global];
    const ExperimentPlanner& pl = e_.planners[s.planner];
    const Task& t = ew.world.task(s.task);

    EpisodeJob job;
    job.world = &ew.world;
    job.robot = &ew.robot;
    job.task.name = t.name;
    job.task.start = s.start;
    job.task.goal_x = t.goal_x;
    job.task.goal_y = t.goal_y;
    job.task.goal_yaw = t.goal_yaw;
    job.config = pl.episode;
    job.config.sim.seed = s.seed;

    EpisodeProvenance& p = job.provenance;
    p.world_name = ew.world.name;
    // Relative to the experiment file: the same on every machine.
    const fs::path exp_dir = fs::path(e_.file).parent_path();
    p.world_file = portable_path(ew.file, exp_dir);
    p.robot_file = portable_path(ew.world.robot_file, exp_dir);
    p.robot_file_hash = file_content_hash(ew.world.robot_file);
    p.world_hash = world_content_hash(ew.world);
    p.suite = suite_record(ew.world, t.name);
    p.planner = pl.name;
    p.global = g.name;
    p.seed = s.seed;
    p.git_revision = git_revision_cached();

    job.local_planner = pl.planner;
    job.planner_set = pl.set;
    if (!pl.plugin.empty()) job.planner_plugin_file = portable_path(pl.plugin, exp_dir);
    job.global_source = g.source;
    if (!g.plugin.empty()) job.global_plugin_file = portable_path(g.plugin, exp_dir);
    job.global_set = g.set;
    job.global_seed = s.global_seed;
    job.global_plan = [&] { return global_plan(s, ew.robot); };
    if (opt_.make_planner) job.make_planner = [&] { return opt_.make_planner(pl, ew.robot); };
    if (forced) job.forced = std::make_pair(forced->status, forced->detail);

    EpisodeOutcome o = run_episode_job(job);
    o.summary["episode_id"] = s.id;
    o.summary["experiment"] = e_.name;
    o.summary["experiment_hash"] = hash_;
    o.summary["repetition"] = s.repetition;
    *success = o.success();
    // Past the wall-clock limit the worker has written this episode already.
    if (guard && !guard->begin_writing()) return kWallTimeout;

    const fs::path final_dir = episode_folder(out_, s.id);
    const fs::path tmp = episode_temp_folder(out_, s.id);
    require_inside(out_ / "episodes", final_dir);
    require_inside(out_ / "episodes", tmp);
    std::error_code ec;
    fs::remove_all(tmp, ec);
    write_episode_folder(tmp.string(), o);
    if (e_.snapshots.enabled()) {
      // From the episode's own files, once written: the results cannot depend on it.
      // One renderer at a time: each opens an EGL context, and llvmpipe uses every core.
      std::lock_guard<std::mutex> lk(snapshot_m_);
      take_episode_snapshots(tmp.string(), ew.world, ew.robot, e_.snapshots);
    }
    fs::remove_all(final_dir, ec);  // only a folder of another run could be there
    fs::rename(tmp, final_dir);
    return o.status();
  }

  std::string git_revision_cached() {
    std::call_once(git_once_, [this] { git_ = git_revision(); });
    return git_;
  }

  void report(const EpisodeSpec& s, const std::string& status, bool success) {
    std::lock_guard<std::mutex> lk(progress_m_);
    ++done_;
    if (success) ++reached_;
    if (!opt_.progress) return;
    const double el = seconds_since(start_);
    const double eta = done_ > 0 ? el / done_ * (total_ - done_) : 0.0;
    std::ostringstream line;
    line << "[" << done_ << "/" << total_ << "] " << (done_ - reached_) << " failed, elapsed " << format_duration(el)
         << ", ETA " << format_duration(eta);
    if (opt_.progress_tty) {
      *opt_.progress << "\r\033[K" << line.str() << "  " << s.id << ": " << status;
    } else {
      *opt_.progress << line.str() << "  " << s.id << ": " << status << "\n";
    }
    opt_.progress->flush();
  }

  const Experiment e_;
  const RunOptions opt_;
  fs::path out_;
  OutputFolderLock lock_;
  std::string hash_;
  nlohmann::ordered_json previous_runs_ = nlohmann::ordered_json::array();
  nlohmann::ordered_json previous_shards_ = nlohmann::ordered_json::array();
  std::vector<std::unique_ptr<TerrainMap>> maps_;
  std::mutex plans_m_;
  std::map<std::string, std::shared_ptr<SharedPlan>> plans_;
  std::mutex progress_m_;
  std::mutex snapshot_m_;
  std::size_t done_ = 0, reached_ = 0, total_ = 0;
  Clock::time_point start_;
  std::atomic<bool> fatal_flag_{false};
  std::string fatal_;
  std::once_flag git_once_;
  std::string git_;
};

}  // namespace

double default_episode_wall_limit_s(double timeout_s) { return std::max(1800.0, 60.0 * timeout_s); }

std::string wall_limit_detail(double limit_s) {
  std::ostringstream why;
  why << "wall-clock limit of " << limit_s << " s exceeded (a hung planner?): the episode was abandoned";
  return why.str();
}

fs::path episode_folder(const fs::path& out, const std::string& episode_id) { return out / "episodes" / episode_id; }

fs::path episode_temp_folder(const fs::path& out, const std::string& episode_id) {
  return out / "episodes" / (".tmp-" + episode_id + "-" + std::to_string(::getpid()));
}

fs::path world_map_file(const fs::path& out, const std::string& world_name, const std::string& what) {
  return out / "maps" / (world_name + what);
}

OutputFolderLock::OutputFolderLock(const std::string& dir) {
  const std::string path = (fs::path(dir) / ".capbench.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0)
    throw InputError("<cli>", "--out", "'" + dir + "': cannot create its lock file: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw InputError("<cli>", "--out", "'" + dir + "' is being written by another capbench process: wait for it or use another folder");
    throw InputError("<cli>", "--out", "'" + dir + "': cannot lock: " + std::strerror(err));
  }
}

OutputFolderLock::~OutputFolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

OutputFolderLock& OutputFolderLock::operator=(OutputFolderLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

RunReport run_experiment(const Experiment& e, const RunOptions& opt) { return std::make_shared<Runner>(e, opt)->run(); }

std::vector<std::string> finished_episodes(const std::string& dir) {
  std::vector<std::string> out;
  const fs::path eps = fs::path(dir) / "episodes";
  if (!fs::is_directory(eps)) return out;
  for (const auto& d : fs::directory_iterator(eps)) {
    const std::string name = d.path().filename().string();
    if (name.rfind(".tmp-", 0) != 0 && fs::exists(d.path() / "summary.json")) out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

MergeReport merge_runs(const std::vector<std::string>& dirs, const std::string& out_dir,
                       const std::string& command_line) {
  if (dirs.empty()) throw InputError("<cli>", "DIR", "give at least one run folder to merge");
  std::vector<nlohmann::ordered_json> runs;
  for (const auto& d : dirs) {
    const fs::path rj = fs::path(d) / "run.json";
    if (!fs::exists(rj)) throw InputError("<cli>", "DIR", "'" + d + "' has no run.json: not a capbench run folder");
    runs.push_back(read_json_file(rj));
  }
  const std::string hash = runs.front().value("experiment_hash", std::string());
  for (std::size_t k = 1; k < runs.size(); ++k) {
    const std::string h = runs[k].value("experiment_hash", std::string());
    if (h != hash)
      throw InputError("<cli>", "DIR", "'" + dirs[k] + "' is a run of another experiment (hash " + h + ", '" +
                                           dirs.front() + "' has " + hash + "; " +
                                           describe_difference(runs[k], runs.front().value("experiment", nlohmann::ordered_json())) +
                                           "): refusing to merge");
  }
  const fs::path out(out_dir);
  std::error_code ec;
  fs::create_directories(out / "episodes", ec);
  if (ec) throw InputError("<cli>", "--out", "'" + out_dir + "': cannot create the folder: " + ec.message());
  const OutputFolderLock lock(out_dir);
  nlohmann::ordered_json merged = runs.front();
  nlohmann::ordered_json all_runs = nlohmann::ordered_json::array(), shards = nlohmann::ordered_json::array();
  if (fs::exists(out / "run.json")) {
    const auto existing = read_json_file(out / "run.json");
    if (existing.value("experiment_hash", std::string()) != hash)
      throw InputError("<cli>", "--out", "'" + out_dir + "' holds a run of another experiment (" +
                                             describe_difference(existing, merged.value("experiment", nlohmann::ordered_json())) +
                                             "): refusing to merge");
    for (const auto& r : existing.value("runs", nlohmann::ordered_json::array())) all_runs.push_back(r);
    for (const auto& s : existing.value("shards", nlohmann::ordered_json::array())) shards.push_back(s);
  }
  for (const auto& r : runs) {
    for (const auto& x : r.value("runs", nlohmann::ordered_json::array()))
      if (std::find(all_runs.begin(), all_runs.end(), x) == all_runs.end()) all_runs.push_back(x);
    for (const auto& s : r.value("shards", nlohmann::ordered_json::array()))
      if (std::find(shards.begin(), shards.end(), s) == shards.end()) shards.push_back(s);
  }
  MergeReport rep;
  rep.expected = merged.value("episodes_total", std::size_t{0});
  for (const auto& d : dirs) {
    if (fs::equivalent(fs::path(d), out, ec)) continue;
    for (const std::string& id : finished_episodes(d)) {
      const fs::path dst = episode_folder(out, id);
      require_inside(out / "episodes", dst);
      if (fs::exists(dst / "summary.json")) {
        ++rep.already_present;
        continue;
      }
      const fs::path tmp = episode_temp_folder(out, id);
      require_inside(out / "episodes", tmp);
      fs::remove_all(tmp, ec);
      fs::copy(fs::path(d) / "episodes" / id, tmp, fs::copy_options::recursive);
      fs::remove_all(dst, ec);
      fs::rename(tmp, dst);
      ++rep.copied;
    }
    // The maps of the worlds, for the figures.
    if (fs::is_directory(fs::path(d) / "maps") && !fs::exists(out / "maps"))
      fs::copy(fs::path(d) / "maps", out / "maps", fs::copy_options::recursive);
  }
  nlohmann::ordered_json m;
  m["experiment_name"] = merged["experiment_name"];
  m["experiment_file"] = merged["experiment_file"];
  m["experiment_hash"] = hash;
  m["episodes_total"] = rep.expected;
  m["shards"] = shards;
  nlohmann::ordered_json prov = run_provenance(command_line);
  prov["merged_from"] = dirs;
  all_runs.push_back(prov);
  m["runs"] = all_runs;
  m["experiment"] = merged["experiment"];
  write_text_atomic((out / "run.json").string(), m.dump(2) + "\n");
  return rep;
}

}  // namespace capbench
