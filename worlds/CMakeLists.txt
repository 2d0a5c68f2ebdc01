capbench_library(worlds
  SOURCES
    src/error.cpp
    src/yaml_reader.cpp
    src/heightfield.cpp
    src/terrain_map.cpp
    src/generators.cpp
    src/world.cpp
    src/robot.cpp
    src/importers.cpp
  PUBLIC_DEPS Eigen3::Eigen ${CAPBENCH_YAML_TARGET}
  PRIVATE_DEPS)
