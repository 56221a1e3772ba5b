# Scenario files: YAML -> plain structs (no dependency on the controller or the simulator; task
# parameters stay JSON values for the experiment module to check against the task registry).
add_library(poise_scenario scenario.cpp)
target_include_directories(poise_scenario PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_scenario PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE yaml-cpp poise_warnings)
