// capbench world info|import|export
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "capbench/experiments/cli.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/importers.hpp"
#include "capbench/worlds/png_io.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

namespace {

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::floor(p * (v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double round_to(double v, double q) {
  const double inv = std::round(1.0 / q);
  return std::round(v * inv) / inv;
}

nlohmann::ordered_json world_info(const World& w) {
  const auto& g = w.ground.geometry();
  std::vector<double> slopes;
  slopes.reserve(w.ground.data().size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) slopes.push_back(std::atan(w.ground.sample_gradient(i, j).norm()) * 180.0 / M_PI);
  const double smax = *std::max_element(slopes.begin(), slopes.end());
  const double p95 = percentile(slopes, 0.95);
  const double p50 = percentile(slopes, 0.50);

  nlohmann::ordered_json j;
  j["name"] = w.name;
  j["file"] = w.file;
  j["size_m"] = {round_to(g.size_x(), 1e-6), round_to(g.size_y(), 1e-6)};
  j["bounds"] = {g.origin_x, g.origin_y, round_to(g.x_max(), 1e-6), round_to(g.y_max(), 1e-6)};
  j["resolution_m"] = g.resolution;
  j["samples"] = {g.nx, g.ny};
  j["z_min"] = round_to(w.ground.z_min(), 1e-4);
  j["z_max"] = round_to(w.ground.z_max(), 1e-4);
  j["slope_deg"] = {{"p50", round_to(p50, 0.01)}, {"p95", round_to(p95, 0.01)}, {"max", round_to(smax, 0.01)}};
  j["obstacles"] = w.trees.size();
  nlohmann::ordered_json tasks = nlohmann::ordered_json::array();
  for (const auto& t : w.tasks) {
    const double len = std::hypot(t.goal_x - t.start.x, t.goal_y - t.start.y);
    tasks.push_back({{"name", t.name},
                     {"start", {t.start.x, t.start.y, t.start.yaw}},
                     {"goal", {t.goal_x, t.goal_y}},
                     {"straight_line_m", round_to(len, 0.001)}});
  }
  j["tasks"] = tasks;
  j["robot"] = w.robot_file;
  return j;
}

// ---- world import ----

struct ImportArgs {
  std::string file, out, sdf, size, z_range, name, robot, format = "auto", up_axis;
  double resolution = 0.0;   // [m] 0: the source's own
  double tree_radius = 0.2;  // [m] trunk radius where an SDF model has no mesh
};

std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }  // JSON strings are YAML too

// The built-in robot of the source tree this CLI was built from: found from this file's
// compile-time path, else upwards from the executable (build folders sit in the tree).
std::string builtin_robot() {
  namespace fs = std::filesystem;
  const fs::path rel = fs::path("worlds") / "robots" / "scout2.yaml";
  std::error_code ec;
  const fs::path src(__FILE__);
  if (src.is_absolute()) {
    const fs::path p = (src.parent_path().parent_path().parent_path() / rel).lexically_normal();
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  for (fs::path d = fs::read_symlink("/proc/self/exe", ec).parent_path(); !ec && !d.empty(); d = d.parent_path()) {
    if (fs::is_regular_file(d / rel, ec)) return (d / rel).lexically_normal().string();
    if (d == d.root_path()) break;
  }
  return "";
}

// Two free, gentle, far-apart points for the default task. "Gentle": the steepest sample
// within 0.5 m (about the Scout's half length) is under the threshold, tried from 10 up to
// 25 degrees; "free": 0.6 m from every trunk and from the map's edge.
Task choose_default_task(const Heightfield& hf, const std::vector<Tree>& trees, const std::string& file) {
  const auto& g = hf.geometry();
  const int k = std::max(1, static_cast<int>(std::ceil(0.5 / g.resolution)));
  std::vector<double> slope(static_cast<std::size_t>(g.nx) * g.ny), tmp(slope.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      slope[static_cast<std::size_t>(j) * g.nx + i] = std::atan(hf.sample_gradient(i, j).norm()) * 180.0 / M_PI;
  for (int j = 0; j < g.ny; ++j)  // separable max filter over a (2k+1)^2 window
    for (int i = 0; i < g.nx; ++i) {
      double m = 0.0;
      for (int a = std::max(0, i - k); a <= std::min(g.nx - 1, i + k); ++a)
        m = std::max(m, slope[static_cast<std::size_t>(j) * g.nx + a]);
      tmp[static_cast<std::size_t>(j) * g.nx + i] = m;
    }
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      double m = 0.0;
      for (int b = std::max(0, j - k); b <= std::min(g.ny - 1, j + k); ++b)
        m = std::max(m, tmp[static_cast<std::size_t>(b) * g.nx + i]);
      slope[static_cast<std::size_t>(j) * g.nx + i] = m;
    }
  constexpr double kMargin = 0.6;  // [m]
  // At most about 40 x 40 candidates, so the all-pairs search stays small.
  const int stride = std::max(1, std::max(g.nx, g.ny) / 40);
  for (double limit : {10.0, 15.0, 20.0, 25.0}) {
    std::vector<std::pair<double, double>> cand;
    for (int j = 0; j < g.ny; j += stride)
      for (int i = 0; i < g.nx; i += stride) {
        const double x = g.x_of(i), y = g.y_of(j);
        if (x < g.origin_x + kMargin || x > g.x_max() - kMargin || y < g.origin_y + kMargin || y > g.y_max() - kMargin)
          continue;
        if (slope[static_cast<std::size_t>(j) * g.nx + i] >= limit) continue;
        bool free = true;
        for (const auto& t : trees) free = free && std::hypot(x - t.x, y - t.y) >= t.radius + kMargin;
        if (free) cand.emplace_back(x, y);
      }
    double best = -1.0;
    std::size_t ba = 0, bb = 0;
    for (std::size_t a = 0; a < cand.size(); ++a)
      for (std::size_t b = a + 1; b < cand.size(); ++b) {
        const double d = std::hypot(cand[a].first - cand[b].first, cand[a].second - cand[b].second);
        if (d > best + 1e-12) best = d, ba = a, bb = b;
      }
    if (best >= 0.25 * std::hypot(g.size_x(), g.size_y()) && best > 0.0) {
      Task t;
      t.name = "default";
      t.start = {cand[ba].first, cand[ba].second,
                 std::atan2(cand[bb].second - cand[ba].second, cand[bb].first - cand[ba].first)};
      t.goal_x = cand[bb].first;
      t.goal_y = cand[bb].second;
      return t;
    }
  }
  throw InputError(file, "tasks", "no two free points with slopes under 25 degrees for a default task");
}

void remove_quietly(const std::string& p) {
  std::error_code ec;
  std::filesystem::remove(p, ec);
}

void run_import(const ImportArgs& a) {
  namespace fs = std::filesystem;
  ImportOptions opt;
  opt.format = terrain_format_from_name(a.format, a.file, "--format");
  if (!(a.resolution >= 0.0) || !std::isfinite(a.resolution))
    throw InputError(a.file, "--resolution", "= " + num(a.resolution) + ": must be >= 0 (0: the source's own)");
  opt.resolution = a.resolution;
  opt.up_axis = a.up_axis;
  if (!a.size.empty()) {
    const auto v = parse_numbers(a.size, "--size", 2, 2);
    if (!(v[0] > 0 && v[1] > 0)) throw InputError(a.file, "--size", "'" + a.size + "': both sides must be > 0");
    opt.size = std::array<double, 2>{v[0], v[1]};
  }
  if (!a.z_range.empty()) {
    const auto v = parse_numbers(a.z_range, "--z-range", 2, 2);
    if (!(v[1] >= v[0])) throw InputError(a.file, "--z-range", "'" + a.z_range + "': max must be >= min");
    opt.z_range = std::array<double, 2>{v[0], v[1]};
  }
  const std::string out = a.out;
  const fs::path out_path(out);
  if (out_path.filename().empty()) throw InputError(out, "-o", "needs a file name");
  fs::path asc_path = out_path;
  asc_path.replace_extension(".asc");
  const std::string asc = asc_path.string();
  if (asc == out) throw InputError(out, "-o", "the world file must not end in .asc (the terrain goes there)");
  std::error_code ec;
  const fs::path out_dir = fs::absolute(out_path, ec).parent_path();
  if (!fs::is_directory(out_dir, ec)) throw InputError(out, "-o", "folder " + out_dir.string() + " does not exist");

  ImportReport rep;
  const Heightfield hf = import_terrain(a.file, opt, &rep);
  std::vector<Tree> trees;
  if (!a.sdf.empty()) trees = import_sdf_obstacles(a.sdf, a.tree_radius, &hf);
  const Task task = choose_default_task(hf, trees, a.file);
  const std::string robot = a.robot.empty() ? builtin_robot() : fs::absolute(a.robot).lexically_normal().string();
  if (robot.empty()) throw InputError("<cli>", "--robot", "the built-in robot file was not found: give --robot");
  if (!fs::is_regular_file(robot, ec)) throw InputError(robot, "--robot", "robot file not found");
  const std::string name = a.name.empty() ? out_path.stem().string() : a.name;

  std::ostringstream y;
  y << "# Written by `capbench world import`; the terrain is the ESRI grid beside this file.\n";
  y << "name: " << quoted(name) << "\n";
  y << "description: " << quoted("imported from " + fs::path(a.file).filename().string() +
                                 (a.sdf.empty() ? "" : " with obstacles from " + fs::path(a.sdf).filename().string()))
    << "\n";
  y << "robot: " << quoted(robot) << "\n";
  y << "terrain:\n";
  y << "  file: " << quoted(asc_path.filename().string()) << "\n";
  y << "  format: esri\n";
  y << "  source:\n";
  y << "    path: " << quoted(fs::absolute(a.file).lexically_normal().string()) << "\n";
  y << "    format: " << quoted(rep.format) << "\n";
  y << "    resolution_m: " << num(hf.resolution()) << "\n";
  y << "    holes_filled: " << rep.holes_filled << "\n";
  y << "    source_points: " << rep.source_points << "\n";
  if (!rep.up_axis.empty()) y << "    up_axis: " << quoted(rep.up_axis) << "\n";
  if (!a.sdf.empty()) y << "    sdf: " << quoted(fs::absolute(a.sdf).lexically_normal().string()) << "\n";
  if (trees.empty()) y << "obstacles: []\n";
  else y << "obstacles:\n";
  for (const auto& t : trees) {
    y << "  - {x: " << num(t.x) << ", y: " << num(t.y) << ", radius: " << num(t.radius) << ", height: " << num(t.height);
    if (!t.mesh.empty()) y << ", mesh: " << quoted(fs::absolute(t.mesh).lexically_normal().string());
    y << "}\n";
  }
  y << "tasks:\n";
  y << "  - {name: default, start: [" << num(task.start.x) << ", " << num(task.start.y) << ", " << num(task.start.yaw)
    << "], goal: [" << num(task.goal_x) << ", " << num(task.goal_y) << "]}\n";

  // Both files or neither: write both under temporary names, then rename them in place,
  // and check that the result loads before reporting success.
  const std::string tag = ".partial." + std::to_string(::getpid());
  const std::string asc_tmp = asc + tag, yaml_tmp = out + tag;
  World w;
  try {
    write_esri_ascii(hf, asc_tmp);
    write_file_atomic(yaml_tmp, y.str());
    fs::rename(asc_tmp, asc);
    fs::rename(yaml_tmp, out);
    w = load_world(out);
  } catch (...) {
    remove_quietly(asc_tmp);
    remove_quietly(yaml_tmp);
    remove_quietly(asc);
    remove_quietly(out);
    throw;
  }
  nlohmann::ordered_json j = world_info(w);
  j["terrain_file"] = asc;
  j["format"] = rep.format;
  j["source_points"] = rep.source_points;
  j["holes_filled"] = rep.holes_filled;
  if (rep.format.rfind("pcd", 0) == 0) j["non_ground_cells"] = rep.non_ground_cells;
  if (!rep.up_axis.empty()) j["up_axis"] = rep.up_axis;
  std::cout << j.dump(2) << "\n";
}

// ---- world export ----

// Slope classes for the picture [deg]: what the Scout drives freely, with care, rarely, never.
constexpr double kSlopeClasses[3] = {20.0, 30.0, 40.0};
constexpr std::uint8_t kSlopeColours[4][3] = {{46, 160, 67}, {240, 210, 40}, {245, 130, 30}, {210, 40, 40}};

void run_export(const std::string& world_file, const std::string& png) {
  const World w = load_world(world_file);
  const auto& g = w.ground.geometry();
  std::string slope_png = png;
  if (slope_png.size() > 4 && slope_png.compare(slope_png.size() - 4, 4, ".png") == 0) slope_png.resize(slope_png.size() - 4);
  slope_png += ".slope.png";
  const double z0 = w.ground.z_min(), z1 = w.ground.z_max();
  const double span = z1 > z0 ? z1 - z0 : 1.0;
  std::vector<std::uint16_t> elev(static_cast<std::size_t>(g.nx) * g.ny);
  std::vector<std::uint8_t> rgb(elev.size() * 3);
  std::size_t counts[4] = {0, 0, 0, 0};
  for (int j = 0; j < g.ny; ++j) {
    const int r = g.ny - 1 - j;  // image row 0 is the +y edge
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t p = static_cast<std::size_t>(r) * g.nx + i;
      elev[p] = static_cast<std::uint16_t>(std::lround((w.ground.at(i, j) - z0) / span * 65535.0));
      const double s = std::atan(w.ground.sample_gradient(i, j).norm()) * 180.0 / M_PI;
      const int c = s < kSlopeClasses[0] ? 0 : s < kSlopeClasses[1] ? 1 : s < kSlopeClasses[2] ? 2 : 3;
      ++counts[c];
      for (int k = 0; k < 3; ++k) rgb[p * 3 + k] = kSlopeColours[c][k];
    }
  }
  write_png_gray16(png, g.nx, g.ny, elev.data());
  try {
    write_png_rgb(slope_png, g.nx, g.ny, 3, rgb.data());
  } catch (...) {
    remove_quietly(png);
    throw;
  }
  const double n = static_cast<double>(elev.size());
  nlohmann::ordered_json j;
  j["world"] = world_file;
  j["elevation_png"] = png;
  j["slope_png"] = slope_png;
  j["size_px"] = {g.nx, g.ny};
  j["resolution_m"] = g.resolution;
  j["z_min"] = z0;
  j["z_max"] = z1;
  j["elevation_encoding"] = "16-bit grey, 0 = z_min, 65535 = z_max, row 0 = +y edge";
  j["slope_classes_deg"] = {{"green", "< 20"}, {"yellow", "20-30"}, {"orange", "30-40"}, {"red", ">= 40"}};
  j["slope_fraction"] = {{"green", round_to(counts[0] / n, 1e-4)},
                         {"yellow", round_to(counts[1] / n, 1e-4)},
                         {"orange", round_to(counts[2] / n, 1e-4)},
                         {"red", round_to(counts[3] / n, 1e-4)}};
  std::cout << j.dump(2) << "\n";
}

}  // namespace

void add_world_commands(CLI::App& app) {
  CLI::App* world = app.add_subcommand("world", "Inspect, import and export worlds");
  world->require_subcommand(1);

  auto info_file = std::make_shared<std::string>();
  CLI::App* info = world->add_subcommand("info", "Print a world's summary as one JSON object");
  info->add_option("WORLD", *info_file, "World YAML file")->required();
  info->callback([info_file] {
    const World w = load_world(*info_file);
    std::cout << world_info(w).dump(2) << "\n";
  });

  auto ia = std::make_shared<ImportArgs>();
  CLI::App* imp = world->add_subcommand(
      "import", "Import a terrain file (PNG, DAE/OBJ/STL, PCD, ESRI .asc) into a world: WORLD.yaml + WORLD.asc");
  imp->add_option("FILE", ia->file, "Terrain file")->required();
  imp->add_option("-o,--output", ia->out, "World YAML to write (the heightfield goes to the same name with .asc)")
      ->required();
  imp->add_option("--resolution", ia->resolution, "Output grid spacing [m] (default: the source's own; 0.1 for meshes and clouds)");
  imp->add_option("--sdf", ia->sdf, "Gazebo SDF world whose model poses become obstacles");
  imp->add_option("--size", ia->size, "PNG: extent X,Y [m] the image spans");
  imp->add_option("--z-range", ia->z_range, "PNG: ZMIN,ZMAX [m] that grey 0..max maps to");
  imp->add_option("--name", ia->name, "World name (default: the output file's stem)");
  imp->add_option("--format", ia->format, "auto, png, mesh, pcd or esri (default: from the extension)");
  imp->add_option("--up-axis", ia->up_axis, "Meshes: X_UP, Y_UP or Z_UP (default: as the file declares; Z_UP for OBJ/STL)");
  imp->add_option("--tree-radius", ia->tree_radius, "Trunk radius [m] for SDF models without a mesh (default 0.2)");
  imp->add_option("--robot", ia->robot, "Robot YAML the world refers to (default: the built-in scout2.yaml)");
  imp->callback([ia] { run_import(*ia); });

  auto ew = std::make_shared<std::string>();
  auto ep = std::make_shared<std::string>();
  CLI::App* exp = world->add_subcommand("export", "Write a world's elevation (16-bit PNG) and slope image (OUT.slope.png)");
  exp->add_option("WORLD", *ew, "World YAML file")->required();
  exp->add_option("--png", *ep, "Elevation PNG to write; the slope image goes beside it")->required();
  exp->callback([ew, ep] { run_export(*ew, *ep); });
}

}  // namespace capbench
