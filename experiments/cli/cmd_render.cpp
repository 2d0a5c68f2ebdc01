// capbench render WORLD [--camera chase|top|orbit] [--size WxH] [--robot x,y,yaw]
//                       [--trajectory traj.csv] [--pies N] --out FILE.png
//
// Builds a render::Scene from a world file and what the options name, renders it
// offscreen through EGL and writes a PNG. Without a usable EGL display it exits 2
// with one line saying what was tried.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "capbench/experiments/cli.hpp"
#include "capbench/planners/robot_model.hpp"
#include "capbench/planners/traversable_orientation.hpp"
#include "capbench/render/geometry.hpp"
#include "capbench/render/renderer.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct RenderOptions {
  std::string world;
  std::string out;
  std::string camera = "orbit";
  std::string size = "1280x720";
  std::string robot;       // "x,y,yaw"; default: the trajectory's first pose, else the task start
  bool no_robot = false;
  std::string trajectory;  // planned trajectory CSV (red, with arrows)
  std::string executed;    // executed path CSV (blue)
  int pies = 0;
  double pie_radius = 0.6;  // [m]
  int pie_sectors = 24;
  int arrows = 12;
  std::string eye, target;  // explicit camera "x,y,z"
  double fov = 45.0;        // [deg]
  std::string tree_mesh;    // mesh for trees that name none
  int samples = 4;
  std::string egl = "auto";
  // --episode DIR --at SECONDS | --at-event come with the closed-loop issue: they
  // fill the same SceneInputs (robot pose, executed path, current plan) from the
  // episode log, see scene_inputs_from_options().
};

// What a snapshot shows beyond the world itself, however it was obtained.
struct SceneInputs {
  std::optional<Pose2> robot;
  std::vector<render::PathPose> planned;
  std::vector<Eigen::Vector3d> executed;
  int pies = 0;
};

struct Trajectory {
  std::vector<double> x, y, z, yaw;  // z may be empty
};

// Reads the columns of a `capbench plan` trajectory CSV (t,x,y,z,yaw,...) by name;
// x and y are required, z and yaw optional (yaw then follows the path).
Trajectory read_trajectory(const std::string& path, const std::string& option) {
  std::ifstream f(path);
  if (!f) throw InputError(path, option, "cannot be read");
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(f, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) {
      c.erase(0, c.find_first_not_of(" \t\r"));
      c.erase(c.find_last_not_of(" \t\r") + 1);
      header.push_back(c);
    }
  }
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int cx = column("x"), cy = column("y"), cz = column("z"), cyaw = column("yaw");
  if (cx < 0 || cy < 0) throw InputError(path, "header", "needs columns x and y (as `capbench plan` writes)", 1);
  Trajectory t;
  while (std::getline(f, line)) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) {
      try {
        std::size_t pos = 0;
        v.push_back(std::stod(c, &pos));
        if (!std::isfinite(v.back())) throw std::invalid_argument(c);
      } catch (const std::exception&) {
        throw InputError(path, "", "'" + c + "' is not a finite number", line_no);
      }
    }
    if (v.size() < header.size())
      throw InputError(path, "", "has " + std::to_string(v.size()) + " values, the header " +
                                     std::to_string(header.size()), line_no);
    t.x.push_back(v[cx]);
    t.y.push_back(v[cy]);
    if (cz >= 0) t.z.push_back(v[cz]);
    if (cyaw >= 0) t.yaw.push_back(v[cyaw]);
  }
  if (t.x.size() < 2) throw InputError(path, option, "needs at least 2 poses");
  if (cyaw < 0) {
    for (std::size_t k = 0; k < t.x.size(); ++k) {
      const std::size_t a = k + 1 < t.x.size() ? k : k - 1;
      t.yaw.push_back(std::atan2(t.y[a + 1] - t.y[a], t.x[a + 1] - t.x[a]));
    }
  }
  return t;
}

