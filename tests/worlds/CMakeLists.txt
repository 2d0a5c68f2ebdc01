capbench_test(test_worlds
  SOURCES test_heightfield.cpp test_generators.cpp test_world_files.cpp
  DEPS capbench::worlds)
