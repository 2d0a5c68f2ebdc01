#pragma once
// The regression gate: a run against a reference run, cell by cell.
#include <string>
#include <vector>

#include "capbench/experiments/table.hpp"

namespace capbench {

struct CompareTolerance {
  double relative = 0.05;       // Upsilon and T may grow by this fraction of the reference mean
  double upsilon_abs_rad = 0.0; // ... plus this [rad]
  double time_abs_s = 0.0;      // ... plus this [s]
  double success_drop = 0.0;    // success rate may drop by this much (0..1)

  void validate() const;  // InputError("<cli>", "--tolerance"/..., rule)
};

struct CellComparison {
  std::string cell;     // world/task/global/planner
  std::string verdict;  // "ok", "regressed", "missing", "new"
  std::vector<std::string> reasons;
  // The current run against the reference on the repetitions both ran (stats.hpp):
  // McNemar on success (A = current, B = reference), Wilcoxon signed-rank on Upsilon
  // and T (current - reference) over the repetitions both reached. Informative: the
  // verdict follows the tolerances.
  stats::McNemar success;
  stats::SignedRank upsilon, time;
  std::string paired_text() const;  // one line, "" when no repetition is shared
};

// Every cell of both tables; a reference cell absent from `current` is "missing"
// (a regression), a cell only in `current` is "new" (not one).
std::vector<CellComparison> compare_tables(const ResultTable& current, const ResultTable& reference,
                                           const CompareTolerance& tol);
bool any_regression(const std::vector<CellComparison>& c);

}  // namespace capbench
