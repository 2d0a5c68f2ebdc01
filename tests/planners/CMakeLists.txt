# Ceres is linked for the gradient checks of the header-only TEB terms.
capbench_test_folder(planners DEPS capbench::planners Ceres::ceres)
