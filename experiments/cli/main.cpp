#include <iostream>

#include "capbench/experiments/cli.hpp"
#include "capbench/worlds/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"capbench: rough-terrain navigation benchmark (CAP and baselines on Bullet worlds)", "capbench"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "capbench 0.1.0");
  capbench::add_world_commands(app);
  capbench::add_drive_command(app);
  capbench::add_plan_command(app);
  capbench::add_path_command(app);
  capbench::add_episode_commands(app);
  capbench::add_render_command(app);
  capbench::add_run_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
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
