# MuJoCo 2.2.2 from Debian 12 (libmujoco-dev); its config needs OpenGL (libgl-dev, libopengl-dev).
find_package(mujoco 2.2 REQUIRED)
include(${CMAKE_CURRENT_LIST_DIR}/mujoco_includes.cmake)
