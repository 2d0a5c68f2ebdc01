// `capbench export-failures`: the .npz archive of a run's failures, read back by numpy
// (Debian's python3-numpy, an independent reader of the ZIP and .npy formats) and
// checked against the episodes' own summary.json and timeseries.csv.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../support/run_cli.hpp"
#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/failures.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {
namespace {

namespace fs = std::filesystem;
using testing::count_lines;
using testing::read_file;
using testing::run_cli;
using testing::run_command;
using testing::source_dir;
using testing::TempDir;

// Debian's interpreter first: it is the one python3-numpy installs into.
std::string python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

bool have_numpy() { return run_command(python() + " -c 'import numpy' >/dev/null").code == 0; }

// Every array of an .npz as numpy loads it: {name: {dtype, shape, values (flattened; NaN
// as null, infinities as strings)}}.
nlohmann::json load_npz(const TempDir& d, const std::string& file) {
  const std::string script = d.write("load_npz.py",
                                     "import json, math, sys\n"
                                     "import numpy as np\n"
                                     "d = np.load(sys.argv[1])\n"
                                     "def num(x):\n"
                                     "    if isinstance(x, float) and math.isnan(x): return None\n"
                                     "    if isinstance(x, float) and math.isinf(x): return str(x)\n"
                                     "    return x\n"
                                     "out = {k: {'dtype': d[k].dtype.str, 'shape': list(d[k].shape),\n"
                                     "           'values': [num(x) for x in d[k].ravel().tolist()]} for k in d.files}\n"
                                     "print(json.dumps(out))\n");
  const auto r = run_command(python() + " " + script + " " + file);
  EXPECT_EQ(r.code, 0) << r.err;
  return nlohmann::json::parse(r.out.empty() ? "{}" : r.out);
}

std::vector<std::size_t> shape(const nlohmann::json& a) { return a["shape"].get<std::vector<std::size_t>>(); }

// The cells of a CSV line, as the test reads them itself.
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string c; std::getline(s, c, ',');) out.push_back(c);
  return out;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& file) {
  std::ifstream f(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string l; std::getline(f, l);)
    if (!l.empty()) rows.push_back(cells(l));
  return rows;
}

std::string smoke_hill() { return source_dir() + "/experiments/worlds/smoke_hill.yaml"; }

// A real run whose episodes time out after 2 s: every one is a failure. Two planners and
// two global sources, one repetition.
std::string timed_out_run(TempDir& d) {
  const std::string exp = d.write("e.yaml",
                                  "name: failing\n"
                                  "seed: 5\n"
                                  "repetitions: 1\n"
                                  "worlds: [{file: " + smoke_hill() + "}]\n"
                                  "global_sources: [{source: none}, {source: hybrid_astar}]\n"
                                  "planners: [{planner: cap}, {planner: teb}]\n"
                                  "settings: {episode.timeout_s: 2}\n");
  const auto run = run_cli("run " + exp + " --out " + d.file("run") + " --no-table");
  EXPECT_EQ(run.code, 0) << run.err;
  return d.file("run");
}

