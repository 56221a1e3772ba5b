add_executable(bench_walk bench_walk.cpp)
target_link_libraries(bench_walk PRIVATE poise_walk poise_warnings benchmark::benchmark)
