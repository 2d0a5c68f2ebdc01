capbench_test_folder(experiments DEPS capbench::experiments nlohmann_json::nlohmann_json)
# The end-to-end tests run the real `capbench episode`.
add_dependencies(test_experiments capbench)