std::vector<fs::path> episode_dirs(const std::string& run) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(run + "/episodes")) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(CliExportFailures, ArchiveHoldsEveryFailureWithItsLastSecondsAndTerrain) {
  if (!have_numpy()) GTEST_SKIP() << "python3-numpy is not installed (python3-scipy brings it)";
  TempDir d;
  const std::string run = timed_out_run(d);
  const auto ex = run_cli("export-failures " + run + " --out " + d.file("f.npz"));
  ASSERT_EQ(ex.code, 0) << ex.err;
  EXPECT_EQ(ex.err, "");
  EXPECT_EQ(count_lines(ex.out), 1) << ex.out;
  const nlohmann::json a = load_npz(d, d.file("f.npz"));

  std::vector<nlohmann::json> failed;
  std::vector<fs::path> failed_dirs;
  for (const fs::path& e : episode_dirs(run)) {
    const auto s = nlohmann::json::parse(read_file((e / "summary.json").string()));
    if (!s["success"].get<bool>()) {
      failed.push_back(s);
      failed_dirs.push_back(e);
    }
  }
  ASSERT_EQ(failed.size(), 4u);  // a 2 s timeout reaches no goal
  const std::size_t n = failed.size();
  ASSERT_EQ(shape(a["status"]), std::vector<std::size_t>{n});
  const auto header = csv_rows((failed_dirs[0] / "timeseries.csv").string())[0];
  EXPECT_EQ(a["series_columns"]["values"].get<std::vector<std::string>>(), header);
  const std::size_t c = header.size(), k_rows = shape(a["series"])[1];
  ASSERT_EQ(shape(a["series"]), (std::vector<std::size_t>{n, k_rows, c}));
  EXPECT_EQ(a["series"]["dtype"], "<f8");
  EXPECT_EQ(a["repetition"]["dtype"], "<i8");

  const Heightfield mapped = load_world(smoke_hill()).mapped_heights();
  const GridGeometry& g = mapped.geometry();
  const std::size_t p = shape(a["patch"])[1];
  EXPECT_EQ(p, 81u);  // 8 m at 0.1 m, both ends
  for (std::size_t k = 0; k < n; ++k) {
    const nlohmann::json& s = failed[k];
    SCOPED_TRACE(s["episode_id"].get<std::string>());
    for (const char* key : {"episode_id", "status", "world", "task", "planner", "global", "detail"})
      EXPECT_EQ(a[key]["values"][k], s[key]) << key;
    EXPECT_EQ(a["global_source"]["values"][k], s["global_plan"]["source"]);
    EXPECT_EQ(a["repetition"]["values"][k], s["repetition"]);
    EXPECT_EQ(a["end_time_s"]["values"][k], s["metrics"]["episode_time_s"]);

    // The window: the file's rows of the last 10 s, exactly as the test parses them.
    const auto rows = csv_rows((failed_dirs[k] / "timeseries.csv").string());
    const double t_end = std::stod(rows.back()[0]);
    std::size_t expect_len = 0;
    for (std::size_t r = 1; r < rows.size(); ++r) expect_len += std::stod(rows[r][0]) >= t_end - 10.0 - 1e-6;
    const std::size_t len = a["series_length"]["values"][k].get<std::size_t>();
    EXPECT_EQ(len, expect_len);
    ASSERT_GT(len, 0u);
    const auto at = [&](std::size_t row, std::size_t col) { return a["series"]["values"][(k * k_rows + row) * c + col]; };
    const auto& last = rows.back();
    for (std::size_t col = 0; col < c; ++col) EXPECT_EQ(at(len - 1, col).get<double>(), std::stod(last[col])) << header[col];
    EXPECT_GE(at(0, 0).get<double>(), t_end - 10.0 - 1e-6);
    EXPECT_LE(at(len - 1, 0).get<double>(), s["metrics"]["episode_time_s"].get<double>() + 1e-6);
    for (std::size_t row = len; row < k_rows; ++row) EXPECT_TRUE(at(row, 0).is_null()) << "padding is NaN";

    // The patch: centred on the grid sample nearest to the last (x, y).
    const double x = std::stod(last[1]), y = std::stod(last[2]), res = g.resolution;
    EXPECT_EQ(a["patch_size"]["values"][k], 81);
    EXPECT_DOUBLE_EQ(a["patch_resolution"]["values"][k].get<double>(), res);
    const double cx = a["patch_origin"]["values"][2 * k].get<double>() + 40 * res;
    const double cy = a["patch_origin"]["values"][2 * k + 1].get<double>() + 40 * res;
    EXPECT_LE(std::abs(cx - x), res / 2 + 1e-9);
    EXPECT_LE(std::abs(cy - y), res / 2 + 1e-9);
    const int ci = g.nearest_i(x), cj = g.nearest_j(y);
    for (std::size_t r = 0; r < p; ++r)
      for (std::size_t col = 0; col < p; ++col) {
        const int i = ci - 40 + static_cast<int>(col), j = cj - 40 + static_cast<int>(r);
        const auto& v = a["patch"]["values"][(k * p + r) * p + col];
        if (i < 0 || j < 0 || i >= g.nx || j >= g.ny) EXPECT_TRUE(v.is_null()) << "off the map at " << i << "," << j;
        else EXPECT_EQ(v.get<double>(), mapped.at(i, j)) << i << "," << j;
      }
  }

  // A copy with summaries only for one episode: still exported, without a series.
  fs::remove(failed_dirs[1] / "timeseries.csv");
  const auto partial = run_cli("export-failures " + run + " --out " + d.file("g.npz"));
  ASSERT_EQ(partial.code, 0) << partial.err;
  EXPECT_EQ(count_lines(partial.err), 1) << partial.err;
  EXPECT_NE(partial.err.find("1 of 4"), std::string::npos) << partial.err;
  const nlohmann::json b = load_npz(d, d.file("g.npz"));
  EXPECT_EQ(b["series_length"]["values"][1], 0);
  EXPECT_EQ(b["patch_size"]["values"][1], 0);
  EXPECT_TRUE(b["patch_origin"]["values"][2].is_null());
  for (std::size_t i = 0; i < k_rows * c; ++i) ASSERT_TRUE(b["series"]["values"][k_rows * c + i].is_null());
  for (std::size_t i = 0; i < p * p; ++i) ASSERT_TRUE(b["patch"]["values"][p * p + i].is_null());
  EXPECT_EQ(b["series"]["values"][0], a["series"]["values"][0]);
}

