capbench_test(test_cli
  SOURCES test_cli_world.cpp
  DEPS capbench::worlds nlohmann_json::nlohmann_json)
add_dependencies(test_cli capbench)
