// Snapshots during `capbench episode --snapshot` and `capbench run` (an experiment's
// `snapshots:` key): real short CAP episodes on the forest world, rendered afterwards
// from their output folders.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../support/run_cli.hpp"
#include "capbench/worlds/png_io.hpp"

namespace {

namespace fs = std::filesystem;
using capbench::testing::count_lines;
using capbench::testing::read_file;
using capbench::testing::run_cli;
using capbench::testing::source_dir;
using capbench::testing::TempDir;

const std::string kForest = source_dir() + "/worlds/forest.yaml";
// 1.5 s of simulated time: a few replans, ends by timeout (so it has no event).
const std::string kEpisode = "episode " + kForest + " --planner cap --timeout 1.5 --seed 3 ";

nlohmann::json without_wall_clock(nlohmann::json j) {
  j.erase("timing");
  return j;
}

TEST(EpisodeSnapshots, RenderedAfterwardsFromTheFilesWithoutChangingThem) {
  TempDir tmp;
  const std::string plain = tmp.file("plain"), shot = tmp.file("shot");
  const auto a = run_cli(kEpisode + "--out " + plain);
  const auto b = run_cli(kEpisode + "--snapshot 0.5,event,99 --snapshot-size 160x90 --out " + shot);
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  // The episode is the same whether or not it is photographed.
  EXPECT_EQ(read_file(plain + "/timeseries.csv"), read_file(shot + "/timeseries.csv"));
  EXPECT_EQ(read_file(plain + "/trajectories.csv"), read_file(shot + "/trajectories.csv"));
  EXPECT_EQ(without_wall_clock(nlohmann::json::parse(read_file(plain + "/summary.json"))),
            without_wall_clock(nlohmann::json::parse(read_file(shot + "/summary.json"))));
  EXPECT_FALSE(fs::exists(plain + "/snapshots.json"));

  const auto j = nlohmann::json::parse(read_file(shot + "/snapshots.json"));
  EXPECT_EQ(j["requested"], nlohmann::json({"0.5", "event", "99"}));
  EXPECT_TRUE(j["error"].is_null()) << j.dump();
  ASSERT_EQ(j["snapshots"].size(), 3u);
  EXPECT_TRUE(j["snapshots"][0]["error"].is_null()) << j.dump();
  EXPECT_DOUBLE_EQ(j["snapshots"][0]["t"].get<double>(), 0.5);
  const capbench::PngImage img = capbench::read_png(shot + "/" + j["snapshots"][0]["file"].get<std::string>());
  EXPECT_EQ(img.width, 160);
  EXPECT_EQ(img.height, 90);
  // A timeout is no event, and 99 s lies beyond the episode: recorded, not fatal.
  EXPECT_NE(j["snapshots"][1]["error"].get<std::string>().find("timeout"), std::string::npos);
  EXPECT_NE(j["snapshots"][2]["error"].get<std::string>().find("outside"), std::string::npos);
  EXPECT_EQ(count_lines(b.err), 1) << b.err;  // "2 of 3 snapshots not rendered"
}

TEST(EpisodeSnapshots, WithoutEglTheEpisodeFinishesAndRecordsWhy) {
  TempDir tmp;
  const std::string out = tmp.file("ep");
  ::setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json", 1);
  const auto r = run_cli(kEpisode + "--snapshot 0.5 --out " + out);
  ::unsetenv("__EGL_VENDOR_LIBRARY_FILENAMES");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no usable EGL display"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(read_file(out + "/snapshots.json"));
  EXPECT_NE(j["error"].get<std::string>().find("no usable EGL display"), std::string::npos);
  EXPECT_TRUE(j["snapshots"][0]["file"].is_null());
  EXPECT_FALSE(j["snapshots"][0]["error"].is_null());
  EXPECT_FALSE(fs::exists(out + "/snapshots"));
}

TEST(EpisodeSnapshots, BadSnapshotOptionsExitTwoBeforeTheEpisode) {
  TempDir tmp;
  const std::string out = tmp.file("ep");
  for (const std::string args : {"--snapshot soon", "--snapshot 1 --snapshot-camera sideways",
                                 "--snapshot 1 --snapshot-size 1x1", "--snapshot=-2"}) {
    const auto r = run_cli(kEpisode + args + " --out " + out);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("--snapshot"), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

std::string experiment(const std::string& snapshots) {
  return "name: snap\nseed: 3\nrepetitions: 1\nsettings: {episode.timeout_s: 1}\nworlds:\n  - {file: " + kForest +
         ", tasks: [default]}\nglobal_sources:\n  - {source: none}\nplanners:\n  - {planner: cap}\n" + snapshots;
}

TEST(RunSnapshots, ExperimentKeyPhotographsEveryEpisode) {
  TempDir tmp;
  const std::string yaml = tmp.write("snap.yaml", experiment("snapshots: {at: [0.5, event], camera: top, size: 96x64, pies: 3}\n"));
  const std::string out = tmp.file("run");
  const auto r = run_cli("run " + yaml + " --out " + out + " --jobs 1 --quiet --no-table");
  ASSERT_EQ(r.code, 0) << r.err;
  int episodes = 0;
  for (const auto& d : fs::directory_iterator(out + "/episodes")) {
    ++episodes;
    const auto j = nlohmann::json::parse(read_file((d.path() / "snapshots.json").string()));
    EXPECT_EQ(j["camera"], "top");
    ASSERT_EQ(j["snapshots"].size(), 2u);
    ASSERT_TRUE(j["snapshots"][0]["error"].is_null()) << j.dump();
    // The timeout has no event; the message names the file inside this folder, not
    // the temporary folder the runner rendered in.
    const std::string why = j["snapshots"][1]["error"].get<std::string>();
    EXPECT_EQ(why.rfind("summary.json: status", 0), 0u) << why;
    EXPECT_EQ(why.find(".tmp-"), std::string::npos) << why;
    const capbench::PngImage img =
        capbench::read_png((d.path() / j["snapshots"][0]["file"].get<std::string>()).string());
    EXPECT_EQ(img.width, 96);
    EXPECT_EQ(img.height, 64);
  }
  EXPECT_EQ(episodes, 1);
  // Snapshots do not change results, so they stay out of the experiment hash.
  const std::string plain = tmp.write("plain.yaml", experiment(""));
  const auto h1 = run_cli("run " + yaml + " --out " + tmp.file("x") + " --dry-run");
  const auto h2 = run_cli("run " + plain + " --out " + tmp.file("x") + " --dry-run");
  ASSERT_EQ(h1.code, 0) << h1.err;
  const auto hash = [](const std::string& err) { return err.substr(err.find("experiment hash")); };
  EXPECT_EQ(hash(h1.err), hash(h2.err));
}

TEST(RunSnapshots, BadOrUnknownSnapshotKeysAreErrors) {
  TempDir tmp;
  struct Case {
    std::string yaml, field;
  };
  for (const Case& c : {Case{"snapshots: {at: [1], colour: red}\n", "snapshots.colour"},
                        Case{"snapshots: {at: [soon]}\n", "snapshots.at"},
                        Case{"snapshots: {camera: top}\n", "snapshots.at"},
                        Case{"snapshots: {at: [1], size: big}\n", "snapshots.size"},
                        Case{"snapshots: {at: [1], camera: side}\n", "snapshots.camera"}}) {
    const std::string yaml = tmp.write("bad.yaml", experiment(c.yaml));
    const auto r = run_cli("run " + yaml + " --out " + tmp.file("never") + " --quiet");
    EXPECT_EQ(r.code, 2) << c.yaml << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << c.yaml << r.err;
    EXPECT_NE(r.err.find(c.field), std::string::npos) << c.yaml << r.err;
    EXPECT_FALSE(fs::exists(tmp.file("never"))) << c.yaml;
  }
}

}  // namespace