// A run folder written by hand: a window that clips a longer series, a column set of its
// own, a NaN kept as data, a robot off the map's edge, a success left out and an episode
// that never drove.
struct HandRun {
  TempDir d;
  std::string dir = d.file("run");
  std::string hash = world_content_hash(load_world(smoke_hill()));

  void episode(const std::string& name, bool success, const std::string& status, const nlohmann::json& end_time,
               const std::string& series) {
    fs::create_directories(dir + "/episodes/" + name);
    const nlohmann::json s = {{"status", status},          {"success", success},
                              {"detail", "why " + name},   {"world", "smoke_hill"},
                              {"world_file", smoke_hill()}, {"world_hash", hash},
                              {"task", "flank"},           {"planner", "cap"},
                              {"global", "none"},          {"episode_id", name},
                              {"repetition", 3},           {"metrics", {{"episode_time_s", end_time}}}};
    d.write("run/episodes/" + name + "/summary.json", s.dump());
    if (!series.empty()) d.write("run/episodes/" + name + "/timeseries.csv", series);
  }
};

// 15 s at 10 Hz along y = 4 from x = x0, a NaN in `extra` at 12 s.
std::string series_from(double x0) {
  std::string s = "t,x,y,extra\n";
  char buf[128];
  for (int k = 0; k <= 150; ++k) {
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,4,%s\n", k * 0.1, x0 + 0.01 * k, k == 120 ? "nan" : "1");
    s += buf;
  }
  return s;
}

