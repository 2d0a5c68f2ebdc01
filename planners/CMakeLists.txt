capbench_library(planners
  SOURCES
    src/types.cpp
  PUBLIC_DEPS capbench::worlds
  PRIVATE_DEPS)
