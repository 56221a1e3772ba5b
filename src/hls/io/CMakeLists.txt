# Problem files: JSON and the LexLS text format (docs/hls-files.md).
add_library(poise_hls_io common.cpp json_format.cpp lexls_format.cpp)
target_include_directories(poise_hls_io PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_hls_io PUBLIC poise_hls nlohmann_json::nlohmann_json PRIVATE poise_warnings)
# GCC 12 reports false "maybe-uninitialized" inside Eigen's AVX-512 code (as in poise_hls).
target_compile_options(poise_hls_io PRIVATE -Wno-error=maybe-uninitialized -Wno-maybe-uninitialized)