TEST(ExportFailures, WindowClipsPadsAndPatchesFollowTheGrid) {
  if (!have_numpy()) GTEST_SKIP() << "python3-numpy is not installed (python3-scipy brings it)";
  HandRun h;
  h.episode("a_hill", false, "stuck", 15.0, series_from(4.5));
  h.episode("b_edge", false, "out_of_map", 15.0, series_from(-4.5));  // ends at x = -3.0
  h.episode("c_reached", true, "reached", 9.0, series_from(1.0));
  h.episode("d_never", false, "invalid_start", nullptr, "");
  const FailureArchive f = failures_npz(h.dir);
  EXPECT_EQ(f.episodes, 4u);
  EXPECT_EQ(f.failures, 3u);
  EXPECT_EQ(f.without_series, 1u);
  h.d.write("f.npz", f.npz);
  const nlohmann::json a = load_npz(h.d, h.d.file("f.npz"));

  EXPECT_EQ(a["episode_id"]["values"], (nlohmann::json{"a_hill", "b_edge", "d_never"}));
  EXPECT_EQ(a["status"]["dtype"], "<U13");  // invalid_start
  EXPECT_EQ(a["series_columns"]["values"], (nlohmann::json{"t", "x", "y", "extra"}));
  EXPECT_EQ(a["repetition"]["values"], (nlohmann::json{3, 3, 3}));
  EXPECT_TRUE(a["end_time_s"]["values"][2].is_null());
  // t >= 15 - 10: rows 50 to 150.
  EXPECT_EQ(a["series_length"]["values"], (nlohmann::json{101, 101, 0}));
  EXPECT_EQ(shape(a["series"]), (std::vector<std::size_t>{3, 101, 4}));
  const auto& v = a["series"]["values"];
  EXPECT_EQ(v[0].get<double>(), 5.0);                     // t of the first row kept
  EXPECT_EQ(v[100 * 4 + 1].get<double>(), 4.5 + 0.01 * 150);  // x of the last
  EXPECT_TRUE(v[70 * 4 + 3].is_null());                   // the NaN at 12 s, kept
  EXPECT_EQ(v[69 * 4 + 3].get<double>(), 1.0);
  for (std::size_t i = 2 * 101 * 4; i < 3 * 101 * 4; ++i) ASSERT_TRUE(v[i].is_null());

  const Heightfield mapped = load_world(smoke_hill()).mapped_heights();
  const GridGeometry& g = mapped.geometry();
  EXPECT_EQ(a["patch_size"]["values"], (nlohmann::json{81, 81, 0}));
  const auto& patch = a["patch"]["values"];
  // a_hill ends at (6, 4): its centre is that grid sample, the square just on the map.
  const int ci = g.nearest_i(6.0), cj = g.nearest_j(4.0);
  ASSERT_EQ(cj, 40);
  EXPECT_EQ(patch[40 * 81 + 40].get<double>(), mapped.at(ci, cj));
  EXPECT_EQ(patch[0].get<double>(), mapped.at(ci - 40, cj - 40));
  EXPECT_EQ(patch[80 * 81 + 3].get<double>(), mapped.at(ci - 37, cj + 40));  // row = y, column = x
  for (std::size_t i = 0; i < 81 * 81; ++i) ASSERT_FALSE(patch[i].is_null()) << i;
  EXPECT_NEAR(a["patch_origin"]["values"][0].get<double>(), g.x_of(ci - 40), 1e-12);
  EXPECT_NEAR(a["patch_origin"]["values"][1].get<double>(), g.y_of(cj - 40), 1e-12);
  // b_edge ends 3 m left of the map: columns up to x < 0 are NaN, the rest the map's
  // first columns.
  const std::size_t b = 81 * 81;
  const int b_ci = static_cast<int>(std::lround((-3.0 - g.origin_x) / g.resolution));
  for (int c = 0; c < 81; ++c) {
    const int i = b_ci - 40 + c;
    if (i < 0) EXPECT_TRUE(patch[b + 40 * 81 + c].is_null()) << c;
    else EXPECT_EQ(patch[b + 40 * 81 + c].get<double>(), mapped.at(i, cj)) << c;
  }
  EXPECT_TRUE(a["patch_origin"]["values"][4].is_null());
  EXPECT_TRUE(a["patch_resolution"]["values"][2].is_null());
  for (std::size_t i = 2 * b; i < 3 * b; ++i) ASSERT_TRUE(patch[i].is_null());
  // The same folder makes the same bytes.
  EXPECT_TRUE(failures_npz(h.dir).npz == f.npz);
}

