// capbench run | merge | table | compare | figures: experiment sweeps, the paper's
// Table I from their outputs, the regression gate, and the figures.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "capbench/experiments/cli.hpp"
#include "capbench/experiments/compare.hpp"
#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/process.hpp"
#include "capbench/experiments/runner.hpp"
#include "capbench/experiments/table.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"

namespace capbench {

namespace fs = std::filesystem;

namespace {

struct RunArgs {
  std::string experiment, out, shard = "0/1";
  int jobs = 0;
  bool resume = false, quiet = false, no_table = false, dry_run = false;
};

void run_command(const RunArgs& a) {
  const Experiment e = load_experiment(a.experiment);
  RunOptions opt;
  opt.out_dir = a.out;
  if (a.jobs < 0) throw InputError("<cli>", "--jobs", "= " + std::to_string(a.jobs) + ": must be >= 0 (0 = one per core)");
  opt.jobs = a.jobs;
  opt.resume = a.resume;
  opt.shard = parse_shard(a.shard);
  if (a.dry_run) {
    const auto mine = select_shard(expand_experiment(e), opt.shard);
    for (const auto& s : mine) std::cout << s.id << "\n";
    std::cerr << "capbench run: " << e.file << " is valid: " << mine.size() << " episodes in shard " << a.shard
              << " (experiment hash " << e.hash() << ")\n";
    return;
  }
  opt.command_line = "capbench run " + a.experiment + " --out " + a.out + " --jobs " + std::to_string(a.jobs) +
                     (a.resume ? " --resume" : "") + " --shard " + a.shard;
  opt.progress = a.quiet ? nullptr : &std::cerr;
  opt.progress_tty = ::isatty(STDERR_FILENO) != 0;
  RunReport rep;
  try {
    rep = run_experiment(e, opt);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& ex) {
    throw RunError(ex.what());
  }
  std::cerr << "capbench run: " << rep.ran << " episodes run (" << rep.reached << " reached the goal, " << rep.failed
            << " did not), " << rep.skipped << " skipped as finished, " << rep.wall_time_s << " s\n";
  if (!a.no_table) std::cout << format_table(load_table(a.out), TableFormat::kMarkdown, false);
}

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
};

void merge_command(const MergeArgs& a) {
  std::string cmd = "capbench merge";
  for (const auto& d : a.dirs) cmd += " " + d;
  cmd += " --out " + a.out;
  MergeReport rep;
  try {
    rep = merge_runs(a.dirs, a.out, cmd);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& ex) {
    throw RunError(ex.what());
  }
  const std::size_t have = finished_episodes(a.out).size();
  std::cerr << "capbench merge: " << rep.copied << " episodes copied, " << rep.already_present
            << " already present; " << have << " of " << rep.expected << " episodes of the experiment in " << a.out
            << "\n";
}

struct TableArgs {
  std::string dir, format = "md", out;
  bool paper = false;
};

void table_command(const TableArgs& a) {
  if (!a.out.empty()) require_output_file(a.out, "--out");
  const TableFormat f = parse_table_format(a.format);
  const std::string text = format_table(load_table(a.dir), f, a.paper);
  if (a.out.empty()) std::cout << text;
  else write_file_atomic(a.out, text);
}

struct CompareArgs {
  std::string dir, baseline;
  CompareTolerance tol;
};

void compare_command(const CompareArgs& a) {
  a.tol.validate();
  const ResultTable cur = load_table(a.dir);
  const ResultTable ref = load_table(a.baseline);
  const auto cmp = compare_tables(cur, ref, a.tol);
  int bad = 0;
  for (const auto& c : cmp) {
    std::cout << c.verdict << "  " << c.cell;
    for (std::size_t k = 0; k < c.reasons.size(); ++k) std::cout << (k ? "; " : ": ") << c.reasons[k];
    const std::string p = c.paired_text();
    if (!p.empty()) std::cout << " [" << p << "]";
    std::cout << "\n";
    bad += c.verdict == "regressed" || c.verdict == "missing";
  }
  std::cout.flush();
  if (bad) throw RunError(std::to_string(bad) + " of " + std::to_string(cmp.size()) + " cells regressed against " + a.baseline);
}

struct FigureArgs {
  std::string dir, out, cell, python = "/usr/bin/python3", script;
};

// The plotting script ships in the source tree: look beside the executable's
// checkout, then in CAPBENCH_SOURCE_DIR, then below the current folder.
std::string find_figure_script() {
  const std::string rel = "experiments/figures/plot_results.py";
  std::vector<fs::path> bases;
  if (const char* s = std::getenv("CAPBENCH_SOURCE_DIR")) bases.emplace_back(s);
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path()) bases.push_back(p);
  bases.push_back(fs::current_path());
  for (const auto& b : bases)
    if (fs::exists(b / rel)) return (b / rel).string();
  throw InputError("<cli>", "--script", "cannot find " + rel + ": give --script");
}

