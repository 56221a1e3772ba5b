# Programs for working on Poise that are not tests (ctest runs none of them as a test of its own;
# the render checks call poise_render_tool). Built with the tests, since the walk tools share the
# tests' point-mass loop (tests/walk/walking_loop.hpp); never installed.

# The controller in the closed loop (experiment::ClosedLoop) with a printed trace, for tuning.
if(TARGET poise_experiment)
  add_executable(wbc_probe wbc/probe.cpp)
  target_link_libraries(wbc_probe PRIVATE poise_experiment poise_warnings)
  # GCC 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels under -march=native.
  target_compile_options(wbc_probe PRIVATE -Wno-maybe-uninitialized -Wno-array-bounds)
endif()

# The point-mass walk alone (hls solver): the demo behind `make walk-plot`, a push map of fixed
# against adaptive step timing, and a trace of the step timer's candidates around one push.
if(TARGET poise_walk_loop)
  add_executable(poise_walk_demo walk/walk_demo.cpp)
  add_executable(poise_walk_timing_probe walk/timing_probe.cpp)
  add_executable(poise_walk_timing_trace walk/timing_trace.cpp)
  foreach(target IN ITEMS poise_walk_demo poise_walk_timing_probe poise_walk_timing_trace)
    target_link_libraries(${target} PRIVATE poise_walk_loop poise_warnings)
    # Same GCC 12 false positive inside Eigen's AVX-512 kernels as the walk tests.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endforeach()
endif()

# Helper of the render module's scripted checks (tests/render/check_png.py, check_video.py).
if(TARGET poise_render)
  add_executable(poise_render_tool render/render_tool.cpp)
  target_link_libraries(poise_render_tool PRIVATE poise_render poise_warnings)
endif()
