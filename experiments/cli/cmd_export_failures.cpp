// capbench export-failures DIR --out FILE: the episodes of a run folder that did not
// reach the goal, with the end of their time series and the terrain under them, as one
// NumPy .npz archive (the format: failures.hpp).
#include <iostream>
#include <memory>

#include "capbench/experiments/cli.hpp"
#include "capbench/experiments/failures.hpp"

namespace capbench {

namespace {

struct ExportFailuresArgs {
  std::string dir, out;
};

void export_failures_command(const ExportFailuresArgs& a) {
  require_output_file(a.out, "--out");
  // Built whole before anything is written: bad input leaves no file behind.
  const FailureArchive archive = failures_npz(a.dir);
  write_file_atomic(a.out, archive.npz);
  if (archive.without_series > 0)
    std::cerr << "capbench export-failures: " << archive.without_series << " of " << archive.failures
              << " failed episodes have no time series (timeseries.csv missing or empty): series_length and "
                 "patch_size 0, their rows and patches NaN\n";
  if (archive.failures == 0)
    std::cout << a.out << ": no failed episode among the " << archive.episodes
              << " of the run (every array has N = 0)\n";
  else
    std::cout << a.out << ": " << archive.failures << " failed episodes of " << archive.episodes << "\n";
}

}  // namespace

void add_export_failures_command(CLI::App& app) {
  auto a = std::make_shared<ExportFailuresArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export-failures",
      "The episodes that did not reach the goal, with the last 10 s of their time series and the 8 m terrain patch "
      "under their last position, as one NumPy .npz archive (numpy.load)");
  cmd->add_option("DIR", a->dir, "Run folder (capbench run --out DIR)")->required();
  cmd->add_option("--out", a->out, "The .npz file to write")->required();
  cmd->callback([a] { export_failures_command(*a); });
}

}  // namespace capbench
