# GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels (GEMM packing,
# min/max) under -march=native; the library avoids those kernels, the tests just silence it.
set(POISE_WALK_TEST_OPTIONS -Wno-maybe-uninitialized)

add_executable(poise_walk_tests test_gait.cpp test_preview.cpp test_swing.cpp test_turning.cpp)
target_link_libraries(poise_walk_tests PRIVATE poise_walk poise_warnings GTest::gtest_main)
target_compile_options(poise_walk_tests PRIVATE ${POISE_WALK_TEST_OPTIONS})
gtest_discover_tests(poise_walk_tests PROPERTIES LABELS walk)

# Counts heap allocations (tests/common/allocation_counter.hpp): its own executable.
add_executable(poise_walk_allocation_tests test_allocation.cpp)
target_link_libraries(poise_walk_allocation_tests PRIVATE poise_test_allocation_counter poise_walk
                                                          poise_warnings GTest::gtest_main)
target_compile_options(poise_walk_allocation_tests PRIVATE ${POISE_WALK_TEST_OPTIONS})
gtest_discover_tests(poise_walk_allocation_tests PROPERTIES LABELS walk)

# The closed walking loop needs the hls solver (another module): the walking and step-timing
# tests; tools/walk (the demo of `make walk-plot`, the timing probes) link it too.
if(TARGET poise_hls)
  add_library(poise_walk_loop STATIC walking_loop.cpp)
  target_include_directories(poise_walk_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(poise_walk_loop PUBLIC poise_walk poise_hls PRIVATE poise_warnings)
  target_compile_options(poise_walk_loop PRIVATE ${POISE_WALK_TEST_OPTIONS})
  target_sources(poise_walk_tests PRIVATE test_walking.cpp test_step_timing.cpp)
  target_link_libraries(poise_walk_tests PRIVATE poise_walk_loop)
endif()
