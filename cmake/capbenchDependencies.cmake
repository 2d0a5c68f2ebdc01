# Every third-party dependency, found once, for two callers: the build itself
# (CMakeLists.txt) and a project that calls find_package(capbench) on an installed
# capbench (capbenchConfig.cmake sets CAPBENCH_INSTALLED_CONFIG before including this
# file). The installed libraries are static, so a program linking them needs the
# link-only ones too (Ceres, Bullet, OMPL, PNG, assimp, urdfdom, EGL: no installed header
# includes them). Bullet and OMPL come through module-mode variables, so each is wrapped
# once in an IMPORTED INTERFACE target, as is urdfdom; the exported targets name these
# capbench_ext:: wrappers.

if(CAPBENCH_INSTALLED_CONFIG)
  include(CMakeFindDependencyMacro)
  # find_dependency reports a missing package as the failure of find_package(capbench).
  macro(capbench_find_dependency)
    find_dependency(${ARGN})
  endmacro()
  set(_capbench_imported_scope "")
else()
  macro(capbench_find_dependency)
    find_package(${ARGN} REQUIRED)
  endmacro()
  # Seen from every directory of the build.
  set(_capbench_imported_scope GLOBAL)
endif()

capbench_find_dependency(Eigen3 3.3 NO_MODULE)
capbench_find_dependency(yaml-cpp)
capbench_find_dependency(nlohmann_json 3)
capbench_find_dependency(PNG)
capbench_find_dependency(Ceres)
capbench_find_dependency(assimp)
capbench_find_dependency(OpenGL COMPONENTS OpenGL EGL)
capbench_find_dependency(Threads)

if(NOT TARGET capbench_ext::bullet)
  capbench_find_dependency(Bullet)
  add_library(capbench_ext::bullet INTERFACE IMPORTED ${_capbench_imported_scope})
  target_include_directories(capbench_ext::bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
  target_link_libraries(capbench_ext::bullet INTERFACE ${BULLET_LIBRARIES})
endif()

if(NOT TARGET capbench_ext::ompl)
  capbench_find_dependency(ompl)
  add_library(capbench_ext::ompl INTERFACE IMPORTED ${_capbench_imported_scope})
  target_include_directories(capbench_ext::ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(capbench_ext::ompl INTERFACE ${OMPL_LIBRARIES})
endif()

# Robots read from URDF (worlds/src/robot_urdf.cpp): Debian's liburdfdom, through its
# CMake config (targets) or else pkg-config; a private dependency of capbench::worlds.
if(NOT TARGET capbench_ext::urdfdom)
  find_package(urdfdom CONFIG QUIET)
  add_library(capbench_ext::urdfdom INTERFACE IMPORTED ${_capbench_imported_scope})
  if(TARGET urdfdom::urdfdom_model)
    target_link_libraries(capbench_ext::urdfdom INTERFACE urdfdom::urdfdom_model)
  else()
    capbench_find_dependency(PkgConfig)
    pkg_check_modules(CAPBENCH_URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
    target_link_libraries(capbench_ext::urdfdom INTERFACE PkgConfig::CAPBENCH_URDFDOM)
  endif()
endif()

# The build's own: the command line (CLI11, header-only, optional as a package) and the
# name yaml-cpp's target has in this Debian release.
if(NOT CAPBENCH_INSTALLED_CONFIG)
  find_package(CLI11 QUIET CONFIG)
  if(NOT TARGET capbench_ext::cli11)
    add_library(capbench_ext::cli11 INTERFACE IMPORTED GLOBAL)
    if(TARGET CLI11::CLI11)
      target_link_libraries(capbench_ext::cli11 INTERFACE CLI11::CLI11)
    endif()
  endif()
  if(TARGET yaml-cpp::yaml-cpp)
    set(CAPBENCH_YAML_TARGET yaml-cpp::yaml-cpp)
  else()
    set(CAPBENCH_YAML_TARGET yaml-cpp)
  endif()
endif()
unset(_capbench_imported_scope)
