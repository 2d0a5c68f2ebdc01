// capbench path: registered here by issue 6; until then the subcommand does not exist.
#include "capbench/experiments/cli.hpp"

namespace capbench {

void add_path_command(CLI::App&) {}

}  // namespace capbench
