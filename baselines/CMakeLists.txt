# capbench_baselines: the global path sources (Hybrid A*, PF-RRT* on OMPL) and, later,
# the local baselines. Every src/*.cpp is compiled.
capbench_library(baselines PUBLIC_DEPS capbench::planners PRIVATE_DEPS capbench_ext::ompl Ceres::ceres)
