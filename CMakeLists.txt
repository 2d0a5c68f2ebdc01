cmake_minimum_required(VERSION 3.22)
project(capbench VERSION 0.1.0 LANGUAGES C CXX)

# Build type and compiler flags come from presets or the cache, never from here.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static capbench libraries are linked into the Python extension module too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(CAPBENCH_WERROR "Treat compiler warnings as errors" OFF)
option(CAPBENCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CAPBENCH_BUILD_BENCHMARKS "Build the capbench_bench Google Benchmark binary" ON)
option(CAPBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CAPBENCH_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang only; use with CAPBENCH_SANITIZE)" OFF)
option(CAPBENCH_BUILD_PYTHON
       "Build the Python module capbench (python/); skipped with a message without pybind11 or Python 3 headers" ON)
if(CAPBENCH_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CAPBENCH_BUILD_FUZZERS needs clang for libFuzzer: use the fuzz preset")
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(capbenchDependencies)
include(CapbenchHelpers)

# The directory the binaries look in for built-in worlds and robots, and for ../shared/data.
set(CAPBENCH_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(worlds)
add_subdirectory(sim)
add_subdirectory(planners)
add_subdirectory(baselines)
add_subdirectory(experiments)

# ---- the installed package: cmake --install build/release --prefix P ----
# P/include (every library's include/ tree and capbench/version.hpp), P/lib (the static
# libraries), P/bin/capbench, P/share/capbench (the robots), and
# P/lib/cmake/capbench/capbenchConfig.cmake for find_package(capbench).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# The planner plugin ABI (experiments/include/capbench/experiments/plugin.hpp): bumped with
# every change a plugin compiled against older headers would not survive.
set(CAPBENCH_PLANNER_PLUGIN_ABI 2)
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/capbench/version.hpp @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/include/capbench/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/capbench)

# What a planner plugin compiles against: the headers of worlds, planners and experiments
# and their header-only dependencies, no library (a plugin binds to the capbench binary
# that loads it, which exports its symbols).
add_library(capbench_plugin INTERFACE)
add_library(capbench::plugin ALIAS capbench_plugin)
set_target_properties(capbench_plugin PROPERTIES EXPORT_NAME plugin)
target_include_directories(capbench_plugin INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/worlds/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/planners/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/experiments/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(capbench_plugin INTERFACE Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_features(capbench_plugin INTERFACE cxx_std_20)
install(TARGETS capbench_plugin EXPORT capbenchTargets)

set(capbench_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/capbench)
install(EXPORT capbenchTargets NAMESPACE capbench:: DESTINATION ${capbench_cmake_dir})
configure_package_config_file(cmake/capbenchConfig.cmake.in ${PROJECT_BINARY_DIR}/capbenchConfig.cmake
  INSTALL_DESTINATION ${capbench_cmake_dir} PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_DATADIR)
# 0.x: a minor release may break the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/capbenchConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/capbenchConfig.cmake ${PROJECT_BINARY_DIR}/capbenchConfigVersion.cmake
        cmake/capbenchDependencies.cmake DESTINATION ${capbench_cmake_dir})

if(CAPBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The fuzz targets (CAPBENCH_BUILD_FUZZERS); in every test build, their replay of the
# seeds and the saved crash regressions under ctest.
if(CAPBENCH_BUILD_TESTS OR CAPBENCH_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
# The Python module and its pytest suite (registered with ctest when the tests are built).
if(CAPBENCH_BUILD_PYTHON)
  add_subdirectory(python)
endif()
