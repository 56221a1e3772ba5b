add_executable(poise_sim_tests test_sim.cpp test_model_errors.cpp test_disturbances.cpp)
target_link_libraries(poise_sim_tests PRIVATE poise_sim poise_robot poise_warnings GTest::gtest_main)
# GCC 12 + Eigen's AVX-512 reductions (-march=native): false "may be used uninitialized" inside
# Eigen's packet code; not our code.
target_compile_options(poise_sim_tests PRIVATE -Wno-maybe-uninitialized)
gtest_discover_tests(poise_sim_tests PROPERTIES LABELS sim)
