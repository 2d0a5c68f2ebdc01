# capbench::experiments: test_plugin.cpp runs an experiment with a hanging plugin under a
# short wall-clock limit, loading the plugin into test_cli itself (a plugin host).
capbench_test_folder(cli DEPS capbench::worlds capbench::experiments nlohmann_json::nlohmann_json)
capbench_plugin_host(test_cli)
add_dependencies(test_cli capbench)

# Plugins that go wrong, for test_plugin.cpp, the bad-input corpus ({plugins}) and the
# Python tests: one source, one shared object per fault (plugins/test_plugins.cpp).
set(capbench_test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set_property(GLOBAL PROPERTY capbench_test_plugin_dir ${capbench_test_plugin_dir})  # for python/
foreach(kind faulty bad_abi no_symbol undefined faulty_global bad_abi_global)
  add_library(capbench_test_plugin_${kind} MODULE plugins/test_plugins.cpp)
  string(TOUPPER ${kind} upper)
  target_compile_definitions(capbench_test_plugin_${kind} PRIVATE CAPBENCH_TEST_PLUGIN_${upper})
  target_link_libraries(capbench_test_plugin_${kind} PRIVATE capbench::plugin)
  set_target_properties(capbench_test_plugin_${kind} PROPERTIES PREFIX "lib" OUTPUT_NAME ${kind}
                        LIBRARY_OUTPUT_DIRECTORY ${capbench_test_plugin_dir} CXX_VISIBILITY_PRESET hidden
                        VISIBILITY_INLINES_HIDDEN ON)
  capbench_warnings(capbench_test_plugin_${kind})
  add_dependencies(test_cli capbench_test_plugin_${kind})
endforeach()
# test_plugin.cpp installs this build tree and builds examples/planner-plugin against it.
target_compile_definitions(test_cli PRIVATE CAPBENCH_TEST_PLUGIN_DIR="${capbench_test_plugin_dir}"
                           CAPBENCH_BINARY_DIR="${PROJECT_BINARY_DIR}" CAPBENCH_CMAKE_COMMAND="${CMAKE_COMMAND}"
                           CAPBENCH_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