// Least-squares plane through the samples of the square of half size `half` [m]
// around (x, y): the ground a robot standing there rests on.
struct GroundPlane {
  double z;
  Eigen::Vector3d normal;
};
GroundPlane footprint_plane(const Heightfield& h, double x, double y, double half) {
  const GridGeometry& g = h.geometry();
  const int r = std::max(1, static_cast<int>(std::ceil(half / g.resolution)));
  const int ci = std::clamp(g.nearest_i(x), 0, g.nx - 1), cj = std::clamp(g.nearest_j(y), 0, g.ny - 1);
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int j = std::max(0, cj - r); j <= std::min(g.ny - 1, cj + r); ++j)
    for (int i = std::max(0, ci - r); i <= std::min(g.nx - 1, ci + r); ++i) {
      const Eigen::Vector3d q(g.x_of(i) - x, g.y_of(j) - y, 1.0);
      A += q * q.transpose();
      b += q * h.at(i, j);
    }
  const Eigen::Vector3d abc = A.ldlt().solve(b);
  if (!abc.allFinite()) return {h.height(x, y), h.normal(x, y)};
  return {abc.z(), Eigen::Vector3d(-abc.x(), -abc.y(), 1.0).normalized()};
}

// Sector flags of a pie from CAP's traversable-orientation function for the
// planner's robot model (the contact rectangle and CoM height of the robot file);
// sector k is judged at its middle heading.
std::vector<bool> pie_sectors(const Eigen::Vector3d& normal, const RobotModel& model, int sectors) {
  const TraversableOrientation to(normal.normalized(), model);
  std::vector<bool> out;
  for (int k = 0; k < sectors; ++k) out.push_back(to.traversable(wrap_angle(2.0 * kPi * (k + 0.5) / sectors)));
  return out;
}

render::RobotBody body_on_ground(const Heightfield& h, const RobotSpec& spec, const Pose2& pose) {
  const GroundPlane p = footprint_plane(h, pose.x, pose.y, 0.5 * std::max(spec.wheelbase, spec.track));
  render::RobotBody b;
  b.position = {pose.x, pose.y, p.z};
  const Eigen::Vector3d fx = render::heading_in_plane(pose.yaw, p.normal);
  b.rotation.col(0) = fx;
  b.rotation.col(1) = p.normal.cross(fx);
  b.rotation.col(2) = p.normal;
  b.body_length = spec.body_length;
  b.body_width = spec.body_width;
  b.body_height = spec.body_height;
  b.wheel_radius = spec.wheel_radius;
  b.wheel_width = spec.wheel_width;
  b.track = spec.track;
  b.wheelbase = spec.wheelbase;
  return b;
}

Eigen::Vector3d parse_point(const std::string& text, const std::string& option) {
  const auto v = parse_numbers(text, option, 3, 3);
  return {v[0], v[1], v[2]};
}

SceneInputs scene_inputs_from_options(const RenderOptions& o, const World& w) {
  SceneInputs in;
  if (!o.trajectory.empty()) {
    const Trajectory t = read_trajectory(o.trajectory, "--trajectory");
    const std::size_t n = t.x.size();
    const int arrows = std::max(0, o.arrows);
    for (std::size_t k = 0; k < n; ++k) {
      render::PathPose p;
      p.position = {t.x[k], t.y[k], t.z.empty() ? 0.0 : t.z[k]};
      p.yaw = t.yaw[k];
      in.planned.push_back(p);
    }
    for (int a = 0; a < arrows && arrows > 0; ++a) {
      const std::size_t k = arrows == 1 ? 0 : static_cast<std::size_t>(std::lround(a * (n - 1.0) / (arrows - 1)));
      in.planned[k].arrow = true;
    }
    in.robot = Pose2{t.x[0], t.y[0], t.yaw[0]};
  }
  if (!o.executed.empty()) {
    const Trajectory t = read_trajectory(o.executed, "--executed");
    for (std::size_t k = 0; k < t.x.size(); ++k) in.executed.emplace_back(t.x[k], t.y[k], t.z.empty() ? 0.0 : t.z[k]);
  }
  if (!o.robot.empty()) in.robot = parse_pose(o.robot, "--robot", false);
  if (!in.robot && !w.tasks.empty()) in.robot = w.tasks.front().start;
  if (o.no_robot) in.robot.reset();
  if (o.pies < 0) throw InputError("<cli>", "--pies", std::to_string(o.pies) + ": must be >= 0");
  if (o.pies > 0 && in.planned.empty()) throw InputError("<cli>", "--pies", "needs --trajectory (pies sit on its poses)");
  in.pies = o.pies;
  return in;
}

