capbench_library(worlds
  PUBLIC_DEPS Eigen3::Eigen ${CAPBENCH_YAML_TARGET}
  PRIVATE_DEPS PNG::PNG assimp::assimp)
