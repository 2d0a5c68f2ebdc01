#include "capbench/experiments/table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "capbench/experiments/experiment.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/rng.hpp"

namespace capbench {

namespace fs = std::filesystem;

namespace {

std::optional<double> opt_number(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::nullopt;
  return j[key].get<double>();
}

std::string fmt(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

template <class T>
void push_unique(std::vector<T>& v, const T& x) {
  if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
}

}  // namespace

std::vector<EpisodeSummary> load_episode_summaries(const std::string& dir) {
  const fs::path eps = fs::path(dir) / "episodes";
  if (!fs::is_directory(eps)) throw InputError("<cli>", "DIR", "'" + dir + "' has no episodes/ folder");
  std::vector<fs::path> files;
  for (const auto& d : fs::directory_iterator(eps)) {
    const std::string name = d.path().filename().string();
    if (name.rfind(".tmp-", 0) == 0) continue;
    if (fs::exists(d.path() / "summary.json")) files.push_back(d.path() / "summary.json");
  }
  std::sort(files.begin(), files.end());
  std::vector<EpisodeSummary> out;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    EpisodeSummary e;
    e.file = f.string();
    try {
      e.json = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& ex) {
      throw InputError(f.string(), "", std::string("not valid JSON: ") + ex.what());
    }
    out.push_back(std::move(e));
  }
  if (out.empty()) throw InputError("<cli>", "DIR", "'" + dir + "' holds no finished episode");
  return out;
}

std::vector<EpisodeRow> load_episode_rows(const std::string& dir) {
  std::vector<EpisodeRow> rows;
  for (const EpisodeSummary& e : load_episode_summaries(dir)) {
    const nlohmann::json& j = e.json;
    const fs::path f(e.file);
    EpisodeRow r;
    try {
      r.id = j.value("episode_id", f.parent_path().filename().string());
      r.world = j.at("world").get<std::string>();
      r.task = j.at("task").get<std::string>();
      r.global = j.at("global").get<std::string>();
      r.planner = j.at("planner").get<std::string>();
      r.local_planner = j.value("local_planner", r.planner);
      r.global_source = j.contains("global_plan") ? j["global_plan"].value("source", r.global) : r.global;
      r.status = j.at("status").get<std::string>();
      r.success = j.at("success").get<bool>();
      r.repetition = j.value("repetition", 0);
    } catch (const nlohmann::json::exception& ex) {
      throw InputError(f.string(), "", std::string("not an episode summary: ") + ex.what());
    }
    const auto& m = j.contains("metrics") ? j["metrics"] : nlohmann::json();
    r.upsilon = opt_number(m, "upsilon_rad");
    r.time_s = opt_number(m, "time_to_goal_s");
    r.path_m = opt_number(m, "path_length_m");
    if (j.contains("suite") && j["suite"].is_object()) {
      const auto& su = j["suite"];
      r.split = su.value("split", std::string());
      if (su.contains("difficulty") && su["difficulty"].is_object())
        r.difficulty = su["difficulty"].value("bin", std::string());
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

SampleStats sample_stats(const std::vector<double>& x, std::uint64_t seed, int resamples) {
  SampleStats s;
  s.n = static_cast<int>(x.size());
  if (x.empty()) return s;
  double sum = 0.0;
  for (double v : x) sum += v;
  s.mean = sum / s.n;
  if (s.n > 1) {
    double ss = 0.0;
    for (double v : x) ss += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(ss / (s.n - 1));
  }
  if (s.n == 1 || resamples < 1) {
    s.ci_lo = s.ci_hi = s.mean;
    return s;
  }
  Rng rng(seed);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& m : means) {
    double acc = 0.0;
    for (int k = 0; k < s.n; ++k) acc += x[static_cast<std::size_t>(rng.next_u64() % static_cast<std::uint64_t>(s.n))];
    m = acc / s.n;
  }
  std::sort(means.begin(), means.end());
  // Percentile interval with the nearest-rank rule.
  const auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::clamp(std::ceil(q * resamples) - 1.0, 0.0, resamples - 1.0));
    return means[k];
  };
  s.ci_lo = rank(0.025);
  s.ci_hi = rank(0.975);
  return s;
}

const Cell* ResultTable::cell(const std::string& world, const std::string& task, const std::string& global,
                              const std::string& planner) const {
  const auto it = cells.find({world, task, global, planner});
  return it == cells.end() ? nullptr : &it->second;
}

namespace {

// Every two planners of the table under one global source, paired on (world, task,
// repetition) within each scene and over all scenes (pooled); Holm over the planner
// pairs of each (scene, global), for each test.
std::vector<PairTest> paired_tests(const std::vector<EpisodeRow>& rows, const ResultTable& t) {
  // (world, task, global, planner) -> repetition -> row
  std::map<std::tuple<std::string, std::string, std::string, std::string>, std::map<int, const EpisodeRow*>> at;
  for (const EpisodeRow& r : rows) at[{r.world, r.task, r.global, r.planner}][r.repetition] = &r;
  std::vector<SceneGroup> scenes;
  for (const auto& sc : t.scenes) scenes.push_back({sc.first, sc.second, {sc}});
  for (const SceneGroup& g : t.groups) scenes.push_back(g);
  std::vector<PairTest> out;
  for (const auto& [world, task, members] : scenes) {
    for (const auto& g : t.globals) {
      const std::size_t first = out.size();
      for (std::size_t i = 0; i < t.planners.size(); ++i)
        for (std::size_t j = i + 1; j < t.planners.size(); ++j) {
          PairTest pt;
          pt.world = world;
          pt.task = task;
          pt.global = g;
          pt.a = t.planners[i];
          pt.b = t.planners[j];
          int n = 0, a_only = 0, b_only = 0;
          std::vector<double> du, dt;
          for (const auto& [w, k] : members) {
            const auto ia = at.find({w, k, g, pt.a}), ib = at.find({w, k, g, pt.b});
            if (ia == at.end() || ib == at.end()) continue;
            for (const auto& [rep, ra] : ia->second) {
              const auto rb = ib->second.find(rep);
              if (rb == ib->second.end()) continue;
              ++n;
              a_only += ra->success && !rb->second->success;
              b_only += !ra->success && rb->second->success;
              if (ra->success && rb->second->success) {
                ++pt.both_reached;
                if (ra->upsilon && rb->second->upsilon) du.push_back(*ra->upsilon - *rb->second->upsilon);
                if (ra->time_s && rb->second->time_s) dt.push_back(*ra->time_s - *rb->second->time_s);
              }
            }
          }
          if (n == 0) continue;
          pt.success = stats::mcnemar_exact(a_only, b_only, n);
          pt.pairs_needed = stats::mcnemar_pairs_needed(a_only, b_only, n);
          pt.upsilon = stats::wilcoxon_signed_rank(du);
          pt.time = stats::wilcoxon_signed_rank(dt);
          out.push_back(std::move(pt));
        }
      // Holm within this (scene, global) family, over the tests that were run (a
      // signed-rank test without any pair both reached is not one).
      const auto adjust = [&](auto p_of, auto holm_of, auto ran) {
        std::vector<double> p;
        std::vector<std::size_t> idx;
        for (std::size_t k = first; k < out.size(); ++k)
          if (ran(out[k])) {
            p.push_back(p_of(out[k]));
            idx.push_back(k);
          }
        const std::vector<double> h = stats::holm(p);
        for (std::size_t m = 0; m < idx.size(); ++m) holm_of(out[idx[m]]) = h[m];
      };
      adjust([](const PairTest& x) { return x.success.p; }, [](PairTest& x) -> double& { return x.success_p_holm; },
             [](const PairTest&) { return true; });
      adjust([](const PairTest& x) { return x.upsilon.p; }, [](PairTest& x) -> double& { return x.upsilon_p_holm; },
             [](const PairTest& x) { return x.upsilon.n > 0; });
      adjust([](const PairTest& x) { return x.time.p; }, [](PairTest& x) -> double& { return x.time_p_holm; },
             [](const PairTest& x) { return x.time.n > 0; });
    }
  }
  return out;
}

}  // namespace

ResultTable build_table(const std::vector<EpisodeRow>& rows, const std::string& dir) {
  ResultTable t;
  // Column and row order from the experiment, so that tables read like the paper's.
  if (!dir.empty() && fs::exists(fs::path(dir) / "run.json")) {
    std::ifstream in(fs::path(dir) / "run.json", std::ios::binary);
    try {
      const auto j = nlohmann::json::parse(in);
      t.experiment = j.value("experiment_name", std::string());
      const auto& e = j.at("experiment");
      for (const auto& w : e.at("worlds"))
        for (const auto& task : w.at("tasks"))
          push_unique(t.scenes, {w.at("name").get<std::string>(), task.at("name").get<std::string>()});
      for (const auto& g : e.at("global_sources")) push_unique(t.globals, g.at("name").get<std::string>());
      for (const auto& p : e.at("planners")) push_unique(t.planners, p.at("name").get<std::string>());
    } catch (const nlohmann::json::exception& ex) {
      throw InputError((fs::path(dir) / "run.json").string(), "", std::string("not a capbench run record: ") + ex.what());
    }
  }
  using Key = std::tuple<std::string, std::string, std::string, std::string>;
  struct Samples {
    std::vector<double> upsilon, time, path, upsilon_all;
  };
  std::map<Key, Samples> samples;
  std::set<std::pair<std::string, std::string>> extra_scenes;
  std::set<std::string> extra_globals, extra_planners;
  const auto add = [&](const EpisodeRow& r, const std::string& world, const std::string& task) {
    const Key key = std::make_tuple(world, task, r.global, r.planner);
    Cell& c = t.cells[key];
    c.world = world;
    c.task = task;
    c.global = r.global;
    c.global_source = r.global_source;
    c.planner = r.planner;
    c.local_planner = r.local_planner;
    ++c.episodes;
    ++c.statuses[r.status];
    Samples& sm = samples[key];
    if (r.upsilon) sm.upsilon_all.push_back(*r.upsilon);
    if (r.success) {
      ++c.successes;
      if (r.upsilon) sm.upsilon.push_back(*r.upsilon);
      if (r.time_s) sm.time.push_back(*r.time_s);
      if (r.path_m) sm.path.push_back(*r.path_m);
    }
  };
  for (const EpisodeRow& r : rows) {
    if (std::find(t.scenes.begin(), t.scenes.end(), std::make_pair(r.world, r.task)) == t.scenes.end())
      extra_scenes.insert({r.world, r.task});
    if (std::find(t.globals.begin(), t.globals.end(), r.global) == t.globals.end()) extra_globals.insert(r.global);
    if (std::find(t.planners.begin(), t.planners.end(), r.planner) == t.planners.end()) extra_planners.insert(r.planner);
    t.global_source[r.global] = r.global_source;
    t.local_planner[r.planner] = r.local_planner;
    add(r, r.world, r.task);
  }
  for (const auto& s : extra_scenes) t.scenes.push_back(s);
  for (const auto& g : extra_globals) t.globals.push_back(g);
  for (const auto& p : extra_planners) t.planners.push_back(p);
  // The pooled cells, over every (world, task) with episodes; for a suite run also per
  // split and per difficulty bin (each a label of the world or task, so a group is a
  // set of scenes, and its pairs pair within them).
  std::set<std::pair<std::string, std::string>> seen;
  for (const EpisodeRow& r : rows) seen.insert({r.world, r.task});
  t.pooled = seen.size() > 1;
  if (t.pooled) {
    std::map<std::pair<std::string, std::string>, std::set<std::pair<std::string, std::string>>> members;
    std::vector<std::pair<std::string, std::string>> order = {{kPooled, kPooled}};
    const auto join = [&](const std::pair<std::string, std::string>& key, const EpisodeRow& r) {
      if (!members.count(key) && key.first != kPooled) order.push_back(key);
      members[key].insert({r.world, r.task});
      add(r, key.first, key.second);
    };
    for (const EpisodeRow& r : rows) join({kPooled, kPooled}, r);
    for (const char* sp : {"train", "test"})
      for (const EpisodeRow& r : rows)
        if (r.split == sp) join({kBySplit, sp}, r);
    for (const std::string& bin : {std::string("easy"), std::string("medium"), std::string("hard")})
      for (const EpisodeRow& r : rows)
        if (r.difficulty == bin) join({kByDifficulty, bin}, r);
    for (const auto& key : order) {
      SceneGroup g{key.first, key.second, {}};
      // Members in the table's scene order, so that pairs are gathered the same way.
      for (const auto& sc : t.scenes)
        if (members[key].count(sc)) g.members.push_back(sc);
      t.groups.push_back(std::move(g));
    }
  }
  for (auto& [key, c] : t.cells) {
    const std::string label = std::get<0>(key) + "/" + std::get<1>(key) + "/" + std::get<2>(key) + "/" + std::get<3>(key);
    // Rows arrive sorted by id, so each cell's samples are in repetition order.
    const Samples& sm = samples[key];
    const auto boot = [&](const std::vector<double>& x, const char* what) {
      return sample_stats(x, Rng::mix(0x7461626c65ull, fnv1a64(label + "/" + what)));
    };
    c.upsilon = boot(sm.upsilon, "upsilon");
    c.time = boot(sm.time, "time");
    c.path = boot(sm.path, "path");
    c.upsilon_all = boot(sm.upsilon_all, "upsilon_all");
    c.success_ci = stats::wilson(c.successes, c.episodes);
  }
  t.pairs = paired_tests(rows, t);
  t.rows = rows;
  return t;
}

ResultTable load_table(const std::string& dir) { return build_table(load_episode_rows(dir), dir); }

TableFormat parse_table_format(const std::string& s) {
  if (s == "md" || s == "markdown") return TableFormat::kMarkdown;
  if (s == "latex" || s == "tex") return TableFormat::kLatex;
  if (s == "csv") return TableFormat::kCsv;
  if (s == "csv-pairs") return TableFormat::kCsvPairs;
  throw InputError("<cli>", "--format", "'" + s + "': expected md, latex, csv or csv-pairs");
}

std::string planner_label(const std::string& name, const std::string& factory_name) {
  // Table I's CAP rows (experiments/table1.yaml): the paper's form, ours, and ours
  // without the capsizing term.
  if (factory_name == "cap" && name == "cap_paper") return "CAP (paper)";
  if (factory_name == "cap" && name == "cap_no_capsize") return "CAP without capsizing";
  if (name != factory_name) return name;
  if (name == "cap") return "CAP (capbench)";
  if (name == "teb") return "Teb-Planner";
  if (name == "uneven") return "Uneven-Planner";
  if (name == "putn") return "PUTN";
  return name;
}

std::string global_label(const std::string& name, const std::string& source) {
  // Table I's columns of capbench's own sources (experiments/table1.yaml).
  if (source == "hybrid_astar" && name == "hybrid_astar_capbench") return "Hybrid A* (capbench)";
  if (source == "pf_rrt" && name == "pf_rrt_capbench") return "PF-RRT (capbench)";
  if (name != source) return name;
  if (name == "hybrid_astar") return "Hybrid A*";
  if (name == "pf_rrt") return "PF-RRT";
  if (name == "none") return "Target-Only";
  return name;
}

std::optional<std::optional<std::pair<double, double>>> paper_value(const std::string& lp, const std::string& gs) {
  using P = std::optional<std::pair<double, double>>;
  // Table I of the paper (hilliness, mean of 5 runs).
  static const std::map<std::pair<std::string, std::string>, P> table = {
      {{"cap", "hybrid_astar"}, std::make_pair(0.746, 17.36)},   {{"cap", "pf_rrt"}, std::make_pair(0.647, 18.69)},
      {{"cap", "none"}, std::make_pair(0.850, 19.54)},           {{"teb", "hybrid_astar"}, std::make_pair(0.990, 15.94)},
      {{"teb", "pf_rrt"}, std::make_pair(1.046, 16.91)},         {{"teb", "none"}, std::nullopt},
      {{"uneven", "hybrid_astar"}, std::make_pair(0.909, 17.92)}, {{"uneven", "pf_rrt"}, std::make_pair(1.062, 17.10)},
      {{"uneven", "none"}, std::nullopt},                        {{"putn", "hybrid_astar"}, std::make_pair(0.880, 19.53)},
      {{"putn", "pf_rrt"}, std::make_pair(1.005, 27.38)},        {{"putn", "none"}, std::nullopt},
  };
  const auto it = table.find({lp, gs});
  if (it == table.end()) return std::nullopt;
  return it->second;
}

namespace {

struct Writer {
  TableFormat f;
  std::ostringstream out;
  bool first = true;

