// capbench plan: registered here by issue 4; until then the subcommand does not exist.
#include "capbench/experiments/cli.hpp"

namespace capbench {

void add_plan_command(CLI::App&) {}

}  // namespace capbench
