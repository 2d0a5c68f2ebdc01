#include "capbench/experiments/episode.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <sstream>

#include "capbench/planners/se2_to_se3.hpp"
#include "capbench/planners/stability.hpp"
#include "capbench/planners/traversable_orientation.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

namespace {

// Steps of the physics clock per period of `rate`; 0 when the rate does not divide it.
std::int64_t steps_per(double physics_hz, double rate) {
  if (!(rate > 0) || !std::isfinite(rate)) return 0;
  const double r = physics_hz / rate;
  const double n = std::round(r);
  return (n >= 1 && std::abs(r - n) <= 1e-9 * n) ? static_cast<std::int64_t>(n) : 0;
}

void require_rate(const std::string& file, const std::string& field, double rate, double physics_hz) {
  std::ostringstream s;
  s << rate;
  if (!(std::isfinite(rate) && rate > 0)) throw InputError(file, field, s.str() + ": must be > 0");
  if (steps_per(physics_hz, rate) == 0)
    throw InputError(file, field, s.str() + ": sim.physics_hz (" + std::to_string(physics_hz) +
                                      ") must be an integer multiple of it");
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

bool finite_state(const SimState& s) {
  return std::isfinite(s.pose.x) && std::isfinite(s.pose.y) && std::isfinite(s.pose.yaw) && std::isfinite(s.z) &&
         std::isfinite(s.roll) && std::isfinite(s.pitch) && std::isfinite(s.v) && std::isfinite(s.omega);
}

EpisodeStatus from_sim(SimStatus s) {
  switch (s) {
    case SimStatus::kTippedOver: return EpisodeStatus::kTippedOver;
    case SimStatus::kCollision: return EpisodeStatus::kCollision;
    case SimStatus::kTerrainCollision: return EpisodeStatus::kTerrainCollision;
    case SimStatus::kHighCentred: return EpisodeStatus::kHighCentred;
    case SimStatus::kStuck: return EpisodeStatus::kStuck;
    case SimStatus::kOutOfMap: return EpisodeStatus::kOutOfMap;
    case SimStatus::kNumericalFailure: return EpisodeStatus::kNumericalFailure;
    case SimStatus::kRunning: break;
  }
  return EpisodeStatus::kNumericalFailure;  // unreachable: a running sim raises no event
}

RobotState to_robot_state(const SimState& s) {
  RobotState r;
  r.pose = s.pose;
  r.z = s.z;
  r.roll = s.roll;
  r.pitch = s.pitch;
  r.v = s.v;
  r.omega = s.omega;
  r.t = s.t;
  return r;
}

}  // namespace

std::string to_string(EpisodeStatus s) {
  switch (s) {
    case EpisodeStatus::kReached: return "reached";
    case EpisodeStatus::kTippedOver: return "tipped_over";
    case EpisodeStatus::kCollision: return "collision";
    case EpisodeStatus::kTerrainCollision: return "terrain_collision";
    case EpisodeStatus::kHighCentred: return "high_centred";
    case EpisodeStatus::kStuck: return "stuck";
    case EpisodeStatus::kOutOfMap: return "out_of_map";
    case EpisodeStatus::kTimeout: return "timeout";
    case EpisodeStatus::kPlannerFailure: return "planner_failure";
    case EpisodeStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

void EpisodeConfig::fields(settings::Visitor& v) {
  using settings::above;
  v.group("episode", [this](settings::Visitor& e) {
    e.number("replan_hz", replan_hz, above("Hz", 0, 20000, "local planner rate; sim.physics_hz must be a multiple"));
    e.number("control_hz", control_hz, above("Hz", 0, 20000, "MPC rate; sim.physics_hz must be a multiple"));
    e.number("log_hz", log_hz, above("Hz", 0, 20000, "rate of timeseries.csv; sim.physics_hz must be a multiple"));
    e.number("goal_tolerance", goal_tolerance,
             above("m", 0, 100, "eta: planar distance to the goal that counts as reached"));
    // An hour of simulated time at most: the wall-clock guard (60 x this) and the time
    // series are sized from it, and no navigation episode of a map-sized task needs more.
    e.number("timeout_s", timeout_s, above("s", 0, kMaxEpisodeTimeout, "simulated time before the episode ends"));
    e.flag("charge_compute_time", charge_compute_time,
           settings::described("planning wall time passes in simulation (off: results bitwise reproducible)"));
  });
  v.group("sim", [this](settings::Visitor& g) { sim.fields(g); });
  v.group("mpc", [this](settings::Visitor& g) { mpc.fields(g); });
}

void EpisodeConfig::validate(const std::string& file) const {
  settings::validate(settings::of(*this), file, "");
  sim.validate(file);  // and its cross-field rules
  require_rate(file, "episode.replan_hz", replan_hz, sim.physics_hz);
  require_rate(file, "episode.control_hz", control_hz, sim.physics_hz);
  require_rate(file, "episode.log_hz", log_hz, sim.physics_hz);
}

bool apply_episode_setting(EpisodeConfig& cfg, const std::string& key, const std::string& value) {
  const auto dot = key.find('.');
  const std::string prefix = dot == std::string::npos ? "" : key.substr(0, dot);
  if (prefix != "episode" && prefix != "sim" && prefix != "mpc") return false;
  if (settings::set(settings::of(cfg), key, value, "<cli>", "")) return true;
  std::string known;
  for (const std::string& k : settings::keys(settings::of(cfg), ""))
    if (k.rfind(prefix + ".", 0) == 0) known += (known.empty() ? "" : ", ") + k;
  throw InputError("<cli>", excerpt(key), "unknown setting (known: " + known + ")");
}

std::optional<DriveEnd> drive_end(const Simulation& sim, const SimState& state) {
  if (const auto& ev = sim.event()) return DriveEnd{from_sim(ev->status), ev->detail};
  if (!finite_state(state)) return DriveEnd{EpisodeStatus::kNumericalFailure, "simulation state is not finite"};
  return std::nullopt;
}

bool finite_trajectory(const TimedTrajectory& t) {
  for (const auto& p : t.poses)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.yaw)) return false;
  for (double d : t.dt)
    if (!std::isfinite(d) || d < 0) return false;
  return true;
}

bool goal_reached(const SimState& state, const EpisodeTask& task, double goal_tolerance) {
  return std::hypot(state.pose.x - task.goal_x, state.pose.y - task.goal_y) <= goal_tolerance;
}

Eigen::Vector3d body_up(double roll, double pitch, double yaw) {
  // Third column of Rz(yaw) Ry(pitch) Rx(roll).
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  return {cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr};
}

int untraversable_poses(const TimedTrajectory& traj, const TerrainMap& map, const RobotModel& model) {
  int n = 0;
  for (const Pose2& p : traj.poses) {
    if (!map.contains(p.x, p.y) || map.is_obstacle(p.x, p.y)) {
      ++n;
      continue;
    }
    const Eigen::Vector3d up = map_se2_to_se3(p, map, model).normal;
    if (!TraversableOrientation(up, model).traversable(p.yaw)) ++n;
  }
  return n;
}

EpisodeConfig with_planner_limits(const EpisodeConfig& cfg, const LocalPlanner& planner) {
  EpisodeConfig out = cfg;
  out.mpc.take_limits(planner.limits());
  return out;
}

EpisodeResult run_episode(const World& world, const RobotSpec& robot, const EpisodeTask& task, LocalPlanner& planner,
                          const EpisodeConfig& given) {
  given.validate();
  const EpisodeConfig cfg = with_planner_limits(given, planner);
  cfg.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  Simulation sim(world, robot, cfg.sim, task.start);
  const RobotModel model = RobotModel::from_robot(robot);
  MpcTracker mpc(cfg.mpc);
  planner.reset();

  // Built once, and only for a planner that asks for it (the world's mapped heights, as
  // the global path sources get them).
  std::optional<TerrainMap> prior;
  if (planner.uses_prior_map()) prior.emplace(world.mapped_heights());

  const std::int64_t replan_every = steps_per(cfg.sim.physics_hz, cfg.replan_hz);
  const std::int64_t control_every = steps_per(cfg.sim.physics_hz, cfg.control_hz);
  const double dt = sim.dt();
  const double control_period = 1.0 / cfg.control_hz;

  EpisodeResult res;
  res.log_every = static_cast<int>(steps_per(cfg.sim.physics_hz, cfg.log_hz));
  // Room for a typical episode; longer ones grow the vector.
  res.series.reserve(static_cast<std::size_t>(std::min(cfg.timeout_s * cfg.sim.physics_hz, 2.0e5)) + 2);

  const auto record = [&](const SimState& s) {
    EpisodeSample e;
    e.t = s.t;
    e.x = s.pose.x;
    e.y = s.pose.y;
    e.z = s.z;
    e.roll = s.roll;
    e.pitch = s.pitch;
    e.yaw = s.yaw;
    e.v = s.v;
    e.omega = s.omega;
    e.cmd_v = s.cmd_v;
    e.cmd_omega = s.cmd_omega;
    // The ground plane under the wheels is the body's own plane: the real margin of
    // the real robot (contact geometry), not what any planner believes.
    const Eigen::Vector3d n = body_up(s.roll, s.pitch, s.yaw);
    if (n.allFinite() && n.z() > 0) {
      e.stability_margin = stability_margin(n, s.yaw, model);
      e.H = TraversableOrientation(n, model).H(s.yaw);
    } else {
      e.stability_margin = -std::abs(std::acos(std::clamp(n.z(), -1.0, 1.0)));
      e.H = 0.0;
    }
    res.series.push_back(e);
  };

  TimedTrajectory traj;  // the latest successful plan
  double traj_t0 = 0.0;  // simulated time its first pose refers to
  double cmd_v = 0.0, cmd_w = 0.0;
  double last_cmd_t = -control_period;
  double charged_s = 0.0;  // compute time not yet charged to a command
  struct Pending {
    std::int64_t step;
    double v, w;
  };
  std::deque<Pending> pending;
  int replan_index = 0;

  const auto finish = [&](EpisodeStatus status, std::string detail) {
    res.status = status;
    res.detail = std::move(detail);
  };

  record(sim.state());
  bool done = false;
  for (std::int64_t i = 0; !done; ++i) {
    const SimState truth = sim.state();
    const double t = sim.time();
    if (goal_reached(truth, task, cfg.goal_tolerance)) {
      std::ostringstream s;
      s << "within " << cfg.goal_tolerance << " m of the goal";
      finish(EpisodeStatus::kReached, s.str());
      break;
    }
    // Counted in steps so that the timeout is exact whatever the rounding of time().
    if (static_cast<double>(i) * dt >= cfg.timeout_s - 0.5 * dt) {
      std::ostringstream s;
      s << "not within " << cfg.goal_tolerance << " m of the goal after " << cfg.timeout_s << " s";
      finish(EpisodeStatus::kTimeout, s.str());
      break;
    }

    const bool replan = i % replan_every == 0;
    const bool control = i % control_every == 0;
    SimState sensed;
    auto tick = std::chrono::steady_clock::now();
    // Adds the time since the last tick to a stage and moves the tick on.
    const auto lap = [&tick](double& stage) {
      const auto now = std::chrono::steady_clock::now();
      stage += std::chrono::duration<double, std::milli>(now - tick).count();
      tick = now;
    };
    if (replan || control) sensed = sim.sensed_state();
    lap(res.stage_ms.sensing);

    if (replan) {
      Heightfield sensed_map = sim.local_map();
      lap(res.stage_ms.sensing);
      const TerrainMap local(std::move(sensed_map));
      lap(res.stage_ms.map);
      PlanningProblem problem;
      problem.map = &local;
      problem.state = to_robot_state(sensed);
      problem.goal_x = task.goal_x;
      problem.goal_y = task.goal_y;
      problem.goal_yaw = task.goal_yaw;
      problem.global_path = task.global_path.get();
      problem.prior_map = prior ? &*prior : nullptr;
      PlanResult plan;
      const auto w0 = std::chrono::steady_clock::now();
      try {
        plan = planner.plan(problem);
      } catch (const std::exception& e) {
        res.plan_latency_ms.push_back(ms_since(w0));
        finish(EpisodeStatus::kPlannerFailure, std::string("planner '") + planner.name() + "' threw: " + e.what());
        break;
      } catch (...) {
        res.plan_latency_ms.push_back(ms_since(w0));
        finish(EpisodeStatus::kPlannerFailure, "planner '" + planner.name() + "' threw a non-standard exception");
        break;
      }
      const double ms = ms_since(w0);
      res.plan_latency_ms.push_back(ms);
      lap(res.stage_ms.plan);
      if (cfg.charge_compute_time) charged_s += ms * 1e-3;
      ReplanRecord rec;
      rec.index = replan_index++;
      rec.t = t;
      rec.status = plan.status;
      if (plan.status == PlanStatus::kNumericalFailure) {
        res.replans.push_back(rec);
        finish(EpisodeStatus::kNumericalFailure, "planner reported a numerical failure: " + plan.message);
        break;
      }
      if (plan.status == PlanStatus::kOk) {
        const TimedTrajectory& tr = plan.trajectory;
        if (!finite_trajectory(tr)) {
          res.replans.push_back(rec);
          finish(EpisodeStatus::kNumericalFailure, "planner returned a non-finite trajectory");
          break;
        }
        if (tr.empty() || tr.dt.size() + 1 != tr.poses.size()) {
          res.replans.push_back(rec);
          finish(EpisodeStatus::kPlannerFailure, "planner returned ok with a malformed trajectory (" +
                                                     std::to_string(tr.poses.size()) + " poses, " +
                                                     std::to_string(tr.dt.size()) + " gaps)");
          break;
        }
        traj = tr;
        traj_t0 = t;
        rec.trajectory = tr;
        rec.untraversable = untraversable_poses(tr, local, model);
        if (rec.untraversable > 0) ++res.plans_untraversable;
      } else {
        // Keep tracking the previous plan, as a robot would; a planner that never
        // succeeds leaves the robot standing until the timeout.
        ++res.plan_failures;
      }
      res.replans.push_back(std::move(rec));
      lap(res.stage_ms.check);
    }

    if (control) {
      double v = 0.0, w = 0.0;
      if (!traj.empty()) {
        const auto m0 = std::chrono::steady_clock::now();
        const MpcCommand c = mpc.compute(sensed.pose, traj, t - traj_t0, cmd_v, cmd_w, t - last_cmd_t);
        const double ms = ms_since(m0);
        res.mpc_latency_ms.push_back(ms);
        if (cfg.charge_compute_time) charged_s += ms * 1e-3;
        if (!c.ok) {
          finish(EpisodeStatus::kNumericalFailure, "MPC tracker failed: " + c.message);
          break;
        }
        v = c.v;
        w = c.omega;
      }
      cmd_v = v;
      cmd_w = w;
      last_cmd_t = t;
      if (!cfg.charge_compute_time) {
        sim.set_command(v, w);
      } else {
        pending.push_back({i + static_cast<std::int64_t>(std::ceil(charged_s / dt)), v, w});
        charged_s = 0.0;
      }
    }
    while (!pending.empty() && pending.front().step <= i) {
      sim.set_command(pending.front().v, pending.front().w);
      pending.pop_front();
    }
    lap(res.stage_ms.track);

    sim.step();
    const SimState s = sim.state();
    lap(res.stage_ms.physics);
    record(s);
    lap(res.stage_ms.record);
    if (const auto end = drive_end(sim, s)) {
      finish(end->status, end->detail);
      done = true;
    }
  }
  res.end_time = sim.time();
  res.wall_time_s = ms_since(wall0) * 1e-3;

  const TimeSeries& ts = res.series;
  res.upsilon = upsilon(ts);
  res.max_abs_roll = max_abs_roll(ts);
  res.max_abs_pitch = max_abs_pitch(ts);
  res.time_to_goal = time_to_goal(ts, task.goal_x, task.goal_y, cfg.goal_tolerance);
  res.path_length = path_length(ts);
  res.final_distance_to_goal = std::hypot(ts.back().x - task.goal_x, ts.back().y - task.goal_y);
  res.min_stability_margin = min_stability_margin(ts);
  res.time_h_zero = time_with_h_zero(ts);
  res.stuck_at = detect_stuck(ts, cfg.sim.stuck_window_s, cfg.sim.stuck_progress_m);
  return res;
}

}  // namespace capbench
