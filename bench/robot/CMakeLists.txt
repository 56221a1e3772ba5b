add_executable(bench_robot bench_robot.cpp)
target_link_libraries(bench_robot PRIVATE poise_robot poise_warnings benchmark::benchmark)
target_compile_options(bench_robot PRIVATE -Wno-maybe-uninitialized)  # GCC 12 + Eigen AVX-512
