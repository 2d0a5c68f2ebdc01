# capbench_sim (Bullet world, Scout, drive, sensors, events) is added by issue 3.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
