add_executable(poise_robot_tests test_robot.cpp test_description.cpp)
target_link_libraries(poise_robot_tests PRIVATE poise_robot poise_walk poise_warnings
                      GTest::gtest_main)
# GCC 12 + Eigen's AVX-512 reductions (-march=native): false "may be used uninitialized" inside
# Eigen's packet code; not our code.
target_compile_options(poise_robot_tests PRIVATE -Wno-maybe-uninitialized)
gtest_discover_tests(poise_robot_tests PROPERTIES LABELS robot)

if(TARGET poise)
  add_test(NAME poise_info_hrp2like
           COMMAND poise info ${CMAKE_SOURCE_DIR}/models/hrp2like/hrp2like.xml)
  set_tests_properties(poise_info_hrp2like PROPERTIES LABELS robot
                       PASS_REGULAR_EXPRESSION "\"height\"")
  # The description as resolved, and --check on the shipped robot (exit 0: nothing found).
  add_test(NAME poise_info_description
           COMMAND poise info ${CMAKE_SOURCE_DIR}/models/hrp2like/robot.yaml)
  set_tests_properties(poise_info_description PROPERTIES LABELS robot
                       PASS_REGULAR_EXPRESSION "\"from_model\"")
  add_test(NAME poise_info_check_hrp2like
           COMMAND poise info --check ${CMAKE_SOURCE_DIR}/models/hrp2like/robot.yaml)
  set_tests_properties(poise_info_check_hrp2like PROPERTIES LABELS robot)
endif()

# The shipped models are what their generators write (models/<robot>/generate.py, with the
# shared writer models/humanoid_mjcf.py): an edit of one without the other fails here.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(robot IN ITEMS hrp2like taloslike icublike)
  add_test(NAME model_generated_${robot}
           COMMAND sh -c "\"$0\" \"$1\" | cmp - \"$2\""
                   ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/models/${robot}/generate.py
                   ${CMAKE_SOURCE_DIR}/models/${robot}/${robot}.xml)
  set_tests_properties(model_generated_${robot} PROPERTIES LABELS robot)
endforeach()

# Hot paths allocate nothing (tests/common/allocation_counter.hpp): its own executable.
if(TARGET poise_sim)
  add_executable(poise_robot_nomalloc_tests test_no_malloc.cpp)
  target_link_libraries(poise_robot_nomalloc_tests PRIVATE poise_robot poise_sim
                        poise_test_allocation_counter poise_warnings GTest::gtest_main)
  target_compile_options(poise_robot_nomalloc_tests PRIVATE -Wno-maybe-uninitialized)
  gtest_discover_tests(poise_robot_nomalloc_tests PROPERTIES LABELS robot)
endif()
