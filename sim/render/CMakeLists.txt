# capbench_render: offscreen EGL snapshots of a scene given as plain data. It knows
# nothing of planners or the simulator. GL entry points come from linking libOpenGL
# (GLVND) with prototypes, so no loader is needed.
capbench_library(render
  PUBLIC_DEPS capbench::worlds
  PRIVATE_DEPS OpenGL::EGL OpenGL::OpenGL assimp::assimp)
