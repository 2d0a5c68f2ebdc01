capbench_test_folder(cli DEPS capbench::worlds nlohmann_json::nlohmann_json)
add_dependencies(test_cli capbench)
