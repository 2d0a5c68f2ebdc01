// capbench render: registered here by issue 9; until then the subcommand does not exist.
#include "capbench/experiments/cli.hpp"

namespace capbench {

void add_render_command(CLI::App&) {}

}  // namespace capbench
