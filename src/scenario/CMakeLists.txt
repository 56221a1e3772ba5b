# Scenario files: YAML -> plain structs (no dependency on the controller or the simulator; task
# parameters stay JSON values for the experiment module to check against the task registry).
add_library(poise_scenario scenario.cpp controller_section.cpp simulation_section.cpp to_yaml.cpp)
target_include_directories(poise_scenario PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_scenario PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE poise_yaml yaml-cpp poise_warnings)
# GCC 12 reports a false -Wrestrict inside std::string's operator+ ("[" + text + "]") once
# inlined; not our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(poise_scenario PRIVATE -Wno-restrict)
endif()
