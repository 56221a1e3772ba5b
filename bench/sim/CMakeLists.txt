add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE poise_sim poise_warnings benchmark::benchmark)
target_compile_options(bench_sim PRIVATE -Wno-maybe-uninitialized)  # GCC 12 + Eigen AVX-512