void figures_command(const FigureArgs& a) {
  if (!fs::exists(fs::path(a.dir) / "run.json")) throw InputError("<cli>", "DIR", "'" + a.dir + "' has no run.json");
  const std::string script = a.script.empty() ? find_figure_script() : a.script;
  if (!fs::exists(a.python)) throw InputError("<cli>", "--python", "'" + a.python + "' does not exist");
  const std::string out = a.out.empty() ? (fs::path(a.dir) / "figures").string() : a.out;
  require_writable_folder(out, "--out");
  std::vector<std::string> argv = {a.python, script, a.dir, "--out", out};
  if (!a.cell.empty()) argv.insert(argv.end(), {"--cell", a.cell});
  const auto r = run_process(argv);
  if (!r) throw RunError("cannot start " + a.python);
  std::cout << r->out << std::flush;
  if (r->exit_code != 0) {
    // The script's last line says why (a Python traceback ends with the exception).
    std::string last = r->err;
    while (!last.empty() && (last.back() == '\n' || last.back() == '\r')) last.pop_back();
    last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
    throw RunError("the figure script failed (" + script + ", status " + std::to_string(r->exit_code) + "): " +
                   excerpt(last));
  }
}

}  // namespace

void add_run_commands(CLI::App& app) {
  {
    auto a = std::make_shared<RunArgs>();
    CLI::App* c = app.add_subcommand("run", "Run an experiment file: every episode, in parallel, resumable, shardable");
    c->add_option("EXPERIMENT", a->experiment, "Experiment YAML file")->required();
    c->add_option("--out", a->out, "Output folder (episodes/, run.json, maps/)")->required();
    c->add_option("--jobs", a->jobs, "Parallel episodes (0 = one per core)")->capture_default_str();
    c->add_flag("--resume", a->resume, "Skip episodes that finished in an earlier run into the same folder");
    c->add_option("--shard", a->shard, "Run the slice i/N of the episodes (episode index mod N == i)")
        ->capture_default_str();
    c->add_flag("--quiet", a->quiet, "No progress lines on stderr");
    c->add_flag("--dry-run", a->dry_run, "Validate the file and list the episode ids; run nothing");
    c->add_flag("--no-table", a->no_table, "Do not print the table on stdout at the end");
    c->callback([a] { run_command(*a); });
  }
  {
    auto a = std::make_shared<MergeArgs>();
    CLI::App* c = app.add_subcommand("merge", "Combine the output folders of shards of one experiment");
    c->add_option("DIR", a->dirs, "Run folders (shards)")->required();
    c->add_option("--out", a->out, "Merged output folder")->required();
    c->callback([a] { merge_command(*a); });
  }
  {
    auto a = std::make_shared<TableArgs>();
    CLI::App* c = app.add_subcommand("table", "Print Table I (and the statistics table) of a run folder");
    c->add_option("DIR", a->dir, "Run folder")->required();
    c->add_option("--format", a->format, "md | latex | csv (one row per cell) | csv-pairs (the paired tests)")->capture_default_str();
    c->add_flag("--paper", a->paper, "Print the paper's Table I numbers beside ours");
    c->add_option("--out", a->out, "Write to this file instead of stdout");
    c->callback([a] { table_command(*a); });
  }
  {
    auto a = std::make_shared<CompareArgs>();
    CLI::App* c = app.add_subcommand("compare", "Regression gate: exit 1 when a cell got worse than the reference run");
    c->add_option("DIR", a->dir, "Run folder")->required();
    c->add_option("--baseline", a->baseline, "Reference run folder")->required();
    c->add_option("--tolerance", a->tol.relative, "Relative growth allowed for Upsilon and T")->capture_default_str();
    c->add_option("--upsilon-abs", a->tol.upsilon_abs_rad, "Absolute growth of Upsilon allowed on top [rad]")
        ->capture_default_str();
    c->add_option("--time-abs", a->tol.time_abs_s, "Absolute growth of T allowed on top [s]")->capture_default_str();
    c->add_option("--success-drop", a->tol.success_drop, "Drop of the success rate allowed (0..1)")
        ->capture_default_str();
    c->callback([a] { compare_command(*a); });
  }
  {
    auto a = std::make_shared<FigureArgs>();
    CLI::App* c = app.add_subcommand("figures", "Roll/pitch curves and trajectory overlays (PNG) of a run folder");
    c->add_option("DIR", a->dir, "Run folder")->required();
    c->add_option("--out", a->out, "Folder for the PNG files (default DIR/figures)");
    c->add_option("--cell", a->cell, "world/task/global of the roll-pitch figure (default: the first)");
    c->add_option("--python", a->python, "Python interpreter with matplotlib")->capture_default_str();
    c->add_option("--script", a->script, "The plotting script (default: found in the source tree)");
    c->callback([a] { figures_command(*a); });
  }
}

}  // namespace capbench
