add_executable(bench_hls bench_hls.cpp)
target_link_libraries(bench_hls PRIVATE poise_hls poise_warnings benchmark::benchmark)
target_compile_options(bench_hls PRIVATE -Wno-error=maybe-uninitialized -Wno-maybe-uninitialized)

# Replay of a recorded run (POISE_REPLAY_DIR; `make bench` records one).
add_executable(bench_hls_replay bench_hls_replay.cpp)
target_link_libraries(bench_hls_replay PRIVATE poise_hls_io poise_warnings benchmark::benchmark)
target_compile_options(bench_hls_replay PRIVATE -Wno-error=maybe-uninitialized
                                                -Wno-maybe-uninitialized)
