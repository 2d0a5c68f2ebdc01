capbench_test_folder(render DEPS capbench::render)
