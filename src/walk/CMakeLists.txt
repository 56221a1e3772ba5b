add_library(poise_walk gait.cpp preview.cpp step_timing.cpp)
target_include_directories(poise_walk PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_walk PUBLIC Eigen3::Eigen PRIVATE poise_warnings)
