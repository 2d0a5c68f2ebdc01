capbench_test_folder(worlds DEPS capbench::worlds)