  void begin_row() { first = true; if (f == TableFormat::kMarkdown) out << "|"; }
  void cellv(const std::string& s) {
    if (f == TableFormat::kMarkdown) out << " " << s << " |";
    else if (f == TableFormat::kLatex) out << (first ? "" : " & ") << s;
    else out << (first ? "" : ",") << csv_escape(s);
    first = false;
  }
  void end_row() {
    if (f == TableFormat::kLatex) out << " \\\\";
    out << "\n";
  }
  static std::string csv_escape(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  std::string bold(const std::string& s) const {
    if (f == TableFormat::kMarkdown) return "**" + s + "**";
    if (f == TableFormat::kLatex) return "\\textbf{" + s + "}";
    return s;
  }
};

std::string latex_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '_' || c == '&' || c == '%' || c == '#') o += '\\';
    o += c;
  }
  return o;
}

// Best (lowest) mean over the cells of one column group that have successes.
std::optional<double> best_of(const ResultTable& t, const std::string& w, const std::string& task, const std::string& g,
                              bool upsilon) {
  std::optional<double> best;
  for (const auto& p : t.planners) {
    const Cell* c = t.cell(w, task, g, p);
    if (!c || c->successes == 0) continue;
    const SampleStats& s = upsilon ? c->upsilon : c->time;
    if (s.n == 0) continue;
    if (!best || s.mean < *best) best = s.mean;
  }
  return best;
}

