#include "capbench/experiments/compare.hpp"

#include <cmath>
#include <cstdio>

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

}  // namespace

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
