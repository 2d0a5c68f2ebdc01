# Two plugins built outside capbench, against its installed package only: a local
# planner (pure pursuit) and a global path source (the straight line).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<capbench prefix> && cmake --build build
#   <capbench prefix>/bin/capbench episode WORLD --planner-plugin build/libpure_pursuit.so \
#       --global-plugin build/libstraight_route.so --out ep
cmake_minimum_required(VERSION 3.22)
project(capbench_example_plugins LANGUAGES CXX)

find_package(capbench 0.1 REQUIRED)

# MODULE: a shared object made to be dlopen'ed. It links no capbench library
# (capbench::plugin is headers only): the capbench binary that loads it has the code.
# Only the entry point capbench looks up is exported (the macro marks it visible).
foreach(plugin pure_pursuit straight_route)
  add_library(${plugin} MODULE ${plugin}.cpp)
  target_link_libraries(${plugin} PRIVATE capbench::plugin)
  set_target_properties(${plugin} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON PREFIX "lib")
endforeach()
