# Summary metrics on synthetic logs (fast, label experiment).
add_executable(poise_experiment_tests metrics_test.cpp)
target_link_libraries(poise_experiment_tests PRIVATE poise_experiment poise_warnings GTest::gtest_main)
gtest_discover_tests(poise_experiment_tests PROPERTIES LABELS experiment)
