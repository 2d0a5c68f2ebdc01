// capbench drive: registered here by issue 3; until then the subcommand does not exist.
#include "capbench/experiments/cli.hpp"

namespace capbench {

void add_drive_command(CLI::App&) {}

}  // namespace capbench
