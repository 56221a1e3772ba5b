# The closed loop: scenario + simulator + controller, per-tick samples, summary.json, log, plots.
add_library(poise_experiment metrics.cpp)
target_include_directories(poise_experiment PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_experiment PUBLIC poise_scenario nlohmann_json::nlohmann_json
                                       PRIVATE poise_warnings)
