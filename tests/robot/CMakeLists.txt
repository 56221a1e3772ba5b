find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The TALOS-like robot as MJCF, written by its generator from the same data as the shipped URDF
# (test_urdf.cpp compares the two models); generated here, not stored in the repository.
set(_taloslike_mjcf ${CMAKE_CURRENT_BINARY_DIR}/taloslike_mjcf/taloslike.xml)
add_custom_command(OUTPUT ${_taloslike_mjcf}
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/taloslike_mjcf
                   COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/models/taloslike/generate.py
                           --mjcf > ${_taloslike_mjcf}
                   DEPENDS ${CMAKE_SOURCE_DIR}/models/taloslike/generate.py
                           ${CMAKE_SOURCE_DIR}/models/humanoid_mjcf.py
                   COMMENT "Generating the TALOS-like robot's MJCF (models/taloslike/generate.py --mjcf)")
add_custom_target(poise_taloslike_mjcf DEPENDS ${_taloslike_mjcf})

add_executable(poise_robot_tests test_robot.cpp test_description.cpp test_urdf.cpp)
target_link_libraries(poise_robot_tests PRIVATE poise_robot poise_walk poise_warnings
                      GTest::gtest_main)
add_dependencies(poise_robot_tests poise_taloslike_mjcf)
target_compile_definitions(poise_robot_tests PRIVATE
  POISE_TALOSLIKE_DESCRIPTION="${CMAKE_SOURCE_DIR}/models/taloslike/robot.yaml"
  POISE_TALOSLIKE_MJCF="${_taloslike_mjcf}")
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
  # The URDF robot: `poise info` reports it.
  add_test(NAME poise_info_taloslike_urdf
           COMMAND poise info ${CMAKE_SOURCE_DIR}/models/taloslike/robot.yaml)
  set_tests_properties(poise_info_taloslike_urdf PROPERTIES LABELS robot
                       PASS_REGULAR_EXPRESSION "taloslike.urdf")
  # --check finds nothing to fix (exit 0) on the MJCF robot and on the URDF one.
  foreach(robot IN ITEMS hrp2like taloslike)
    add_test(NAME poise_info_check_${robot}
             COMMAND poise info --check ${CMAKE_SOURCE_DIR}/models/${robot}/robot.yaml)
    set_tests_properties(poise_info_check_${robot} PROPERTIES LABELS robot)
  endforeach()
endif()

# The shipped models are what their generators write (models/<robot>/generate.py, with the
# shared writer models/humanoid_mjcf.py): an edit of one without the other fails here. The
# TALOS-like robot ships a URDF and the description that completes it, both generated.
foreach(robot IN ITEMS hrp2like icublike)
  add_test(NAME model_generated_${robot}
           COMMAND sh -c "\"$0\" \"$1\" | cmp - \"$2\""
                   ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/models/${robot}/generate.py
                   ${CMAKE_SOURCE_DIR}/models/${robot}/${robot}.xml)
  set_tests_properties(model_generated_${robot} PROPERTIES LABELS robot)
endforeach()
add_test(NAME model_generated_taloslike
         COMMAND sh -c "\"$0\" \"$1\" | cmp - \"$2\" && \"$0\" \"$1\" --description | cmp - \"$3\""
                 ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/models/taloslike/generate.py
                 ${CMAKE_SOURCE_DIR}/models/taloslike/taloslike.urdf
                 ${CMAKE_SOURCE_DIR}/models/taloslike/robot.yaml)
set_tests_properties(model_generated_taloslike PROPERTIES LABELS robot)

# Hot paths allocate nothing (tests/common/allocation_counter.hpp): its own executable.
if(TARGET poise_sim)
  add_executable(poise_robot_nomalloc_tests test_no_malloc.cpp)
  target_link_libraries(poise_robot_nomalloc_tests PRIVATE poise_robot poise_sim
                        poise_test_allocation_counter poise_warnings GTest::gtest_main)
  target_compile_options(poise_robot_nomalloc_tests PRIVATE -Wno-maybe-uninitialized)
  gtest_discover_tests(poise_robot_nomalloc_tests PROPERTIES LABELS robot)
endif()
