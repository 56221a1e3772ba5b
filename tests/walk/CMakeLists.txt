# GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels (GEMM packing,
# min/max) under -march=native; the library avoids those kernels, the tests just silence it.
set(POISE_WALK_TEST_OPTIONS -Wno-maybe-uninitialized)

add_executable(poise_walk_tests test_gait.cpp test_preview.cpp test_swing.cpp)
target_link_libraries(poise_walk_tests PRIVATE poise_walk poise_warnings GTest::gtest_main)
target_compile_options(poise_walk_tests PRIVATE ${POISE_WALK_TEST_OPTIONS})
gtest_discover_tests(poise_walk_tests PROPERTIES LABELS walk)