TEST(ExportFailures, ARunWithoutFailuresIsAnArchiveOfEmptyArrays) {
  if (!have_numpy()) GTEST_SKIP() << "python3-numpy is not installed (python3-scipy brings it)";
  HandRun h;
  h.episode("c_reached", true, "reached", 9.0, series_from(1.0));
  const auto ex = run_cli("export-failures " + h.dir + " --out " + h.d.file("f.npz"));
  ASSERT_EQ(ex.code, 0) << ex.err;
  EXPECT_NE(ex.out.find("no failed episode"), std::string::npos) << ex.out;
  const nlohmann::json a = load_npz(h.d, h.d.file("f.npz"));
  EXPECT_EQ(a.size(), 17u);
  EXPECT_EQ(shape(a["episode_id"]), std::vector<std::size_t>{0});
  EXPECT_EQ(a["episode_id"]["dtype"], "<U1");
  // The columns of the run's series, even without a failure.
  EXPECT_EQ(a["series_columns"]["values"], (nlohmann::json{"t", "x", "y", "extra"}));
  EXPECT_EQ(shape(a["series"]), (std::vector<std::size_t>{0, 0, 4}));
  EXPECT_EQ(shape(a["patch"]), (std::vector<std::size_t>{0, 0, 0}));
  EXPECT_EQ(shape(a["patch_origin"]), (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(a["series_length"]["dtype"], "<i8");
}

TEST(ExportFailures, SeriesOfDifferentColumnsOrAChangedWorldAreInputErrors) {
  HandRun h;
  h.episode("a", false, "stuck", 15.0, series_from(2.0));
  h.episode("b", false, "stuck", 15.0, "t,x,y\n0,1,2\n");
  try {
    (void)failures_npz(h.dir);
    FAIL() << "different headers were accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), h.dir + "/episodes/b/timeseries.csv");
  }
  HandRun w;
  w.hash = "0123456789abcdef";
  w.episode("a", false, "stuck", 15.0, series_from(2.0));
  try {
    (void)failures_npz(w.dir);
    FAIL() << "a world of another hash was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "world_hash");
  }
}

TEST(CliExportFailures, BadInputIsOneLineExitTwoAndNoFile) {
  TempDir d;
  fs::create_directories(d.file("empty/episodes"));
  for (const std::string& dir : {d.file("empty"), d.file("missing")}) {
    const auto r = run_cli("export-failures " + dir + " --out " + d.file("f.npz"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(d.file("f.npz")));
  }
  HandRun h;
  h.episode("a", false, "stuck", 15.0, series_from(2.0) + "15.1,abc\x01,4,1\n");
  const auto r = run_cli("export-failures " + h.dir + " --out " + h.d.file("f.npz"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(h.dir + "/episodes/a/timeseries.csv:153: x: 'abc\\x01' is not a number"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(h.d.file("f.npz")));
  EXPECT_EQ(run_cli("export-failures " + h.dir).code, 2);  // --out is required
}

TEST(ExportFailuresNpz, WriterMakesWhatNumpyReads) {
  EXPECT_EQ(npz::crc32("123456789"), 0xcbf43926u);  // the CRC-32 check value
  EXPECT_EQ(npz::crc32(""), 0u);
  const std::string one = npz::npy(npz::int64("x", {1, -2}));
  EXPECT_EQ(one.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_EQ((one.size() - 16) % 64, 0u);  // the data starts at a multiple of 64 bytes
  EXPECT_THROW((void)npz::npy(npz::float64("bad", {3}, {1.0})), std::logic_error);
  if (!have_numpy()) GTEST_SKIP() << "python3-numpy is not installed (python3-scipy brings it)";
  TempDir d;
  d.write("a.npz", npz::archive({npz::unicode("s", {"", "\xc3\xa9", "\xe2\x9c\x93\xf0\x9d\x84\x9e", "\xff"}),
                                 npz::int64("i", {-5, 1LL << 40}),
                                 npz::float64("f", {2, 3}, {0.1, -0.0, 1e300, -1.5, 2.0, 3.25})}));
  const nlohmann::json a = load_npz(d, d.file("a.npz"));
  EXPECT_EQ(a["s"]["dtype"], "<U2");
  EXPECT_EQ(a["s"]["values"], (nlohmann::json{"", "\xc3\xa9", "\xe2\x9c\x93\xf0\x9d\x84\x9e", "\xef\xbf\xbd"}));
  EXPECT_EQ(a["i"]["values"], (nlohmann::json{-5, 1LL << 40}));
  EXPECT_EQ(shape(a["f"]), (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(a["f"]["values"][0].get<double>(), 0.1);
  EXPECT_EQ(a["f"]["values"][2].get<double>(), 1e300);
  const auto zip = run_command(python() + " -c \"import zipfile, sys; z = zipfile.ZipFile(sys.argv[1]); "
                               "print(z.testzip(), [i.compress_type for i in z.infolist()])\" " + d.file("a.npz"));
  EXPECT_EQ(zip.out, "None [0, 0, 0]\n") << zip.err;
}

}  // namespace
}  // namespace capbench