void table1_text(Writer& wr, const ResultTable& t, const std::string& w, const std::string& task, bool paper) {
  const bool md = wr.f == TableFormat::kMarkdown, tex = wr.f == TableFormat::kLatex;
  if (md) wr.out << "### Table I: " << w << " / " << task << " (Upsilon [rad], T [s]: means over successful repetitions"
                 << (paper ? "; paper's value in parentheses" : "") << ")\n\n";
  if (tex) {
    wr.out << "% Table I: " << w << " / " << task << "\n\\begin{tabular}{c|";
    for (std::size_t k = 0; k < t.globals.size(); ++k) wr.out << (k ? "||" : "") << "cc";
    wr.out << "}\n\\hline\n\\multirow{2}{*}{Method}";
    for (std::size_t k = 0; k < t.globals.size(); ++k)
      wr.out << " & \\multicolumn{2}{c" << (k + 1 < t.globals.size() ? "||" : "") << "}{\\textbf{"
             << latex_escape(global_label(t.globals[k], t.global_source.count(t.globals[k]) ? t.global_source.at(t.globals[k]) : t.globals[k]))
             << "}}";
    wr.out << " \\\\ \\cline{2-" << 1 + 2 * t.globals.size() << "}\n";
    for (std::size_t k = 0; k < t.globals.size(); ++k) wr.out << " & $\\Upsilon$ [rad] & $\\mathcal{T}$ [s]";
    wr.out << " \\\\ \\hline\n";
  } else {
    wr.begin_row();
    wr.cellv("Method");
    for (const auto& g : t.globals) {
      const std::string gl = global_label(g, t.global_source.count(g) ? t.global_source.at(g) : g);
      wr.cellv(gl + " Upsilon [rad]");
      wr.cellv(gl + " T [s]");
      if (paper && wr.f == TableFormat::kCsv) {
        wr.cellv(gl + " paper Upsilon [rad]");
        wr.cellv(gl + " paper T [s]");
      }
    }
    wr.end_row();
    if (md) {
      wr.out << "|---|";
      for (std::size_t k = 0; k < t.globals.size(); ++k) wr.out << "---|---|";
      wr.out << "\n";
    }
  }
  for (const auto& p : t.planners) {
    const std::string lp = t.local_planner.count(p) ? t.local_planner.at(p) : p;
    wr.begin_row();
    wr.cellv(tex ? "\\textbf{" + latex_escape(planner_label(p, lp)) + "}" : planner_label(p, lp));
    for (const auto& g : t.globals) {
      const std::string gs = t.global_source.count(g) ? t.global_source.at(g) : g;
      const Cell* c = t.cell(w, task, g, p);
      std::string u, tm;
      if (!c) {
        u = tm = "-";
      } else if (c->successes == 0) {
        u = tm = "Fail";
      } else {
        u = c->upsilon.n ? fmt(c->upsilon.mean, 3) : "-";
        tm = c->time.n ? fmt(c->time.mean, 2) : "-";
        const auto bu = best_of(t, w, task, g, true), bt = best_of(t, w, task, g, false);
        if (c->upsilon.n && bu && c->upsilon.mean == *bu) u = wr.bold(u);
        if (c->time.n && bt && c->time.mean == *bt) tm = wr.bold(tm);
      }
      std::string pu, pt;
      if (paper) {
        const auto pv = p == lp || p == "cap_paper" ? paper_value(lp, gs) : std::nullopt;
        if (pv && *pv) {
          pu = fmt((*pv)->first, 3);
          pt = fmt((*pv)->second, 2);
        } else if (pv) {
          pu = pt = "Fail";
        } else {
          pu = pt = "-";
        }
      }
      if (tex && u == "Fail" && (!paper || pu == "Fail")) {
        wr.cellv("\\multicolumn{2}{c}{Fail}");
        continue;
      }
      if (paper && wr.f != TableFormat::kCsv) {
        u += " (" + pu + ")";
        tm += " (" + pt + ")";
      }
      wr.cellv(u);
      wr.cellv(tm);
      if (paper && wr.f == TableFormat::kCsv) {
        wr.cellv(pu);
        wr.cellv(pt);
      }
    }
    wr.end_row();
  }
  if (tex) wr.out << "\\hline\n\\end{tabular}\n";
  wr.out << "\n";
}

