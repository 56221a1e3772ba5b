add_library(poise_sim simulator.cpp logger.cpp model_errors.cpp disturbances.cpp random.cpp)
target_include_directories(poise_sim PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_sim PUBLIC poise_robot PRIVATE poise_warnings)
# GCC 12 + Eigen's AVX-512 reductions (-march=native): false "may be used uninitialized" inside
# Eigen's packet code; not our code.
target_compile_options(poise_sim PRIVATE -Wno-maybe-uninitialized)
