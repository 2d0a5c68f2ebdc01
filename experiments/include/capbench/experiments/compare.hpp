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
};

// Every cell of both tables; a reference cell absent from `current` is "missing"
// (a regression), a cell only in `current` is "new" (not one).
std::vector<CellComparison> compare_tables(const ResultTable& current, const ResultTable& reference,
                                           const CompareTolerance& tol);
bool any_regression(const std::vector<CellComparison>& c);

}  // namespace capbench