std::string stats_text(const SampleStats& s, int digits) {
  if (s.n == 0) return "-";
  return fmt(s.mean, digits) + " +- " + fmt(s.std, digits) + " [" + fmt(s.ci_lo, digits) + ", " + fmt(s.ci_hi, digits) + "]";
}

std::string scene_title(const ResultTable& t, const std::string& w, const std::string& task) {
  for (const SceneGroup& g : t.groups)
    if (g.world == w && g.task == task) {
      const std::string n = std::to_string(g.members.size()) + " (world, task)";
      if (w == kBySplit) return task + " worlds, pooled over " + n;
      if (w == kByDifficulty) return task + " tasks, pooled over " + n;
      return "pooled over " + n;
    }
  return w + " / " + task;
}

void stats_table(Writer& wr, const ResultTable& t, const std::string& w, const std::string& task) {
  const bool md = wr.f == TableFormat::kMarkdown, tex = wr.f == TableFormat::kLatex;
  const std::string title = scene_title(t, w, task);
  if (md) wr.out << "### Statistics: " << title
                 << " (success [Wilson 95 % interval]; Upsilon, T and path over successful repetitions, Upsilon (all)"
                    " over every episode up to its end: mean +- std [95 % bootstrap interval of the mean])\n\n";
  if (tex) wr.out << "% Statistics: " << title << "\n\\begin{tabular}{llcllllll}\n\\hline\n";
  wr.begin_row();
  for (const char* h : {"Method", "Global", "Success", "Upsilon [rad]", "Upsilon (all) [rad]", "T [s]", "Path [m]",
                        "Statuses"})
    wr.cellv(h);
  wr.end_row();
  if (md) wr.out << "|---|---|---|---|---|---|---|---|\n";
  if (tex) wr.out << "\\hline\n";
  const std::string pct = tex ? "\\%" : "%";
  for (const auto& p : t.planners)
    for (const auto& g : t.globals) {
      const Cell* c = t.cell(w, task, g, p);
      if (!c) continue;
      const std::string lp = t.local_planner.count(p) ? t.local_planner.at(p) : p;
      std::string st;
      for (const auto& [k, n] : c->statuses) st += (st.empty() ? "" : " ") + k + ":" + std::to_string(n);
      wr.begin_row();
      wr.cellv(tex ? latex_escape(planner_label(p, lp)) : planner_label(p, lp));
      wr.cellv(global_label(g, c->global_source));
      wr.cellv(std::to_string(c->successes) + "/" + std::to_string(c->episodes) + " (" +
               fmt(100.0 * c->success_rate(), 0) + pct + ") [" + fmt(100.0 * c->success_ci.lo, 0) + ", " +
               fmt(100.0 * c->success_ci.hi, 0) + "]");
      std::string u = stats_text(c->upsilon, 3), ua = stats_text(c->upsilon_all, 3), tm = stats_text(c->time, 2),
                  pa = stats_text(c->path, 2);
      if (tex) {
        for (std::string* s : {&u, &ua, &tm, &pa}) {
          const auto pos = s->find("+-");
          if (pos != std::string::npos) s->replace(pos, 2, "$\\pm$");
        }
      }
      for (const std::string* s : {&u, &ua, &tm, &pa}) wr.cellv(*s);
      wr.cellv(tex ? latex_escape(st) : st);
      wr.end_row();
    }
  if (tex) wr.out << "\\hline\n\\end{tabular}\n";
  wr.out << "\n";
}

