add_library(poise_robot model.cpp data.cpp)
target_include_directories(poise_robot PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_robot PUBLIC Eigen3::Eigen mujoco::mujoco PRIVATE poise_warnings)
target_compile_definitions(poise_robot PUBLIC
  POISE_HRP2LIKE_MODEL="${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml")
