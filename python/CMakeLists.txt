# The Python package capbench: the extension module _capbench (pybind11) and
# capbench/__init__.py, laid out in the build tree as an importable package:
#   PYTHONPATH=build/release/python /usr/bin/python3 -c "import capbench"
#
# Debian's pybind11-dev is built for Debian's interpreter, and numpy and pytest come as
# Debian packages of it, so /usr/bin/python3 is preferred over a python3 first on PATH
# (a pyenv shim, say); -DPython3_EXECUTABLE=... chooses another.
if(CAPBENCH_SANITIZE OR CAPBENCH_BUILD_FUZZERS)
  # An ASan module cannot be loaded into an uninstrumented interpreter.
  message(STATUS "capbench Python module: skipped in a sanitizer build")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the capbench module")
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "capbench Python module: skipped (needs pybind11-dev and python3-dev; found Python3: "
                 "${Python3_FOUND}, pybind11: ${pybind11_FOUND})")
  return()
endif()
message(STATUS "capbench Python module: Python ${Python3_VERSION} (${Python3_EXECUTABLE}), pybind11 ${pybind11_VERSION}")

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/capbench)
# NO_EXTRAS: no LTO or stripping of pybind11's own choosing; flags come from the presets.
pybind11_add_module(_capbench NO_EXTRAS
  src/module.cpp src/world_bindings.cpp src/plan_bindings.cpp src/episode_bindings.cpp src/env_bindings.cpp)
target_link_libraries(_capbench PRIVATE capbench::experiments capbench::baselines capbench::planners
                      capbench::sim capbench::worlds nlohmann_json::nlohmann_json)
target_compile_definitions(_capbench PRIVATE CAPBENCH_SOURCE_DIR="${CAPBENCH_SOURCE_DIR}")
target_compile_features(_capbench PRIVATE cxx_std_20)
set_target_properties(_capbench PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
capbench_warnings(_capbench)
# capbench.load_plugin: plugins bind to the module as to the capbench binary.
capbench_plugin_host(_capbench)
configure_file(capbench/__init__.py ${package_dir}/__init__.py COPYONLY)

# Installed beside the interpreter's other packages under the prefix (Debian's
# dist-packages layout for Debian's Python, site-packages elsewhere).
if(Python3_SITEARCH MATCHES "dist-packages")
  set(python_site "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
else()
  set(python_site "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
endif()
set(CAPBENCH_PYTHON_INSTALL_DIR ${python_site} CACHE STRING "Where `cmake --install` puts the capbench package (relative: under the prefix)")
install(TARGETS _capbench LIBRARY DESTINATION ${CAPBENCH_PYTHON_INSTALL_DIR}/capbench COMPONENT python)
install(FILES capbench/__init__.py DESTINATION ${CAPBENCH_PYTHON_INSTALL_DIR}/capbench COMPONENT python)

# The pytest suite (tests/python), one ctest test per file, label `python`.
if(CAPBENCH_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE has_pytest
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT has_pytest EQUAL 0)
    message(STATUS "capbench Python tests: skipped (${Python3_EXECUTABLE} lacks pytest or numpy: python3-pytest python3-numpy)")
  else()
    # The plugins tests/cli builds (tests/cli/plugins/test_plugins.cpp), for test_plugin.py.
    get_property(test_plugin_dir GLOBAL PROPERTY capbench_test_plugin_dir)
    file(GLOB python_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
    foreach(file ${python_tests})
      get_filename_component(name ${file} NAME_WE)
      string(REGEX REPLACE "^test_" "" name ${name})
      add_test(NAME python.${name}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file}
               WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 300
        ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};CAPBENCH_CLI=$<TARGET_FILE:capbench>;PYTHONDONTWRITEBYTECODE=1;CAPBENCH_TEST_PLUGIN_DIR=${test_plugin_dir}")
    endforeach()
  endif()
endif()