std::string p_text(double p) {
  if (p >= 0.001) return fmt(p, 3);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1e", p);
  return buf;
}

// A signed-rank test as "median [r] p (Holm p)", "-" without pairs.
std::string rank_text(const stats::SignedRank& s, double holm, int digits) {
  if (s.n == 0 && s.zeros == 0) return "-";
  return fmt(s.median_diff, digits) + " (r " + fmt(s.rank_biserial, 2) + ") p " + p_text(s.p) + " / " + p_text(holm);
}

void pairs_table(Writer& wr, const ResultTable& t, const std::string& w, const std::string& task) {
  const bool md = wr.f == TableFormat::kMarkdown, tex = wr.f == TableFormat::kLatex;
  std::vector<const PairTest*> mine;
  for (const PairTest& p : t.pairs)
    if (p.world == w && p.task == task) mine.push_back(&p);
  if (mine.empty()) return;
  const std::string title = scene_title(t, w, task);
  if (md) wr.out << "### Paired tests: " << title
                 << " (A vs B on the same repetitions. Success: A only / B only, the paired difference A - B, exact"
                    " McNemar p / Holm-adjusted p, and the pairs an 80 % powered test of that difference would need."
                    " Upsilon and T over the pairs both reached: median of A - B, rank-biserial r, Wilcoxon"
                    " signed-rank p / Holm-adjusted p. Holm runs over the planner pairs of each global source.)\n\n";
  if (tex) wr.out << "% Paired tests: " << title << "\n\\begin{tabular}{lllcccccll}\n\\hline\n";
  wr.begin_row();
  for (const char* h : {"A", "B", "Global", "Pairs", "A only / B only", "Success A - B", "p / Holm", "Pairs needed",
                        "Both reached", "Upsilon A - B [rad]", "T A - B [s]"})
    wr.cellv(h);
  wr.end_row();
  if (md) wr.out << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  if (tex) wr.out << "\\hline\n";
  const auto label = [&](const std::string& p) {
    const std::string s = planner_label(p, t.local_planner.count(p) ? t.local_planner.at(p) : p);
    return tex ? latex_escape(s) : s;
  };
  for (const PairTest* p : mine) {
    wr.begin_row();
    wr.cellv(label(p->a));
    wr.cellv(label(p->b));
    wr.cellv(global_label(p->global, t.global_source.count(p->global) ? t.global_source.at(p->global) : p->global));
    wr.cellv(std::to_string(p->success.pairs));
    wr.cellv(std::to_string(p->success.a_only) + " / " + std::to_string(p->success.b_only));
    wr.cellv(fmt(p->success.diff, 2));
    wr.cellv(p_text(p->success.p) + " / " + p_text(p->success_p_holm));
    wr.cellv(p->pairs_needed ? std::to_string(*p->pairs_needed) : "-");
    wr.cellv(std::to_string(p->both_reached));
    wr.cellv(rank_text(p->upsilon, p->upsilon_p_holm, 3));
    wr.cellv(rank_text(p->time, p->time_p_holm, 2));
    wr.end_row();
  }
  if (tex) wr.out << "\\hline\n\\end{tabular}\n";
  wr.out << "\n";
}

