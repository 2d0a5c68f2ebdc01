#include <iostream>
#include <string>

#include "capbench/experiments/cli.hpp"
#include "capbench/version.hpp"
#include "capbench/worlds/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"capbench: rough-terrain navigation benchmark (CAP and baselines on Bullet worlds)", "capbench"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "capbench " CAPBENCH_VERSION_STRING " (planner plugin ABI " +
                                        std::to_string(CAPBENCH_PLANNER_PLUGIN_ABI) + ")");
  capbench::add_world_commands(app);
  capbench::add_drive_command(app);
  capbench::add_plan_command(app);
  capbench::add_path_command(app);
  capbench::add_episode_commands(app);
  capbench::add_render_command(app);
  capbench::add_run_commands(app);
  capbench::add_config_command(app);
  capbench::add_export_command(app);
  capbench::add_export_failures_command(app);
  capbench::add_suite_commands(app);
  capbench::add_report_command(app);
  capbench::add_robot_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print their text; a bad command line is one line, as every
    // other bad input is (CLI11's own report adds a second "Run with --help" line).
    if (e.get_exit_code() == 0) return app.exit(e);
    // Escaped like every other input error: the message may quote the user's text.
    std::cerr << "capbench: error: " << capbench::InputError("<cli>", "", e.what()).what() << " (see capbench --help)\n";
    return 2;
  } catch (const capbench::InputError& e) {
    std::cerr << "capbench: error: " << e.what() << "\n";
    return 2;
  } catch (const capbench::RunError& e) {
    std::cerr << "capbench: run failed: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "capbench: run failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
