# capbench_bench: every speed and memory target lives here, never in tests.
# bench_<part>.cpp is compiled in when library capbench_<part> exists.
set(bench_sources bench_worlds.cpp)
set(bench_libs capbench::worlds)
foreach(part sim render planners baselines experiments)
  if(TARGET capbench_${part} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_${part}.cpp)
    list(APPEND bench_sources bench_${part}.cpp)
    list(APPEND bench_libs capbench::${part})
  endif()
endforeach()
add_executable(capbench_bench ${bench_sources})
target_link_libraries(capbench_bench PRIVATE ${bench_libs} benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(capbench_bench PRIVATE CAPBENCH_SOURCE_DIR="${CAPBENCH_SOURCE_DIR}")
capbench_warnings(capbench_bench)