void csv_cells(Writer& wr, const ResultTable& t, bool paper) {
  wr.begin_row();
  for (const char* h : {"world", "task", "global", "global_source", "planner", "local_planner", "episodes", "successes",
                        "success_rate", "upsilon_mean_rad", "upsilon_std_rad", "upsilon_ci_lo_rad", "upsilon_ci_hi_rad",
                        "time_mean_s", "time_std_s", "time_ci_lo_s", "time_ci_hi_s", "success_ci_lo", "success_ci_hi",
                        "upsilon_all_mean_rad", "upsilon_all_std_rad", "path_mean_m", "path_std_m"})
    wr.cellv(h);
  if (paper) {
    wr.cellv("paper_upsilon_rad");
    wr.cellv("paper_time_s");
  }
  wr.end_row();
  std::vector<std::pair<std::string, std::string>> scenes = t.scenes;
  for (const SceneGroup& g : t.groups) scenes.emplace_back(g.world, g.task);
  for (const auto& [w, task] : scenes)
    for (const auto& p : t.planners)
      for (const auto& g : t.globals) {
        const Cell* c = t.cell(w, task, g, p);
        if (!c) continue;
        wr.begin_row();
        for (const std::string& s : {c->world, c->task, c->global, c->global_source, c->planner, c->local_planner})
          wr.cellv(s);
        wr.cellv(std::to_string(c->episodes));
        wr.cellv(std::to_string(c->successes));
        wr.cellv(fmt(c->success_rate(), 3));
        for (const SampleStats* s : {&c->upsilon, &c->time}) {
          const int d = s == &c->upsilon ? 4 : 3;
          if (s->n == 0) {
            for (int k = 0; k < 4; ++k) wr.cellv("");
          } else {
            wr.cellv(fmt(s->mean, d));
            wr.cellv(fmt(s->std, d));
            wr.cellv(fmt(s->ci_lo, d));
            wr.cellv(fmt(s->ci_hi, d));
          }
        }
        wr.cellv(fmt(c->success_ci.lo, 4));
        wr.cellv(fmt(c->success_ci.hi, 4));
        for (const SampleStats* s : {&c->upsilon_all, &c->path}) {
          wr.cellv(s->n ? fmt(s->mean, 4) : "");
          wr.cellv(s->n ? fmt(s->std, 4) : "");
        }
        if (paper) {
          const auto pv = p == c->local_planner || p == "cap_paper" ? paper_value(c->local_planner, c->global_source)
                                                                    : std::nullopt;
          if (pv && *pv) {
            wr.cellv(fmt((*pv)->first, 3));
            wr.cellv(fmt((*pv)->second, 2));
          } else {
            wr.cellv(pv ? "Fail" : "");
            wr.cellv(pv ? "Fail" : "");
          }
        }
        wr.end_row();
      }
}

}  // namespace

