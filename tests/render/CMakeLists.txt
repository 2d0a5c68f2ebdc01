capbench_test_folder(render DEPS capbench::render nlohmann_json::nlohmann_json)
