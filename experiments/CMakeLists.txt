# The experiments library (runner, metrics, tables) is every src/*.cpp here; the CLI
# front end lives in cli/, one file per group of subcommands.
file(GLOB experiments_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(cli_parts)
foreach(part sim render planners baselines)
  if(TARGET capbench_${part})
    list(APPEND cli_parts capbench::${part})
  endif()
endforeach()
if(experiments_sources)
  capbench_library(experiments
    SOURCES ${experiments_sources}
    PUBLIC_DEPS capbench::worlds ${cli_parts} nlohmann_json::nlohmann_json
    PRIVATE_DEPS Threads::Threads
    INTERNAL_HEADERS cli.hpp)  # the CLI's own (CLI11), not a library header
  # Provenance asks git about the tree the binary was built from, never the caller's.
  target_compile_definitions(capbench_experiments PRIVATE CAPBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(capbench_experiments PRIVATE ${CMAKE_DL_LIBS})  # dlopen of planner plugins
  list(APPEND cli_parts capbench::experiments)
endif()

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(capbench ${cli_sources})
target_include_directories(capbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(capbench PRIVATE capbench::worlds ${cli_parts} capbench_ext::cli11 nlohmann_json::nlohmann_json)
capbench_warnings(capbench)

# capbench_plugin_host(<target>): an executable or module that loads plugins
# (src/plugin.cpp: this binary, the Python module, test_cli). Plugins are shared objects
# that link no capbench library: they bind to their host, which therefore exports its
# symbols and carries every object of worlds and planners, not only those it calls
# itself, so that whatever an installed header of theirs declares is there to bind to.
# (A module's symbols are exported as any shared object's; plugin.cpp makes them global.)
function(capbench_plugin_host target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    set_target_properties(${target} PROPERTIES ENABLE_EXPORTS ON)
  endif()
  target_link_options(${target} PRIVATE
    "LINKER:--whole-archive,$<TARGET_FILE:capbench_worlds>,$<TARGET_FILE:capbench_planners>,--no-whole-archive")
endfunction()
capbench_plugin_host(capbench)
install(TARGETS capbench EXPORT capbenchTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
