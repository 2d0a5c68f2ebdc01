#include "capbench/experiments/suite.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>
#include <unistd.h>

#include "capbench/experiments/experiment.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/rng.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/terrain_map.hpp"
#include "capbench/worlds/world.hpp"
#include "capbench/worlds/yaml_reader.hpp"

namespace fs = std::filesystem;

namespace capbench {

std::string difficulty_bin(double straight_max_slope_deg, double detour_ratio) {
  if (straight_max_slope_deg >= 35.0 || detour_ratio >= 1.5) return "hard";
  if (straight_max_slope_deg >= 20.0 || detour_ratio >= 1.15) return "medium";
  return "easy";
}

const std::vector<std::string>& difficulty_bins() {
  static const std::vector<std::string> bins = {"easy", "medium", "hard"};
  return bins;
}

std::string split_of_seed(std::uint64_t seed, double test_fraction) {
  const double u = static_cast<double>(Rng::mix(seed, 0x73706c6974ull) >> 11) * 0x1.0p-53;
  return u < test_fraction ? "test" : "train";
}

namespace {

// Shortest decimal text that reads back as the same double.
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// v rounded to `digits` decimals: the nearest double to the decimal, so that it prints
// as that decimal.
double round_to(double v, int digits) {
  const double p = std::pow(10.0, digits);
  return std::round(v * p) / p;
}

// A drawn parameter: `key` is a terrain key, or "components[K].key" for a mixture's
// component K.
struct Range {
  std::string key;
  double lo = 0, hi = 0;
  bool integer = false;
};

struct Family {
  std::string name;
  int worlds = 0;
  YAML::Node terrain;
  std::vector<Range> ranges;
  std::string field;  // "families[i]"
};

struct Suite {
  std::string file, name, description;
  std::uint64_t seed = 0;
  int tasks_per_world = 5;
  int candidates_per_task = 4;
  double len_lo = 12, len_hi = 25, test_fraction = 0.5;
  double size_x = 40, size_y = 40, resolution = 0.1;
  std::string robot;  // absolute
  YAML::Node ground;  // optional
  RouteCheckConfig route;
  std::vector<Family> families;
  YAML::Node experiment;  // without split
  std::string split = "all";
};

// Where a range's key lands in a terrain node; fails naming the range for a component
// index the family's terrain does not have.
YAML::Node target_of(YAML::Node terrain, const std::string& key, std::string* leaf, const YamlReader& r,
                     const std::string& field) {
  const std::string pre = "components[";
  if (key.rfind(pre, 0) != 0) {
    *leaf = key;
    return terrain;
  }
  const auto close = key.find("].", pre.size());
  if (close == std::string::npos) r.fail(field, "'" + excerpt(key) + "': expected components[K].KEY");
  const std::string idx = key.substr(pre.size(), close - pre.size());
  if (idx.empty() || idx.size() > 2 || idx.find_first_not_of("0123456789") != std::string::npos)
    r.fail(field, "'" + excerpt(key) + "': expected components[K].KEY");
  const std::size_t k = std::stoul(idx);
  YAML::Node comps = terrain["components"];
  if (!comps.IsSequence() || k >= comps.size() || !comps[k].IsMap())
    r.fail(field, "'" + excerpt(key) + "': the terrain has no component " + idx);
  *leaf = key.substr(close + 2);
  return comps[k];
}

std::vector<Range> read_ranges(const YamlReader& fr, const char* which, bool integer, const YAML::Node& terrain) {
  std::vector<Range> out;
  fr.mark_used(which);
  if (!fr.has(which)) return out;
  const YAML::Node n = fr.node()[which];
  if (!n.IsMap()) fr.fail(which, "expected a mapping KEY: [lo, hi]");
  for (const auto& kv : n) {
    Range rg;
    rg.key = kv.first.as<std::string>();
    rg.integer = integer;
    const std::string field = std::string(which) + "." + excerpt(rg.key);
    const YAML::Node v = kv.second;
    if (!v.IsSequence() || v.size() != 2 || !v[0].IsScalar() || !v[1].IsScalar())
      fr.fail(field, "expected [lo, hi]");
    try {
      rg.lo = v[0].as<double>();
      rg.hi = v[1].as<double>();
    } catch (const YAML::Exception&) {
      fr.fail(field, "expected two numbers [lo, hi]");
    }
    if (!std::isfinite(rg.lo) || !std::isfinite(rg.hi) || rg.hi < rg.lo) fr.fail(field, "needs finite lo <= hi");
    if (integer && (rg.lo != std::floor(rg.lo) || rg.hi != std::floor(rg.hi) || std::fabs(rg.hi) > 1e6 ||
                    std::fabs(rg.lo) > 1e6))
      fr.fail(field, "expected two integers");
    for (const char* own : {"generator", "size", "resolution", "seed"})
      if (rg.key == own) fr.fail(field, "is set by the suite, not drawn");
    std::string leaf;
    YAML::Node tgt = target_of(YAML::Clone(terrain), rg.key, &leaf, fr, field);
    if (tgt[leaf].IsDefined()) fr.fail(field, "is also a fixed key of the terrain: give it once");
    out.push_back(rg);
  }
  return out;
}

Suite read_suite(const std::string& file) {
  Suite s;
  s.file = file;
  const fs::path base = fs::absolute(fs::path(file)).parent_path();
  YAML::Node root = load_yaml_file(file);
  // `base: FILE` (relative to this file, in the same folder): its keys, with this
  // file's top-level keys in their place.
  if (root.IsMap() && root["base"]) {
    const YamlReader top(root, file);
    const std::string b = top.get_path_name("base");
    if (b.find('/') != std::string::npos) top.fail("base", "must name a suite file in the same folder");
    const std::string bfile = (base / b).string();
    std::error_code ec;
    if (!fs::is_regular_file(bfile, ec)) top.fail("base", "'" + excerpt(b) + "': file not found");
    YAML::Node merged = YAML::Clone(load_yaml_file(bfile));
    if (!merged.IsMap() || merged["base"]) top.fail("base", "must name a suite without a base of its own");
    for (const auto& kv : root)
      if (kv.first.as<std::string>() != "base") merged[kv.first.as<std::string>()] = kv.second;
    root = merged;
  }
  const YamlReader r(root, file);
  s.name = r.get_path_name("name");
  s.description = r.get_string("description", "");
  s.seed = r.get_u64("seed", 1);
  s.tasks_per_world = r.get_int("tasks_per_world", s.tasks_per_world);
  if (s.tasks_per_world < 1 || s.tasks_per_world > 50) r.fail("tasks_per_world", "must be in [1, 50]");
  s.candidates_per_task = r.get_int("candidates_per_task", s.candidates_per_task);
  if (s.candidates_per_task < 1 || s.candidates_per_task > 20) r.fail("candidates_per_task", "must be in [1, 20]");
  if (r.has("task_length_m")) {
    const auto l = r.get_doubles("task_length_m", 2, 2);
    s.len_lo = l[0];
    s.len_hi = l[1];
  } else {
    r.mark_used("task_length_m");
  }
  if (!(s.len_lo >= 1.0 && s.len_hi >= s.len_lo)) r.fail("task_length_m", "must be [lo, hi] with 1 <= lo <= hi");
  s.test_fraction = r.get_double("test_fraction", s.test_fraction);
  if (!(s.test_fraction >= 0.0 && s.test_fraction <= 1.0)) r.fail("test_fraction", "must be in [0, 1]");
  if (r.has("size")) {
    const auto z = r.get_doubles("size", 2, 2);
    s.size_x = z[0];
    s.size_y = z[1];
  } else {
    r.mark_used("size");
  }
  s.resolution = r.get_double("resolution", s.resolution);
  require_positive(r, "resolution", s.resolution);
  if (!(s.size_x > 0 && s.size_y > 0)) r.fail("size", "both sides must be > 0");
  // Tasks are drawn 2 m inside the map: it must hold the shortest task.
  if (std::hypot(s.size_x - 4.0, s.size_y - 4.0) < s.len_lo) r.fail("size", "too small for the shortest task (2 m margins)");
  const fs::path robot = r.get_string("robot", "../worlds/robots/scout2.yaml");
  s.robot = (robot.is_absolute() ? robot : base / robot).lexically_normal().string();
  std::error_code ec;
  if (!fs::is_regular_file(s.robot, ec)) r.fail("robot", "'" + excerpt(robot.string()) + "': file not found");
  r.mark_used("ground");
  if (r.has("ground")) {
    s.ground = YAML::Clone(root["ground"]);
    if (!s.ground.IsMap()) r.fail("ground", "expected a mapping");
  }
  if (r.has("route_check")) {
    const YamlReader rc = r.child("route_check");
    s.route.max_slope_deg = rc.get_double("max_slope_deg", s.route.max_slope_deg);
    s.route.footprint_radius_m = rc.get_double("footprint_radius_m", s.route.footprint_radius_m);
    s.route.clearance_m = rc.get_double("clearance_m", s.route.clearance_m);
    s.route.cell_m = rc.get_double("cell_m", s.route.cell_m);
    if (!(s.route.max_slope_deg > 0 && s.route.max_slope_deg < 45)) rc.fail("max_slope_deg", "must be in (0, 45)");
    require_positive(rc, "footprint_radius_m", s.route.footprint_radius_m);
    require_non_negative(rc, "clearance_m", s.route.clearance_m);
    if (!(s.route.cell_m >= 0.05 && s.route.cell_m <= 2.0)) rc.fail("cell_m", "must be in [0.05, 2] m");
    rc.finish();
  } else {
    r.mark_used("route_check");
  }

  // Overrides every family's count (a smaller suite of the same families).
  const int per_family = r.get_int("worlds_per_family", -1);
  if (r.has("worlds_per_family") && (per_family < 0 || per_family > 10000))
    r.fail("worlds_per_family", "must be in [0, 10000]");
  const auto fams = r.children("families");
  if (fams.empty()) r.fail("families", "needs at least one family");
  std::map<std::string, int> names;
  int total = 0;
  for (std::size_t i = 0; i < fams.size(); ++i) {
    const YamlReader& fr = fams[i];
    Family f;
    f.field = "families[" + std::to_string(i) + "]";
    f.name = fr.get_path_name("name");
    if (!names.emplace(f.name, 0).second) fr.fail("name", "duplicate family name '" + f.name + "'");
    f.worlds = fr.get_int("worlds");
    if (f.worlds < 0 || f.worlds > 10000) fr.fail("worlds", "must be in [0, 10000]");
    if (per_family >= 0) f.worlds = per_family;
    total += f.worlds;
    const YamlReader t = fr.child("terrain");
    if (!t.has("generator")) t.fail("generator", "is required");
    for (const char* own : {"size", "resolution", "seed"})
      if (t.has(own)) t.fail(own, "is the suite's (set it once at the top)");
    f.terrain = YAML::Clone(t.node());
    f.ranges = read_ranges(fr, "ranges", false, f.terrain);
    for (Range& rg : read_ranges(fr, "int_ranges", true, f.terrain)) f.ranges.push_back(rg);
    fr.finish();
    s.families.push_back(std::move(f));
  }
  if (total < 1 || total > 10000) r.fail("families", "the suite needs 1 to 10000 worlds in all");

  r.mark_used("experiment");
  const YAML::Node e = root["experiment"];
  if (!e.IsDefined() || !e.IsMap()) r.fail("experiment", "is required: a mapping with the experiment's keys");
  s.experiment = YAML::Node(YAML::NodeType::Map);
  for (const auto& kv : e) {
    const std::string k = kv.first.as<std::string>();
    if (k == "split") {
      s.split = kv.second.IsScalar() ? kv.second.Scalar() : "";
      if (s.split != "all" && s.split != "train" && s.split != "test")
        r.fail("experiment.split", "must be all, train or test");
    } else if (k == "worlds") {
      r.fail("experiment.worlds", "is the suite's: its worlds are the generated ones");
    } else {
      s.experiment[k] = YAML::Clone(kv.second);
    }
  }
  r.finish();
  return s;
}

// The text of a YAML node in block style with flow sequences, indented by `indent`.
std::string emit(const YAML::Node& n, int indent) {
  YAML::Emitter em;
  em.SetSeqFormat(YAML::Flow);
  em << n;
  std::istringstream in(em.c_str());
  std::string out, line;
  while (std::getline(in, line)) out += std::string(static_cast<std::size_t>(indent), ' ') + line + "\n";
  return out;
}

struct Drawn {
  YAML::Node terrain;  // with size, resolution, seed and the drawn values
  std::vector<std::pair<std::string, std::string>> parameters;
};

Drawn draw_terrain(const Suite& s, const Family& f, std::uint64_t seed) {
  Drawn d;
  YAML::Node t(YAML::NodeType::Map);
  t["generator"] = f.terrain["generator"];
  YAML::Node size(YAML::NodeType::Sequence);
  size.push_back(num(s.size_x));
  size.push_back(num(s.size_y));
  t["size"] = size;
  t["resolution"] = num(s.resolution);
  t["seed"] = std::to_string(seed);
  for (const auto& kv : YAML::Clone(f.terrain))
    if (kv.first.as<std::string>() != "generator") t[kv.first.as<std::string>()] = kv.second;
  Rng rng(Rng::mix(seed, 0x706172616d73ull));
  const YamlReader dummy(YAML::Node(YAML::NodeType::Map), s.file, f.field);
  for (const Range& rg : f.ranges) {
    const double u = rng.uniform();
    std::string text;
    if (rg.integer) {
      const double span = rg.hi - rg.lo + 1.0;
      text = std::to_string(static_cast<long long>(rg.lo + std::min(std::floor(u * span), span - 1.0)));
    } else {
      text = num(round_to(rg.lo + (rg.hi - rg.lo) * u, 3));
    }
    std::string leaf;
    YAML::Node tgt = target_of(t, rg.key, &leaf, dummy, "ranges");
    tgt[leaf] = text;
    d.parameters.emplace_back(rg.key, text);
  }
  d.terrain = t;
  return d;
}

std::string world_text(const Suite& s, const Family& f, const std::string& name, int index, const std::string& split,
                       const Drawn& d, const std::string& robot_rel, const std::vector<SuiteTaskRecord>& tasks) {
  std::ostringstream y;
  y << "# Generated by `capbench suite generate` from suite '" << s.name << "' (world " << index << ", family "
    << f.name << "); regenerated from its terrain keys and seed when loaded.\n";
  y << "name: " << name << "\n";
  y << "description: " << nlohmann::json(s.name + " suite, family " + f.name).dump() << "\n";
  y << "robot: " << nlohmann::json(robot_rel).dump() << "\n";
  y << "suite: {name: " << s.name << ", family: " << f.name << ", split: " << split << ", index: " << index << "}\n";
  if (s.ground) {
    YAML::Emitter em;
    em.SetMapFormat(YAML::Flow);
    em << s.ground;
    y << "ground: " << em.c_str() << "\n";
  }
  y << "terrain:\n" << emit(d.terrain, 2);
  if (!tasks.empty()) {
    y << "tasks:\n";
    for (const SuiteTaskRecord& t : tasks) {
      y << "  - {name: " << t.name << ", start: [" << num(t.start_x) << ", " << num(t.start_y) << ", "
        << num(t.start_yaw) << "], goal: [" << num(t.goal_x) << ", " << num(t.goal_y) << "], difficulty: {bin: " << t.bin
        << ", straight_max_slope_deg: " << num(round_to(t.route.straight_max_slope_deg, 2))
        << ", detour_ratio: " << num(round_to(t.route.detour_ratio, 3))
        << ", route_length_m: " << num(round_to(t.route.length_m, 3))
        << ", obstacle_density: " << num(round_to(t.route.obstacle_density, 5)) << "}}\n";
    }
  }
  return y.str();
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

// Candidate tasks on a loaded world until `want` pass the route check from a
// standable start, or the budget is spent. Starts and goals lie 2 m inside the map,
// are rounded to 1 cm (and the heading to 1 mrad) before they are checked, so the file
// holds exactly what was checked.
// How hard a task is for ranking candidates: the straight line's steepest slope over
// the pitch tip angle (35 deg) plus the detour beyond the line over 0.5 (bins' scales).
double difficulty_score(const RouteCheck& rc) {
  return std::min(rc.straight_max_slope_deg, 60.0) / 35.0 + (rc.detour_ratio - 1.0) / 0.5;
}

std::vector<SuiteTaskRecord> draw_tasks(const Suite& s, const World& w, std::uint64_t seed, int* candidates) {
  const TerrainMap map(w.mapped_heights());
  const RouteChecker checker(map, s.route);
  const GridGeometry& g = map.geometry();
  const double m = 2.0;
  Rng rng(Rng::mix(seed, 0x7461736b73ull));
  std::vector<SuiteTaskRecord> out, admitted;
  const int budget = 60 * s.tasks_per_world * s.candidates_per_task;
  for (*candidates = 0; *candidates < budget && static_cast<int>(out.size()) < s.tasks_per_world;) {
    ++*candidates;
    const double sx = round_to(rng.uniform(g.origin_x + m, g.x_max() - m), 2);
    const double sy = round_to(rng.uniform(g.origin_y + m, g.y_max() - m), 2);
    const double len = rng.uniform(s.len_lo, s.len_hi);
    const double dir = rng.uniform(-M_PI, M_PI);
    const double gx = round_to(sx + len * std::cos(dir), 2), gy = round_to(sy + len * std::sin(dir), 2);
    if (gx < g.origin_x + m || gx > g.x_max() - m || gy < g.origin_y + m || gy > g.y_max() - m) continue;
    const double straight = std::hypot(gx - sx, gy - sy);
    if (straight < s.len_lo - 0.01 || straight > s.len_hi + 0.01) continue;
    if (!checker.passable({sx, sy}) || !checker.passable({gx, gy})) continue;
    // Tasks of one world start apart, so that they measure different ground.
    bool apart = true;
    for (const auto& t : out)
      if (std::hypot(t.start_x - sx, t.start_y - sy) < 3.0 && std::hypot(t.goal_x - gx, t.goal_y - gy) < 3.0) apart = false;
    if (!apart) continue;
    RouteCheck rc = checker.check({sx, sy}, {gx, gy});
    if (!rc.found) continue;
    SuiteTaskRecord t;
    t.start_x = sx;
    t.start_y = sy;
    t.start_yaw = round_to(std::atan2(gy - sy, gx - sx), 3);
    t.goal_x = gx;
    t.goal_y = gy;
    rc.route.clear();
    t.route = rc;
    t.bin = difficulty_bin(rc.straight_max_slope_deg, rc.detour_ratio);
    // Each task is the hardest of `candidates_per_task` admitted candidates (by
    // difficulty_score), so that suites lean towards hard but solvable tasks.
    admitted.push_back(t);
    if (static_cast<int>(admitted.size()) == s.candidates_per_task) {
      auto best = std::max_element(admitted.begin(), admitted.end(), [](const auto& a, const auto& b) {
        return difficulty_score(a.route) < difficulty_score(b.route);
      });
      best->name = "t" + std::to_string(out.size());
      out.push_back(*best);
      admitted.clear();
    }
  }
  return out;
}

std::string difficulty_text(const Suite& s, const SuiteResult& res) {
  std::map<std::string, std::map<std::string, int>> count;  // family -> bin -> tasks
  std::map<std::string, std::map<std::string, int>> split_count;
  std::vector<double> slope, detour;
  for (const auto& w : res.worlds)
    for (const auto& t : w.tasks) {
      ++count[w.family][t.bin];
      ++split_count[w.split][t.bin];
      slope.push_back(t.route.straight_max_slope_deg);
      detour.push_back(t.route.detour_ratio);
    }
  std::ostringstream o;
  o << "# Suite '" << s.name << "': tasks per difficulty bin\n\n";
  o << "Bins (suite.hpp): hard = the straight line meets >= 35 deg (or an obstacle) or the proved route is >= 1.5 x "
       "the line; medium = >= 20 deg or >= 1.15 x; easy otherwise. Every task passed the route check (every sample "
       "under a " << num(s.route.footprint_radius_m) << " m footprint below " << num(s.route.max_slope_deg)
    << " deg, " << num(s.route.clearance_m) << " m clear of obstacles).\n\n";
  o << "| family | worlds | easy | medium | hard |\n|---|---|---|---|---|\n";
  std::map<std::string, int> worlds_of;
  for (const auto& w : res.worlds) ++worlds_of[w.family];
  std::map<std::string, int> total;
  for (const Family& f : s.families) {
    o << "| " << f.name << " | " << worlds_of[f.name];
    for (const auto& b : difficulty_bins()) {
      o << " | " << count[f.name][b];
      total[b] += count[f.name][b];
    }
    o << " |\n";
  }
  o << "| all | " << res.worlds.size();
  for (const auto& b : difficulty_bins()) o << " | " << total[b];
  o << " |\n";
  for (const char* sp : {"train", "test"}) {
    int nw = 0;
    for (const auto& w : res.worlds) nw += w.split == sp;
    o << "| (" << sp << ") | " << nw;
    for (const auto& b : difficulty_bins()) o << " | " << split_count[sp][b];
    o << " |\n";
  }
  const auto quant = [](std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
  };
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "\nStraight-line steepest slope [deg]: p10 %.1f, median %.1f, p90 %.1f. Detour ratio of the proved "
                "route: p10 %.3f, median %.3f, p90 %.3f.\n",
                quant(slope, 0.1), quant(slope, 0.5), quant(slope, 0.9), quant(detour, 0.1), quant(detour, 0.5),
                quant(detour, 0.9));
  o << buf;
  return o.str();
}

nlohmann::ordered_json manifest(const Suite& s, const SuiteResult& res) {
  nlohmann::ordered_json j;
  j["suite"] = s.name;
  j["seed"] = s.seed;
  j["tasks_per_world"] = s.tasks_per_world;
  j["candidates_per_task"] = s.candidates_per_task;
  j["task_length_m"] = {s.len_lo, s.len_hi};
  j["test_fraction"] = s.test_fraction;
  j["route_check"] = {{"max_slope_deg", s.route.max_slope_deg},
                      {"footprint_radius_m", s.route.footprint_radius_m},
                      {"clearance_m", s.route.clearance_m},
                      {"cell_m", s.route.cell_m}};
  j["split"] = s.split;
  nlohmann::ordered_json ws = nlohmann::ordered_json::array();
  for (const auto& w : res.worlds) {
    nlohmann::ordered_json wj;
    wj["name"] = w.name;
    wj["index"] = w.index;
    wj["family"] = w.family;
    wj["seed"] = w.seed;
    wj["split"] = w.split;
    wj["file"] = w.file;
    wj["draws"] = w.draws;
    wj["candidates"] = w.candidates;
    nlohmann::ordered_json pj = nlohmann::ordered_json::object();
    for (const auto& [k, v] : w.parameters) pj[k] = nlohmann::ordered_json::parse(v);  // numbers as drawn
    wj["parameters"] = pj;
    nlohmann::ordered_json tj = nlohmann::ordered_json::array();
    for (const auto& t : w.tasks)
      tj.push_back({{"name", t.name},
                    {"start", {t.start_x, t.start_y, t.start_yaw}},
                    {"goal", {t.goal_x, t.goal_y}},
                    {"bin", t.bin},
                    {"straight_m", round_to(t.route.straight_m, 3)},
                    {"straight_max_slope_deg", round_to(t.route.straight_max_slope_deg, 2)},
                    {"route_length_m", round_to(t.route.length_m, 3)},
                    {"detour_ratio", round_to(t.route.detour_ratio, 3)},
                    {"obstacle_density", round_to(t.route.obstacle_density, 5)},
                    {"passable_fraction", round_to(t.route.passable_fraction, 4)}});
    wj["tasks"] = tj;
    ws.push_back(wj);
  }
  j["worlds"] = ws;
  return j;
}

std::string experiment_text(const Suite& s, const SuiteResult& res, const std::string& which, const std::string& name) {
  YAML::Node e(YAML::NodeType::Map);
  e["name"] = name;
  if (!s.experiment["description"])
    e["description"] = s.name + " suite (" + which + " worlds), written by capbench suite generate";
  for (const auto& kv : s.experiment) e[kv.first.as<std::string>()] = kv.second;
  if (s.experiment["name"]) e["name"] = name;  // the suite names its experiments
  std::ostringstream y;
  y << "# Written by `capbench suite generate` from suite '" << s.name << "': "
    << (which == "all" ? std::string("every world") : "the " + which + " worlds") << ".\n";
  y << emit(e, 0);
  y << "worlds:\n";
  for (const auto& w : res.worlds) {
    if (which != "all" && w.split != which) continue;
    y << "  - {file: " << w.file << ", tasks: [";
    for (std::size_t k = 0; k < w.tasks.size(); ++k) y << (k ? ", " : "") << w.tasks[k].name;
    y << "]}\n";
  }
  return y.str();
}

// The suite's experiment keys (planners, sources, settings, variation) checked as
// `capbench run` reads them, before any world is generated, on a flat stand-in world:
// bad input is one line, and no progress line precedes it.
void check_experiment(const Suite& s, const fs::path& tmp) {
  const fs::path world = tmp / "check-world.yaml", exp = tmp / "check-experiment.yaml";
  std::ostringstream w;
  w << "name: check\nrobot: " << nlohmann::json(s.robot).dump() << "\nterrain: {generator: plane, size: [20, 20], "
    << "resolution: 0.1}\ntasks: [{name: t0, start: [3, 10, 0], goal: [17, 10]}]\n";
  write_text(world, w.str());
  SuiteResult stand_in;
  SuiteWorldRecord r;
  r.file = world.filename().string();
  r.split = "train";
  r.tasks.resize(1);
  r.tasks[0].name = "t0";
  stand_in.worlds.push_back(r);
  write_text(exp, experiment_text(s, stand_in, "all", s.name));
  try {
    (void)load_experiment(exp.string());
  } catch (const InputError& err) {
    const std::string what = err.field().empty() ? err.rule() : err.field() + ": " + err.rule();
    throw InputError(s.file, "experiment", "the experiment it writes is refused: " + what);
  }
  std::error_code ec;
  fs::remove(world, ec);
  fs::remove(exp, ec);
}

}  // namespace

SuiteResult generate_suite(const std::string& suite_file, const std::string& out_dir,
                           void (*progress)(const std::string&)) {
  const Suite s = read_suite(suite_file);
  std::error_code ec;
  const fs::path out = fs::absolute(fs::path(out_dir)).lexically_normal();
  if (fs::exists(fs::symlink_status(out, ec)) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec)))
    throw InputError("<cli>", "--out", "'" + out_dir + "' exists and is not an empty folder: choose another");
  // Built under a sibling, renamed at the end: a failure leaves no partial suite.
  const fs::path tmp = out.parent_path() / (".tmp-suite-" + std::to_string(::getpid()) + "-" + out.filename().string());
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp / "worlds", ec);
  if (ec) throw std::runtime_error("cannot create " + tmp.string() + ": " + ec.message());
  struct Cleanup {
    fs::path p;
    bool keep = false;
    ~Cleanup() {
      std::error_code e;
      if (!keep) fs::remove_all(p, e);
    }
  } cleanup{tmp};

  check_experiment(s, tmp);
  // Every family's terrain keys, on one draw each, before the first progress line.
  for (const Family& f : s.families) {
    if (f.worlds == 0) continue;
    const fs::path probe = tmp / "check-world.yaml";
    write_text(probe, world_text(s, f, "check", 0, "train", draw_terrain(s, f, s.seed), s.robot, {}));
    try {
      (void)load_world(probe.string());
    } catch (const InputError& e) {
      const std::string what = e.field().empty() ? e.rule() : e.field() + ": " + e.rule();
      throw InputError(s.file, f.field + ".terrain", "refused: " + what);
    }
    fs::remove(probe, ec);
  }

  // Relative to the worlds' folder: the same from every checkout.
  const std::string robot_rel = portable_path(s.robot, out / "worlds");
  SuiteResult res;
  res.name = s.name;
  int index = 0;
  for (const Family& f : s.families) {
    for (int k = 0; k < f.worlds; ++k, ++index) {
      char nbuf[32];
      std::snprintf(nbuf, sizeof nbuf, "-%03d", index);
      SuiteWorldRecord wr;
      wr.name = s.name + nbuf;
      wr.family = f.name;
      wr.index = index;
      wr.file = "worlds/" + wr.name + ".yaml";
      const fs::path file = tmp / wr.file;
      constexpr int kMaxDraws = 20;
      for (wr.draws = 1; wr.draws <= kMaxDraws; ++wr.draws) {
        // The world's seed: from the suite's seed, the index and the draw, 32 bits so
        // that it reads as an ordinary seed in the world file.
        wr.seed = Rng::mix(Rng::mix(s.seed, static_cast<std::uint64_t>(index)), static_cast<std::uint64_t>(wr.draws)) >> 32;
        wr.split = split_of_seed(wr.seed, s.test_fraction);
        const Drawn d = draw_terrain(s, f, wr.seed);
        wr.parameters = d.parameters;
        write_text(file, world_text(s, f, wr.name, index, wr.split, d, robot_rel, {}));
        World w;
        try {
          w = load_world(file.string());
        } catch (const InputError& e) {
          const std::string what = e.field().empty() ? e.rule() : e.field() + ": " + e.rule();
          throw InputError(s.file, f.field + ".terrain", "its world " + std::to_string(index) + " is refused: " + what);
        }
        wr.tasks = draw_tasks(s, w, wr.seed, &wr.candidates);
        if (static_cast<int>(wr.tasks.size()) == s.tasks_per_world) break;
      }
      if (wr.draws > kMaxDraws)
        throw InputError(s.file, f.field, "no world of family '" + f.name + "' in " + std::to_string(kMaxDraws) +
                                              " draws admitted " + std::to_string(s.tasks_per_world) +
                                              " tasks that pass the route check: make its terrain gentler");
      write_text(file, world_text(s, f, wr.name, index, wr.split,
                                  draw_terrain(s, f, wr.seed), robot_rel, wr.tasks));
      if (progress) {
        std::ostringstream p;
        int bins[3] = {0, 0, 0};
        for (const auto& t : wr.tasks)
          for (int b = 0; b < 3; ++b) bins[b] += t.bin == difficulty_bins()[static_cast<std::size_t>(b)];
        p << wr.name << " " << f.name << " (" << wr.split << "): " << wr.tasks.size() << " tasks from " << wr.candidates
          << " candidates, draw " << wr.draws << "; easy/medium/hard " << bins[0] << "/" << bins[1] << "/" << bins[2];
        progress(p.str());
      }
      res.worlds.push_back(std::move(wr));
    }
  }

  write_text(tmp / "suite.json", manifest(s, res).dump(2) + "\n");
  write_text(tmp / "difficulty.md", difficulty_text(s, res));
  const std::string main_name = s.name;
  write_text(tmp / "experiment.yaml", experiment_text(s, res, s.split, main_name));
  write_text(tmp / "train.yaml", experiment_text(s, res, "train", s.name + "-train"));
  if (s.split != "all" && std::none_of(res.worlds.begin(), res.worlds.end(),
                                      [&](const SuiteWorldRecord& w) { return w.split == s.split; }))
    throw InputError(s.file, "experiment.split", "no world of the suite is " + s.split);
  if (std::none_of(res.worlds.begin(), res.worlds.end(), [](const SuiteWorldRecord& w) { return w.split == "train"; }))
    fs::remove(tmp / "train.yaml", ec);
  if (fs::exists(out, ec)) fs::remove(out, ec);  // the empty folder
  fs::rename(tmp, out, ec);
  if (ec) throw std::runtime_error("cannot move the suite into " + out.string() + ": " + ec.message());
  cleanup.keep = true;
  return res;
}

}  // namespace capbench
