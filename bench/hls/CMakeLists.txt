add_executable(bench_hls bench_hls.cpp)
target_link_libraries(bench_hls PRIVATE poise_hls poise_warnings benchmark::benchmark)
target_compile_options(bench_hls PRIVATE -Wno-error=maybe-uninitialized -Wno-maybe-uninitialized)
