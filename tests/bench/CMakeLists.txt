# capbench_bench: every speed and memory target lives here, never in tests.
# Each issue adds its bench_*.cpp to the list.
add_executable(capbench_bench
  bench_worlds.cpp)
target_link_libraries(capbench_bench PRIVATE capbench::worlds benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(capbench_bench PRIVATE CAPBENCH_SOURCE_DIR="${CAPBENCH_SOURCE_DIR}")
capbench_warnings(capbench_bench)
