#include "capbench/experiments/compare.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include "capbench/worlds/error.hpp"

namespace capbench {

namespace {

std::string num(double v, int d) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", d, v);
  return buf;
}

std::string key_text(const std::tuple<std::string, std::string, std::string, std::string>& k) {
  return std::get<0>(k) + "/" + std::get<1>(k) + "/" + std::get<2>(k) + "/" + std::get<3>(k);
}

// The cell's episodes of both runs paired by repetition.
void paired(const ResultTable& cur, const ResultTable& ref,
            const std::tuple<std::string, std::string, std::string, std::string>& key, CellComparison* c) {
  const auto in_cell = [&](const EpisodeRow& r) {
    return r.world == std::get<0>(key) && r.task == std::get<1>(key) && r.global == std::get<2>(key) &&
           r.planner == std::get<3>(key);
  };
  std::map<int, const EpisodeRow*> by_rep;
  for (const EpisodeRow& r : ref.rows)
    if (in_cell(r)) by_rep[r.repetition] = &r;
  int n = 0, cur_only = 0, ref_only = 0;
  std::vector<double> du, dt;
  for (const EpisodeRow& r : cur.rows) {
    if (!in_cell(r)) continue;
    const auto it = by_rep.find(r.repetition);
    if (it == by_rep.end()) continue;
    const EpisodeRow& b = *it->second;
    ++n;
    cur_only += r.success && !b.success;
    ref_only += !r.success && b.success;
    if (r.success && b.success) {
      if (r.upsilon && b.upsilon) du.push_back(*r.upsilon - *b.upsilon);
      if (r.time_s && b.time_s) dt.push_back(*r.time_s - *b.time_s);
    }
  }
  c->success = stats::mcnemar_exact(cur_only, ref_only, n);
  c->upsilon = stats::wilcoxon_signed_rank(du);
  c->time = stats::wilcoxon_signed_rank(dt);
}

}  // namespace

std::string CellComparison::paired_text() const {
  if (success.pairs == 0) return "";
  std::string s = "paired on " + std::to_string(success.pairs) + ": success current only " +
                  std::to_string(success.a_only) + ", reference only " + std::to_string(success.b_only) +
                  " (McNemar p " + num(success.p, 3) + ")";
  const auto rank = [&](const stats::SignedRank& r, const char* what, const char* unit, int d) {
    if (r.n == 0 && r.zeros == 0) return;
    s += "; " + std::string(what) + " median change " + num(r.median_diff, d) + " " + unit + " over " +
         std::to_string(r.n + r.zeros) + " (Wilcoxon p " + num(r.p, 3) + ")";
  };
  rank(upsilon, "Upsilon", "rad", 4);
  rank(time, "T", "s", 2);
  return s;
}

void CompareTolerance::validate() const {
  const auto check = [](double v, const char* name) {
    if (!(v >= 0.0) || !std::isfinite(v)) throw InputError("<cli>", name, "= " + num(v, 4) + ": must be >= 0");
  };
  check(relative, "--tolerance");
  check(upsilon_abs_rad, "--upsilon-abs");
  check(time_abs_s, "--time-abs");
  check(success_drop, "--success-drop");
  if (success_drop > 1.0) throw InputError("<cli>", "--success-drop", "= " + num(success_drop, 4) + ": must be <= 1");
}

std::vector<CellComparison> compare_tables(const ResultTable& cur, const ResultTable& ref, const CompareTolerance& tol) {
  std::vector<CellComparison> out;
  for (const auto& [key, rc] : ref.cells) {
    CellComparison c;
    c.cell = key_text(key);
    const auto it = cur.cells.find(key);
    if (it == cur.cells.end()) {
      c.verdict = "missing";
      c.reasons.push_back("cell not in the current run");
      out.push_back(c);
      continue;
    }
    const Cell& cc = it->second;
    if (cc.episodes < rc.episodes) {
      // A partial run (one shard, an interrupted sweep): its means are over other
      // repetitions than the reference's, so comparing them would mislead.
      c.verdict = "missing";
      c.reasons.push_back("only " + std::to_string(cc.episodes) + " of the reference's " + std::to_string(rc.episodes) +
                          " episodes in the current run");
      out.push_back(c);
      continue;
    }
    // Rates compared as counts over episodes, so that 4/5 vs 8/10 is no drop.
    if (cc.success_rate() + tol.success_drop + 1e-12 < rc.success_rate())
      c.reasons.push_back("success " + std::to_string(cc.successes) + "/" + std::to_string(cc.episodes) + " < reference " +
                          std::to_string(rc.successes) + "/" + std::to_string(rc.episodes));
    if (cc.upsilon.n && rc.upsilon.n) {
      const double limit = rc.upsilon.mean * (1.0 + tol.relative) + tol.upsilon_abs_rad;
      if (cc.upsilon.mean > limit + 1e-12)
        c.reasons.push_back("Upsilon " + num(cc.upsilon.mean, 4) + " rad > " + num(limit, 4) + " (reference " +
                            num(rc.upsilon.mean, 4) + ")");
    }
    if (cc.time.n && rc.time.n) {
      const double limit = rc.time.mean * (1.0 + tol.relative) + tol.time_abs_s;
      if (cc.time.mean > limit + 1e-12)
        c.reasons.push_back("T " + num(cc.time.mean, 3) + " s > " + num(limit, 3) + " (reference " +
                            num(rc.time.mean, 3) + ")");
    }
    c.verdict = c.reasons.empty() ? "ok" : "regressed";
    paired(cur, ref, key, &c);
    out.push_back(c);
  }
  for (const auto& [key, cc] : cur.cells) {
    if (ref.cells.count(key)) continue;
    CellComparison c;
    c.cell = key_text(key);
    c.verdict = "new";
    out.push_back(c);
  }
  return out;
}

bool any_regression(const std::vector<CellComparison>& c) {
  for (const auto& x : c)
    if (x.verdict == "regressed" || x.verdict == "missing") return true;
  return false;
}

}  // namespace capbench
