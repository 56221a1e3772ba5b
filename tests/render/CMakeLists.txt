# render tests: headless frames (skip without EGL), PNG, viewer input, a 2 s video checked by ffprobe.
find_package(PNG REQUIRED)
set(POISE_RENDER_TEST_MODEL ${CMAKE_CURRENT_SOURCE_DIR}/box_on_plane.xml)

add_executable(poise_render_tests
  test_png.cpp
  test_viewer_input.cpp
  test_offscreen.cpp
  test_video.cpp)
target_link_libraries(poise_render_tests PRIVATE poise_render poise_warnings GTest::gtest_main
                                                PNG::PNG)  # its reader decodes what we write
target_compile_definitions(poise_render_tests PRIVATE
  POISE_RENDER_TEST_MODEL="${POISE_RENDER_TEST_MODEL}")
gtest_discover_tests(poise_render_tests PROPERTIES LABELS render)

# The scripted checks run poise_render_tool (tools/render/render_tool.cpp): it writes a PNG of a
# known pattern, or renders a video of a model standing still (no controller).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME render.png_decodes_with_python_zlib
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_png.py
                 $<TARGET_FILE:poise_render_tool> ${CMAKE_CURRENT_BINARY_DIR}/png_check)
set_tests_properties(render.png_decodes_with_python_zlib PROPERTIES LABELS render)

# The humanoid when it exists, else the test box.
set(_video_model ${POISE_RENDER_TEST_MODEL})
if(EXISTS ${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml)
  set(_video_model ${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml)
endif()
add_test(NAME render.video_2s_standing
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_video.py
                 $<TARGET_FILE:poise_render_tool> ${_video_model}
                 ${CMAKE_CURRENT_BINARY_DIR}/video_check)
# Exit code 77 = skipped (no EGL or no ffmpeg on this machine).
set_tests_properties(render.video_2s_standing PROPERTIES LABELS "render;video" SKIP_RETURN_CODE 77)

# `poise render`'s log replay (apps/poise/log_video.hpp) needs the robot module and the humanoid.
if(TARGET poise_robot AND EXISTS ${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml)
  add_executable(poise_render_replay_tests test_log_replay.cpp)
  target_include_directories(poise_render_replay_tests PRIVATE ${CMAKE_SOURCE_DIR}/apps/poise)
  target_link_libraries(poise_render_replay_tests PRIVATE poise_render poise_robot poise_warnings
                                                          GTest::gtest_main)
  target_compile_definitions(poise_render_replay_tests PRIVATE
    POISE_RENDER_HUMANOID_MODEL="${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml")
  gtest_discover_tests(poise_render_replay_tests PROPERTIES LABELS render)
endif()
