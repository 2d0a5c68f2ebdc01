# capbench_sim: the Bullet world, the Scout 2.0 vehicle, skid-steer drive, sensors, events.
capbench_library(sim
  PUBLIC_DEPS capbench::worlds
  PRIVATE_DEPS capbench_ext::bullet)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
