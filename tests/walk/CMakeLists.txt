add_executable(poise_walk_tests test_gait.cpp test_preview.cpp test_swing.cpp)
target_link_libraries(poise_walk_tests PRIVATE poise_walk poise_warnings GTest::gtest_main)
gtest_discover_tests(poise_walk_tests PROPERTIES LABELS walk)
