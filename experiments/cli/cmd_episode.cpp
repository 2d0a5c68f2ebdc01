// capbench episode: registered here by issue 5; until then the subcommand does not exist.
#include "capbench/experiments/cli.hpp"

namespace capbench {

void add_episode_commands(CLI::App&) {}

}  // namespace capbench
