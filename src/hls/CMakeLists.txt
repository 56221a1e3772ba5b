# The hierarchical least-squares active-set solver (Eigen only).
# The solver's parts (docs/hls.md, "Implementation") share the private headers in detail/.
add_library(poise_hls problem.cpp solver.cpp active_set.cpp blocks.cpp frame.cpp damped_qr.cpp
                      rows.cpp)
target_include_directories(poise_hls PUBLIC ${CMAKE_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poise_hls PUBLIC Eigen3::Eigen PRIVATE poise_warnings)
# GCC 12 reports false "maybe-uninitialized" inside its own AVX-512 intrinsics when Eigen
# vectorises with -march=native; keep it a warning, not an error.
target_compile_options(poise_hls PRIVATE -Wno-error=maybe-uninitialized -Wno-maybe-uninitialized)
add_subdirectory(io)
# The parts call each other in the inner loops (a row load, a rotation, a row move per update):
# link-time optimization lets them inline across the files as they did within one.
include(CheckIPOSupported)
check_ipo_supported(RESULT poise_hls_ipo OUTPUT poise_hls_ipo_output LANGUAGES CXX)
if(poise_hls_ipo AND NOT POISE_SANITIZE AND NOT POISE_FUZZ)
  set_property(TARGET poise_hls PROPERTY INTERPROCEDURAL_OPTIMIZATION ON)
endif()