std::string format_table(const ResultTable& t, TableFormat f, bool paper) {
  Writer wr{f, {}, true};
  if (f == TableFormat::kCsv) {
    // One machine-readable table: a row per cell with every statistic.
    csv_cells(wr, t, paper);
    return wr.out.str();
  }
  if (f == TableFormat::kCsvPairs) return format_pairs_csv(t);
  if (t.scenes.size() <= kMaxSceneTables) {
    for (const auto& [w, task] : t.scenes) {
      table1_text(wr, t, w, task, paper);
      stats_table(wr, t, w, task);
      pairs_table(wr, t, w, task);
    }
  } else {
    wr.out << (f == TableFormat::kLatex ? "% " : "") << t.scenes.size()
           << " (world, task) scenes: the tables per scene are left out here (capbench table DIR --format csv has "
              "every cell); the pooled tables follow.\n\n";
  }
  for (const SceneGroup& g : t.groups) {
    stats_table(wr, t, g.world, g.task);
    pairs_table(wr, t, g.world, g.task);
  }
  return wr.out.str();
}

std::string format_pairs_csv(const ResultTable& t) {
  Writer wr{TableFormat::kCsv, {}, true};
  wr.begin_row();
  for (const char* h : {"world", "task", "global", "a", "b", "pairs", "a_only", "b_only", "success_diff", "success_p",
                        "success_p_holm", "pairs_needed", "both_reached", "upsilon_n", "upsilon_median_diff_rad",
                        "upsilon_rank_biserial", "upsilon_p", "upsilon_p_holm", "upsilon_exact", "time_n",
                        "time_median_diff_s", "time_rank_biserial", "time_p", "time_p_holm", "time_exact"})
    wr.cellv(h);
  wr.end_row();
  const auto g17 = [](double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return std::string(buf);
  };
  for (const PairTest& p : t.pairs) {
    wr.begin_row();
    for (const std::string* s : {&p.world, &p.task, &p.global, &p.a, &p.b}) wr.cellv(*s);
    wr.cellv(std::to_string(p.success.pairs));
    wr.cellv(std::to_string(p.success.a_only));
    wr.cellv(std::to_string(p.success.b_only));
    wr.cellv(g17(p.success.diff));
    wr.cellv(g17(p.success.p));
    wr.cellv(g17(p.success_p_holm));
    wr.cellv(p.pairs_needed ? std::to_string(*p.pairs_needed) : "");
    wr.cellv(std::to_string(p.both_reached));
    for (const auto& [r, h] : {std::make_pair(&p.upsilon, p.upsilon_p_holm), std::make_pair(&p.time, p.time_p_holm)}) {
      wr.cellv(std::to_string(r->n));
      const bool any = r->n > 0 || r->zeros > 0;
      wr.cellv(any ? g17(r->median_diff) : "");
      wr.cellv(r->n ? g17(r->rank_biserial) : "");
      wr.cellv(any ? g17(r->p) : "");
      wr.cellv(r->n ? g17(h) : "");
      wr.cellv(r->n ? (r->exact ? "1" : "0") : "");
    }
    wr.end_row();
  }
  return wr.out.str();
}

}  // namespace capbench
