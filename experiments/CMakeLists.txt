# The experiments library (runner, metrics, tables) grows with its issues; the CLI
# front end lives in cli/, one file per group of subcommands.
add_executable(capbench
  cli/main.cpp
  cli/cli_util.cpp
  cli/cmd_world.cpp
  cli/cmd_drive.cpp
  cli/cmd_plan.cpp
  cli/cmd_render.cpp)
target_include_directories(capbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(capbench PRIVATE capbench::worlds capbench_ext::cli11 nlohmann_json::nlohmann_json)
foreach(part sim render planners baselines)
  if(TARGET capbench_${part})
    target_link_libraries(capbench PRIVATE capbench::${part})
  endif()
endforeach()
capbench_warnings(capbench)
