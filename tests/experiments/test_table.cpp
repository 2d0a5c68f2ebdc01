// Table I and the regression gate on synthetic episode rows with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "capbench/experiments/compare.hpp"
#include "capbench/experiments/table.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {
namespace {

EpisodeRow row(const std::string& global, const std::string& planner, int rep, bool success, double upsilon, double t) {
  EpisodeRow r;
  r.world = "hilliness";
  r.task = "default";
  r.global = r.global_source = global;
  r.planner = r.local_planner = planner;
  r.repetition = rep;
  r.id = r.world + "__" + r.task + "__" + global + "__" + planner + "__r0" + std::to_string(rep);
  r.success = success;
  r.status = success ? "reached" : "tipped_over";
  r.upsilon = upsilon;
  if (success) r.time_s = t;
  return r;
}

// Three planners x two sources; "teb" never succeeds with the target only.
std::vector<EpisodeRow> synthetic() {
  std::vector<EpisodeRow> rows;
  for (int k = 0; k < 5; ++k) {
    rows.push_back(row("hybrid_astar", "cap", k, true, 0.70 + 0.01 * k, 17.0 + 0.1 * k));
    rows.push_back(row("hybrid_astar", "teb", k, true, 0.95 + 0.01 * k, 15.5 + 0.1 * k));
    rows.push_back(row("hybrid_astar", "putn", k, k != 2, 0.90, 19.0));
    rows.push_back(row("none", "cap", k, k < 4, 0.85, 19.5));
    rows.push_back(row("none", "teb", k, false, 1.4, 0.0));
    rows.push_back(row("none", "putn", k, false, 1.3, 0.0));
  }
  return rows;
}

TEST(Table, PairedTestsOnTheSameRepetitions) {
  const ResultTable t = build_table(synthetic());
  EXPECT_FALSE(t.pooled);  // one scene
  // 3 planners -> 3 pairs per global source, 2 sources; without run.json the planners
  // are in name order (cap, putn, teb), and so is each pair.
  ASSERT_EQ(t.pairs.size(), 6u);
  const auto find = [&](const std::string& g, const std::string& a, const std::string& b) -> const PairTest& {
    for (const PairTest& p : t.pairs)
      if (p.global == g && ((p.a == a && p.b == b) || (p.a == b && p.b == a))) return p;
    throw std::runtime_error("no pair " + g + "/" + a + "/" + b);
  };
  // Target only, cap vs teb: cap reached 4 of 5, teb none: b = 4, c = 0, p = 2/16.
  const PairTest& ct = find("none", "cap", "teb");
  EXPECT_EQ(ct.success.pairs, 5);
  EXPECT_EQ(ct.success.a_only, 4);
  EXPECT_EQ(ct.success.b_only, 0);
  EXPECT_NEAR(ct.success.p, 0.125, 1e-15);
  EXPECT_NEAR(ct.success.diff, 0.8, 1e-15);
  EXPECT_EQ(ct.both_reached, 0);
  EXPECT_EQ(ct.upsilon.n, 0);
  // teb vs putn never differ: p = 1; the family (cap-teb 0.125, cap-putn 0.125, teb-putn 1)
  // under Holm: 3 x 0.125, max(0.375, 2 x 0.125), 1.
  EXPECT_EQ(find("none", "teb", "putn").success.p, 1.0);
  EXPECT_NEAR(ct.success_p_holm, 0.375, 1e-15);
  EXPECT_NEAR(find("none", "cap", "putn").success_p_holm, 0.375, 1e-15);
  EXPECT_EQ(find("none", "teb", "putn").success_p_holm, 1.0);
  // Hybrid A*, cap vs teb: both reached all 5; every Upsilon difference is about -0.25
  // (all negative: W+ = 0, r = -1); the test sees the paired differences in repetition
  // order, A - B, as computed here.
  const PairTest& h = find("hybrid_astar", "cap", "teb");
  EXPECT_EQ(h.both_reached, 5);
  EXPECT_EQ(h.upsilon.n, 5);
  EXPECT_EQ(h.upsilon.w_plus, 0.0);
  EXPECT_EQ(h.upsilon.rank_biserial, -1.0);
  EXPECT_NEAR(h.upsilon.median_diff, -0.25, 1e-12);
  std::vector<double> du;
  for (int k = 0; k < 5; ++k) du.push_back((0.70 + 0.01 * k) - (0.95 + 0.01 * k));
  EXPECT_EQ(h.upsilon.p, stats::wilcoxon_signed_rank(du).p);
  EXPECT_NEAR(h.time.median_diff, 1.5, 1e-12);
  // cap vs putn under Hybrid A*: putn failed repetition 2: b = 1, c = 0; 4 both reached.
  const PairTest& cp = find("hybrid_astar", "cap", "putn");
  EXPECT_EQ(cp.success.a_only, 1);
  EXPECT_EQ(cp.both_reached, 4);
  EXPECT_EQ(cp.upsilon.n, 4);
  const std::string csv = format_pairs_csv(t);
  EXPECT_NE(csv.find("hilliness,default,none,cap,teb,5,4,0,0.8,0.125,0.375,"), std::string::npos) << csv;
}

TEST(Table, PooledCellsAndPairsOverScenes) {
  std::vector<EpisodeRow> rows = synthetic();
  // A second task with the same design, where teb reaches the goal with the target only.
  for (EpisodeRow r : synthetic()) {
    r.task = "other";
    r.id = r.world + "__" + r.task + "__" + r.global + "__" + r.planner + "__r0" + std::to_string(r.repetition);
    if (r.planner == "teb" && r.global == "none") {
      r.success = true;
      r.status = "reached";
      r.time_s = 20.0;
    }
    rows.push_back(r);
  }
  const ResultTable t = build_table(rows);
  ASSERT_TRUE(t.pooled);
  const Cell* c = t.cell(kPooled, kPooled, "none", "teb");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->episodes, 10);
  EXPECT_EQ(c->successes, 5);
  EXPECT_EQ(c->upsilon_all.n, 10);
  EXPECT_NEAR(c->upsilon_all.mean, 1.4, 1e-12);
  const stats::Interval w = stats::wilson(5, 10);
  EXPECT_EQ(c->success_ci.lo, w.lo);
  // Pooled cap vs teb, target only: cap 8 of 10, teb 5 of 10, each task on its own
  // repetitions: b = 4 (task default) + 0 (task other: cap fails r4, teb reaches it) ...
  for (const PairTest& p : t.pairs) {
    if (p.world != kPooled || p.global != "none" || p.a != "cap" || p.b != "teb") continue;
    EXPECT_EQ(p.success.pairs, 10);
    EXPECT_EQ(p.success.a_only, 4);
    EXPECT_EQ(p.success.b_only, 1);  // task other, repetition 4
    EXPECT_EQ(p.both_reached, 4);
  }
  const std::string md = format_table(t, TableFormat::kMarkdown, false);
  EXPECT_NE(md.find("### Statistics: pooled over 2 (world, task)"), std::string::npos);
  EXPECT_NE(md.find("### Paired tests: pooled over 2 (world, task)"), std::string::npos);
  const std::string csv = format_table(t, TableFormat::kCsv, false);
  EXPECT_NE(csv.find("(all),(all),none,none,teb,teb,10,5,0.500,"), std::string::npos) << csv;
}

