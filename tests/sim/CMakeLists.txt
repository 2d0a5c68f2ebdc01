capbench_test_folder(sim DEPS capbench::sim)
if(TARGET test_sim)
  # The CLI tests run the real binary.
  add_dependencies(test_sim capbench)
endif()
