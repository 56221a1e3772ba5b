# Reading YAML values with errors that name the file, the line, the field and what was expected:
# the one copy of these helpers for the robot description reader and the scenario reader (siblings
# that cannot use each other). yaml-cpp is public: the header takes YAML::Node.
add_library(poise_yaml reader.cpp utf8.cpp)
target_include_directories(poise_yaml PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_yaml PUBLIC yaml-cpp PRIVATE poise_warnings)