TEST(Table, SampleStatsMeanStdAndBootstrapInterval) {
  const std::vector<double> x = {1.0, 2.0, 3.0, 4.0, 5.0};
  const SampleStats s = sample_stats(x, 7);
  EXPECT_EQ(s.n, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_NEAR(s.std, std::sqrt(2.5), 1e-12);
  EXPECT_LT(s.ci_lo, s.mean);
  EXPECT_GT(s.ci_hi, s.mean);
  EXPECT_GE(s.ci_lo, 1.0);
  EXPECT_LE(s.ci_hi, 5.0);
  // The standard error is sqrt(2/5) ~ 0.63: a 95 % interval spans roughly +-1.2.
  EXPECT_GT(s.ci_hi - s.ci_lo, 1.5);
  EXPECT_LT(s.ci_hi - s.ci_lo, 3.5);
  const SampleStats again = sample_stats(x, 7);
  EXPECT_EQ(again.ci_lo, s.ci_lo);
  EXPECT_EQ(again.ci_hi, s.ci_hi);
  const SampleStats one = sample_stats({2.5}, 1);
  EXPECT_EQ(one.std, 0.0);
  EXPECT_EQ(one.ci_lo, 2.5);
  EXPECT_EQ(one.ci_hi, 2.5);
  EXPECT_EQ(sample_stats({}, 1).n, 0);
}

TEST(Table, CellsAverageSuccessfulRepetitionsOnly) {
  const ResultTable t = build_table(synthetic());
  const Cell* putn = t.cell("hilliness", "default", "hybrid_astar", "putn");
  ASSERT_NE(putn, nullptr);
  EXPECT_EQ(putn->episodes, 5);
  EXPECT_EQ(putn->successes, 4);
  EXPECT_DOUBLE_EQ(putn->success_rate(), 0.8);
  EXPECT_EQ(putn->upsilon.n, 4);
  const Cell* cap = t.cell("hilliness", "default", "hybrid_astar", "cap");
  EXPECT_NEAR(cap->upsilon.mean, 0.72, 1e-12);
  EXPECT_NEAR(cap->time.mean, 17.2, 1e-12);
  const Cell* teb_none = t.cell("hilliness", "default", "none", "teb");
  EXPECT_EQ(teb_none->successes, 0);
  EXPECT_EQ(teb_none->upsilon.n, 0);
  EXPECT_EQ(teb_none->statuses.at("tipped_over"), 5);
}

TEST(Table, MarkdownHasPaperLabelsFailAndBoldBest) {
  const std::string md = format_table(build_table(synthetic()), TableFormat::kMarkdown, false);
  EXPECT_NE(md.find("| CAP (capbench) | **0.720** | 17.20 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Teb-Planner | 0.970 | **15.70** | Fail | Fail |"), std::string::npos) << md;
  EXPECT_NE(md.find("Hybrid A* Upsilon [rad]"), std::string::npos);
  EXPECT_NE(md.find("Target-Only T [s]"), std::string::npos);
  EXPECT_NE(md.find("| PUTN |"), std::string::npos);
  // Statistics table: success counts and intervals.
  EXPECT_NE(md.find("4/5 (80%)"), std::string::npos) << md;
  EXPECT_NE(md.find("0.720 +- 0.016 ["), std::string::npos) << md;
  const std::string with_paper = format_table(build_table(synthetic()), TableFormat::kMarkdown, true);
  EXPECT_NE(with_paper.find("**0.720** (0.746)"), std::string::npos) << with_paper;
  EXPECT_NE(with_paper.find("Fail (Fail)"), std::string::npos);
}

TEST(Table, LatexAndCsv) {
  const ResultTable t = build_table(synthetic());
  const std::string tex = format_table(t, TableFormat::kLatex, false);
  EXPECT_NE(tex.find("\\begin{tabular}{c|cc||cc}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\multicolumn{2}{c}{Fail}"), std::string::npos);
  EXPECT_NE(tex.find("\\textbf{0.720}"), std::string::npos);
  const std::string csv = format_table(t, TableFormat::kCsv, true);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "world,task,global,global_source,planner,local_planner,episodes,successes,success_rate,upsilon_mean_rad,"
            "upsilon_std_rad,upsilon_ci_lo_rad,upsilon_ci_hi_rad,time_mean_s,time_std_s,time_ci_lo_s,time_ci_hi_s,"
            "success_ci_lo,success_ci_hi,upsilon_all_mean_rad,upsilon_all_std_rad,path_mean_m,path_std_m,"
            "paper_upsilon_rad,paper_time_s");
  EXPECT_NE(csv.find("hilliness,default,hybrid_astar,hybrid_astar,cap,cap,5,5,1.000,0.7200,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",0.746,17.36\n"), std::string::npos);
  EXPECT_THROW(parse_table_format("html"), InputError);
}

TEST(Table, PaperNumbers) {
  const auto v = paper_value("putn", "pf_rrt");
  ASSERT_TRUE(v && *v);
  EXPECT_DOUBLE_EQ((*v)->first, 1.005);
  EXPECT_DOUBLE_EQ((*v)->second, 27.38);
  const auto fail = paper_value("uneven", "none");
  ASSERT_TRUE(fail);
  EXPECT_FALSE(*fail);
  EXPECT_FALSE(paper_value("cap_nocap", "none"));
}

TEST(Compare, FlagsSuccessDropsAndGrowthBeyondTolerance) {
  const ResultTable ref = build_table(synthetic());
  CompareTolerance tol;
  EXPECT_FALSE(any_regression(compare_tables(ref, ref, tol)));

  auto rows = synthetic();
  for (auto& r : rows) {
    if (r.planner == "cap" && r.global == "hybrid_astar") *r.upsilon *= 1.04;  // inside 5 %
    if (r.planner == "teb" && r.global == "hybrid_astar") *r.time_s += 2.0;    // ~13 % slower
    if (r.planner == "cap" && r.global == "none" && r.repetition == 0) r.success = false;
  }
  const auto cmp = compare_tables(build_table(rows), ref, tol);
  ASSERT_TRUE(any_regression(cmp));
  std::set<std::string> bad;
  for (const auto& c : cmp)
    if (c.verdict != "ok") bad.insert(c.cell);
  EXPECT_EQ(bad, (std::set<std::string>{"hilliness/default/hybrid_astar/teb", "hilliness/default/none/cap"}));
  // The paired view of each cell: the same repetitions of both runs.
  for (const auto& c : cmp) {
    if (c.cell == "hilliness/default/none/cap") {
      // Reference reached r0-r3, the current run r1-r3: reference only 1, p = 1.
      EXPECT_EQ(c.success.pairs, 5);
      EXPECT_EQ(c.success.a_only, 0);
      EXPECT_EQ(c.success.b_only, 1);
      EXPECT_EQ(c.success.p, 1.0);
      EXPECT_NE(c.paired_text().find("reference only 1 (McNemar p 1.000)"), std::string::npos) << c.paired_text();
    }
    if (c.cell == "hilliness/default/hybrid_astar/teb") {
      // Every T 2 s longer, in all 5 pairs: the median change is 2 s, W- = 0.
      EXPECT_EQ(c.time.n, 5);
      EXPECT_NEAR(c.time.median_diff, 2.0, 1e-12);
      EXPECT_EQ(c.time.w_minus, 0.0);
    }
  }
  tol.time_abs_s = 2.5;
  tol.success_drop = 0.2;
  EXPECT_FALSE(any_regression(compare_tables(build_table(rows), ref, tol)));

  // A reference cell that the run lacks is a regression too.
  std::vector<EpisodeRow> fewer;
  for (const auto& r : synthetic())
    if (r.planner != "putn") fewer.push_back(r);
  const auto cmp2 = compare_tables(build_table(fewer), ref, CompareTolerance{});
  EXPECT_TRUE(any_regression(cmp2));
  CompareTolerance neg;
  neg.relative = -0.1;
  EXPECT_THROW(neg.validate(), InputError);
}

}  // namespace
}  // namespace capbench
