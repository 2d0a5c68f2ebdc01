// capbench suite generate SUITE --out DIR: the worlds, tasks and experiments of a
// benchmark suite (suite.hpp).
#include <iostream>
#include <memory>

#include "capbench/experiments/cli.hpp"
#include "capbench/experiments/suite.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {

namespace {

struct SuiteArgs {
  std::string file, out;
  bool quiet = false;
};

bool g_quiet = false;
void print_progress(const std::string& line) {
  if (!g_quiet) std::cerr << line << "\n";
}

void generate_command(const SuiteArgs& a) {
  require_writable_folder(a.out, "--out");
  g_quiet = a.quiet;
  SuiteResult r;
  try {
    r = generate_suite(a.file, a.out, &print_progress);
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const InputError*>(&e)) throw;
    throw RunError(e.what());
  }
  std::size_t tasks = 0, test = 0;
  for (const auto& w : r.worlds) {
    tasks += w.tasks.size();
    test += w.split == "test";
  }
  std::cout << "suite " << r.name << ": " << r.worlds.size() << " worlds (" << test << " test, "
            << r.worlds.size() - test << " train), " << tasks << " tasks in " << a.out
            << " (experiment.yaml, train.yaml, suite.json, difficulty.md)\n";
}

}  // namespace

void add_suite_commands(CLI::App& app) {
  auto* suite = app.add_subcommand("suite", "benchmark suites of generated worlds (suites/*.yaml)");
  suite->require_subcommand(1);
  auto a = std::make_shared<SuiteArgs>();
  auto* gen = suite->add_subcommand("generate", "write a suite's worlds, tasks and experiments into a folder");
  gen->add_option("SUITE", a->file, "suite file (suites/rough.yaml)")->required();
  gen->add_option("--out", a->out, "output folder (must not exist or be empty)")->required();
  gen->add_flag("--quiet", a->quiet, "no line per world on stderr");
  gen->callback([a] { generate_command(*a); });
}

}  // namespace capbench
