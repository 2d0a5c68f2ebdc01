capbench_test_folder(baselines DEPS capbench::baselines nlohmann_json::nlohmann_json)
if(TARGET test_baselines)
  # The `capbench path` tests run the real binary.
  add_dependencies(test_baselines capbench)
endif()
