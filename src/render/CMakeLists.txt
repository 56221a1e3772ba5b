# render: offscreen frames (EGL), PNG, video (ffmpeg), the interactive viewer (GLFW).
# Depends on MuJoCo and plain overlay structs only; experiment and the app use it, not the reverse.
find_library(EGL_LIBRARY EGL REQUIRED)
find_package(PNG REQUIRED)  # Debian libpng-dev
find_path(EGL_INCLUDE_DIR EGL/egl.h REQUIRED)
find_package(glfw3 3.3 QUIET)
if(NOT TARGET glfw)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
  add_library(glfw ALIAS PkgConfig::GLFW3)
endif()

add_library(poise_render
  camera.cpp
  scene.cpp
  offscreen.cpp
  png.cpp
  video.cpp
  viewer_input.cpp
  viewer.cpp)
target_include_directories(poise_render PUBLIC ${CMAKE_SOURCE_DIR}/include
                                        PRIVATE ${EGL_INCLUDE_DIR})
target_link_libraries(poise_render
  PUBLIC mujoco::mujoco Eigen3::Eigen
  PRIVATE poise_warnings ${EGL_LIBRARY} glfw PNG::PNG)
