add_library(poise_robot model.cpp description.cpp check.cpp data.cpp data_dir.cpp urdf.cpp)
target_include_directories(poise_robot PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_robot PUBLIC Eigen3::Eigen mujoco::mujoco PRIVATE poise_warnings poise_yaml yaml-cpp
                                  tinyxml2::tinyxml2
                                  ${CMAKE_DL_LIBS})
# data_dir.cpp: share/poise relative to the library folder (cmake/layout.cmake).
set_source_files_properties(data_dir.cpp PROPERTIES COMPILE_DEFINITIONS
                            POISE_DATA_FROM_LIBDIR="${POISE_DATA_FROM_LIBDIR}")
# For this tree's tests and benchmarks only (never exported to an installed package).
target_compile_definitions(poise_robot PUBLIC
  $<BUILD_INTERFACE:POISE_HRP2LIKE_MODEL="${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml">)
