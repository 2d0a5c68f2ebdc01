// The bad-input corpus (tests/data/bad/MANIFEST.tsv): every case runs the real capbench
// binary and must end with its expected exit code (2: bad input), exactly one line on
// stderr that names the offending file or field and states the rule, nothing on
// stdout, and no file left in the output folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../support/run_cli.hpp"

using namespace capbench::testing;
namespace fs = std::filesystem;

namespace {

struct Case {
  int line = 0;
  std::string id;
  int code = 0;
  std::string fragment, name, args;
};

std::string bad_dir() { return source_dir() + "/tests/data/bad"; }

std::vector<Case> read_manifest() {
  std::vector<Case> out;
  std::ifstream f(bad_dir() + "/MANIFEST.tsv");
  std::string l;
  int n = 0;
  while (std::getline(f, l)) {
    ++n;
    if (l.empty() || l[0] == '#') continue;
    std::vector<std::string> col;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, '\t')) col.push_back(c);
    EXPECT_EQ(col.size(), 5u) << "MANIFEST.tsv:" << n << ": expected 5 tab-separated columns";
    if (col.size() != 5) continue;
    out.push_back({n, col[0], std::stoi(col[1]), col[2], col[3], col[4]});
  }
  return out;
}

std::string substitute(std::string s, const std::string& out) {
  const std::pair<std::string, std::string> subs[] = {{"{bad}", bad_dir()},
                                                      {"{data}", source_dir() + "/tests/data"},
                                                      {"{src}", source_dir()},
                                                      {"{out}", out}};
  for (const auto& [k, v] : subs)
    for (std::size_t p = s.find(k); p != std::string::npos; p = s.find(k, p + v.size())) s.replace(p, k.size(), v);
  return s;
}

std::vector<std::string> entries_under(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(e.path().string());
  return out;
}

}  // namespace

TEST(BadCorpus, EveryCaseFailsCleanly) {
  const std::vector<Case> cases = read_manifest();
  ASSERT_GE(cases.size(), 40u);
  std::set<std::string> ids;
  for (const Case& c : cases) {
    SCOPED_TRACE("MANIFEST.tsv:" + std::to_string(c.line) + " " + c.id);
    EXPECT_TRUE(ids.insert(c.id).second) << "duplicate id";
    TempDir out;
    const std::string args = substitute(c.args, out.path());
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.code, c.code) << args << "\n" << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << r.err;
    if (!c.fragment.empty()) {
      EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    }
    EXPECT_NE(r.err.find(substitute(c.name, out.path())), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    const auto left = entries_under(out.path());
    EXPECT_TRUE(left.empty()) << "left behind: " << left.front();
  }
}

// Every file of the corpus is used by a case, and the corpus spans every format.
TEST(BadCorpus, CoversEveryFileAndFormat) {
  const std::vector<Case> cases = read_manifest();
  std::string all;
  for (const Case& c : cases) all += c.args + "\n";
  std::set<std::string> exts;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(bad_dir())) {
    const std::string name = e.path().filename().string();
    if (name == "MANIFEST.tsv" || name == "README.md") continue;
    ++files;
    exts.insert(e.path().extension().string());
    // Robot files are named by the worlds that refer to them.
    const std::string used_by = name.rfind("r_", 0) == 0 ? "w_robot_" + name.substr(2) : name;
    EXPECT_NE(all.find("/" + used_by), std::string::npos) << name << " is in no case of MANIFEST.tsv";
  }
  EXPECT_GE(files, 40u);
  for (const char* ext : {".yaml", ".png", ".pcd", ".asc", ".world", ".dae", ".obj", ".stl"})
    EXPECT_TRUE(exts.count(ext)) << "no bad " << ext << " file";
  std::size_t cli = 0;
  for (const Case& c : cases) cli += c.id.rfind("cli_", 0) == 0;
  EXPECT_GE(cli, 10u) << "too few command-line cases";
}
