add_library(poise_wbc layout.cpp units.cpp controller.cpp)
target_include_directories(poise_wbc PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_wbc PUBLIC poise_hls poise_walk poise_robot Eigen3::Eigen PRIVATE poise_warnings)
# GCC 12 reports false -Wmaybe-uninitialized and -Warray-bounds inside Eigen's AVX-512 kernels under -march=native.
target_compile_options(poise_wbc PRIVATE -Wno-maybe-uninitialized -Wno-array-bounds)
