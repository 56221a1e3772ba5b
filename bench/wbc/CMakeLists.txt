add_executable(bench_wbc bench_wbc.cpp)
target_link_libraries(bench_wbc PRIVATE poise_wbc poise_sim poise_warnings benchmark::benchmark)
# GCC 12 reports false -Wmaybe-uninitialized / -Warray-bounds inside Eigen's AVX-512 kernels.
target_compile_options(bench_wbc PRIVATE -Wno-maybe-uninitialized -Wno-array-bounds)
