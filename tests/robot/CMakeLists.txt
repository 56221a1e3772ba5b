add_executable(poise_robot_tests test_robot.cpp)
target_link_libraries(poise_robot_tests PRIVATE poise_robot poise_warnings GTest::gtest_main)
# GCC 12 + Eigen's AVX-512 reductions (-march=native): false "may be used uninitialized" inside
# Eigen's packet code; not our code.
target_compile_options(poise_robot_tests PRIVATE -Wno-maybe-uninitialized)
gtest_discover_tests(poise_robot_tests PROPERTIES LABELS robot)

if(TARGET poise)
  add_test(NAME poise_info_hrp2like
           COMMAND poise info ${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml)
  set_tests_properties(poise_info_hrp2like PROPERTIES LABELS robot
                       PASS_REGULAR_EXPRESSION "\"height\"")
endif()

# Hot paths allocate nothing: robot and sim sources rebuilt with Eigen's runtime malloc guard.
if(TARGET poise_sim)
  add_executable(poise_robot_nomalloc_tests test_no_malloc.cpp
                 ${CMAKE_SOURCE_DIR}/src/robot/model.cpp ${CMAKE_SOURCE_DIR}/src/robot/data.cpp
                 ${CMAKE_SOURCE_DIR}/src/sim/simulator.cpp
                 ${CMAKE_SOURCE_DIR}/src/sim/model_errors.cpp
                 ${CMAKE_SOURCE_DIR}/src/sim/disturbances.cpp ${CMAKE_SOURCE_DIR}/src/sim/random.cpp)
  target_include_directories(poise_robot_nomalloc_tests PRIVATE ${CMAKE_SOURCE_DIR}/include)
  target_compile_definitions(poise_robot_nomalloc_tests PRIVATE
    POISE_HRP2LIKE_MODEL="${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml")
  target_compile_options(poise_robot_nomalloc_tests PRIVATE
    -include ${CMAKE_CURRENT_SOURCE_DIR}/no_malloc_guard.hpp -Wno-maybe-uninitialized)
  target_link_libraries(poise_robot_nomalloc_tests PRIVATE Eigen3::Eigen mujoco::mujoco
                        poise_warnings GTest::gtest_main)
  gtest_discover_tests(poise_robot_nomalloc_tests PROPERTIES LABELS robot)
endif()
