# Render timings: one offscreen frame (with/without shadows), PNG encoding, the mjData copy.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE poise_render poise_warnings benchmark::benchmark)
set(_bench_model ${CMAKE_SOURCE_DIR}/tests/render/box_on_plane.xml)
if(EXISTS ${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml)
  set(_bench_model ${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml)
endif()
target_compile_definitions(bench_render PRIVATE POISE_RENDER_BENCH_MODEL="${_bench_model}")
