capbench_test_folder(render DEPS capbench::render capbench::experiments nlohmann_json::nlohmann_json)
