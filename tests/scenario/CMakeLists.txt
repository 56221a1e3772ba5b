add_executable(poise_scenario_tests test_scenario.cpp)
target_link_libraries(poise_scenario_tests PRIVATE poise_scenario poise_warnings GTest::gtest_main)
target_compile_definitions(poise_scenario_tests
                           PRIVATE POISE_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios")
gtest_discover_tests(poise_scenario_tests PROPERTIES LABELS scenario)
