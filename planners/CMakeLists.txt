capbench_library(planners
  PUBLIC_DEPS capbench::worlds Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres)
