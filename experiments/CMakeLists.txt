# The experiments library (runner, metrics, tables) grows with its issues; the CLI
# front end lives in cli/.
add_executable(capbench
  cli/main.cpp
  cli/cli_util.cpp
  cli/cmd_world.cpp)
target_include_directories(capbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(capbench PRIVATE capbench::worlds capbench_ext::cli11 nlohmann_json::nlohmann_json)
capbench_warnings(capbench)