void run_render(const RenderOptions& o) {
  render::RenderConfig cfg;
  {
    const auto x = o.size.find('x');
    int wpx = 0, hpx = 0;
    try {
      if (x == std::string::npos) throw std::invalid_argument(o.size);
      std::size_t p1 = 0, p2 = 0;
      wpx = std::stoi(o.size.substr(0, x), &p1);
      hpx = std::stoi(o.size.substr(x + 1), &p2);
      if (p1 != x || p2 != o.size.size() - x - 1) throw std::invalid_argument(o.size);
    } catch (const std::exception&) {
      throw InputError("<cli>", "--size", "'" + o.size + "': expected WIDTHxHEIGHT, e.g. 1280x720");
    }
    if (wpx < 16 || hpx < 16 || wpx > 8192 || hpx > 8192)
      throw InputError("<cli>", "--size", "'" + o.size + "': each side must be in [16, 8192]");
    cfg.width = wpx;
    cfg.height = hpx;
  }
  if (o.samples < 1 || o.samples > 16) throw InputError("<cli>", "--samples", std::to_string(o.samples) + ": must be in [1, 16]");
  cfg.samples = o.samples;
  if (o.egl == "auto")
    cfg.platform = render::EglPlatform::automatic;
  else if (o.egl == "surfaceless")
    cfg.platform = render::EglPlatform::surfaceless;
  else if (o.egl == "device")
    cfg.platform = render::EglPlatform::device;
  else
    throw InputError("<cli>", "--egl", "'" + o.egl + "': must be auto, surfaceless or device");
  if (!(o.pie_radius > 0.0)) throw InputError("<cli>", "--pie-radius", "must be > 0");
  if (o.pie_sectors < 1 || o.pie_sectors > 360) throw InputError("<cli>", "--pie-sectors", "must be in [1, 360]");
  if (!(o.fov > 1.0 && o.fov < 170.0)) throw InputError("<cli>", "--fov", "must be in (1, 170) degrees");
  if (o.eye.empty() != o.target.empty()) throw InputError("<cli>", "--eye", "--eye and --target go together");

  const World w = load_world(o.world);
  const RobotSpec spec = load_robot(w.robot_file);
  const SceneInputs in = scene_inputs_from_options(o, w);
  const RobotModel model = RobotModel::from_robot(spec);
  const Heightfield& ground = w.ground;
  const GridGeometry& g = ground.geometry();

  render::Scene scene;
  scene.terrain = &ground;
  scene.trees = w.trees;
  if (!o.tree_mesh.empty())
    for (Tree& t : scene.trees)
      if (t.mesh.empty()) t.mesh = o.tree_mesh;
  // Red where the robot would tip standing still, whatever its heading: the smaller
  // of its two static tip angles.
  scene.hazard_slope_deg = std::min(spec.roll_tip_angle(), spec.pitch_tip_angle()) * 180.0 / kPi;
  if (in.robot) {
    for (const Tree& t : w.trees)
      if (std::hypot(t.x - in.robot->x, t.y - in.robot->y) < t.radius)
        throw InputError("<cli>", "--robot", "stands inside a tree trunk");
    scene.robot = body_on_ground(ground, spec, *in.robot);
  }
  scene.planned = in.planned;
  scene.executed_path = in.executed;
  for (int k = 0; k < in.pies; ++k) {
    const std::size_t n = in.planned.size();
    const std::size_t idx = in.pies == 1 ? 0 : static_cast<std::size_t>(std::lround(k * (n - 1.0) / (in.pies - 1)));
    const Eigen::Vector3d& p = in.planned[idx].position;
    const GroundPlane plane = footprint_plane(ground, p.x(), p.y(), 0.5 * std::max(spec.wheelbase, spec.track));
    render::Pie pie;
    pie.centre = {p.x(), p.y(), plane.z};
    pie.normal = plane.normal;
    pie.radius = o.pie_radius;
    pie.sector_traversable = pie_sectors(plane.normal, model, o.pie_sectors);
    scene.pies.push_back(pie);
  }

  const double aspect = static_cast<double>(cfg.width) / cfg.height;
  if (!o.eye.empty()) {
    scene.camera.eye = parse_point(o.eye, "--eye");
    scene.camera.target = parse_point(o.target, "--target");
    if ((scene.camera.eye - scene.camera.target).norm() < 1e-6)
      throw InputError("<cli>", "--eye", "must differ from --target");
    scene.camera.fov_y_deg = o.fov;
    scene.camera.far_m = 10.0 * (g.size_x() + g.size_y() + ground.z_max() - ground.z_min()) + 100.0;
  } else if (o.camera == "top") {
    scene.camera = render::top_camera(g, ground.z_min(), ground.z_max(), aspect);
  } else if (o.camera == "chase") {
    const Pose2 at = in.robot ? *in.robot : Pose2{g.origin_x + 0.5 * g.size_x(), g.origin_y + 0.5 * g.size_y(), 0.0};
    scene.camera = render::chase_camera({at.x, at.y, ground.height(at.x, at.y)}, at.yaw);
  } else if (o.camera == "orbit") {
    const Eigen::Vector3d centre(g.origin_x + 0.5 * g.size_x(), g.origin_y + 0.5 * g.size_y(),
                                 0.5 * (ground.z_min() + ground.z_max()));
    scene.camera = render::orbit_camera(centre, 0.5 * std::max(g.size_x(), g.size_y()));
  } else {
    throw InputError("<cli>", "--camera", "'" + o.camera + "': must be chase, top or orbit");
  }

  std::optional<render::Renderer> renderer;
  try {
    renderer.emplace(cfg);
  } catch (const render::EglUnavailable& e) {
    throw InputError("<egl>", "", e.what());
  }
  const auto t0 = std::chrono::steady_clock::now();
  const render::Image img = renderer->render(scene);
  const auto t1 = std::chrono::steady_clock::now();
  render::write_png(o.out, img);  // atomic; an unwritable --out is an InputError
  const auto t2 = std::chrono::steady_clock::now();

  nlohmann::ordered_json j;
  j["out"] = o.out;
  j["size"] = {cfg.width, cfg.height};
  j["camera"] = o.eye.empty() ? o.camera : "explicit";
  j["triangles"] = renderer->last_triangle_count();
  j["pies"] = scene.pies.size();
  j["egl_platform"] = renderer->info().platform;
  j["gl_renderer"] = renderer->info().renderer;
  // Latencies are measurements beside the result, never inputs to it.
  j["render_ms"] = std::chrono::duration<double, std::milli>(t1 - t0).count();
  j["png_ms"] = std::chrono::duration<double, std::milli>(t2 - t1).count();
  std::cout << j.dump() << "\n";
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render an offscreen snapshot of a world to a PNG (EGL, no window)");
  cmd->add_option("WORLD", o->world, "World YAML file")->required();
  cmd->add_option("--out", o->out, "PNG file to write")->required();
  cmd->add_option("--camera", o->camera, "Camera preset: chase, top or orbit")->capture_default_str();
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT [px]")->capture_default_str();
  cmd->add_option("--robot", o->robot, "Robot pose x,y,yaw [m, m, rad] (default: trajectory start, else task start)");
  cmd->add_flag("--no-robot", o->no_robot, "Draw no robot");
  cmd->add_option("--trajectory", o->trajectory, "Planned trajectory CSV (columns t,x,y,z,yaw,...), drawn red");
  cmd->add_option("--executed", o->executed, "Executed path CSV (columns x,y[,z]), drawn blue");
  cmd->add_option("--pies", o->pies, "Traversable-orientation pies at N poses along the trajectory")
      ->capture_default_str();
  cmd->add_option("--pie-radius", o->pie_radius, "Pie radius [m]")->capture_default_str();
  cmd->add_option("--pie-sectors", o->pie_sectors, "Sectors per pie")->capture_default_str();
  cmd->add_option("--arrows", o->arrows, "Pose arrows along the trajectory")->capture_default_str();
  cmd->add_option("--eye", o->eye, "Explicit camera position x,y,z [m] (with --target)");
  cmd->add_option("--target", o->target, "Explicit camera target x,y,z [m]");
  cmd->add_option("--fov", o->fov, "Explicit camera vertical field of view [deg]")->capture_default_str();
  cmd->add_option("--tree-mesh", o->tree_mesh, "Mesh file (assimp, Y-up) for trees that name none");
  cmd->add_option("--samples", o->samples, "Multisamples per pixel (1 = off)")->capture_default_str();
  cmd->add_option("--egl", o->egl, "EGL platform: auto, surfaceless or device")->capture_default_str();
  cmd->callback([o] { run_render(*o); });
}

}  // namespace capbench
