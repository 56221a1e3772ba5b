# GCC 12 reports false "maybe-uninitialized" inside its AVX-512 intrinsics when Eigen vectorises
# with -march=native (as in src/hls); keep it a warning.
set(_poise_experiment_no_false_warnings -Wno-error=maybe-uninitialized -Wno-maybe-uninitialized)

# Summary metrics on synthetic logs (fast, label experiment).
add_executable(poise_experiment_tests metrics_test.cpp)
target_link_libraries(poise_experiment_tests PRIVATE poise_experiment poise_warnings GTest::gtest_main)
target_compile_options(poise_experiment_tests PRIVATE ${_poise_experiment_no_false_warnings})
gtest_discover_tests(poise_experiment_tests PROPERTIES LABELS experiment)
