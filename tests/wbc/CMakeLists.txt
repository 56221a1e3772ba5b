# GCC 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels under -march=native.
set(POISE_WBC_TEST_OPTIONS -Wno-maybe-uninitialized -Wno-array-bounds)

# The closed loops of these tests run on the simulator's ideal integration (poise_sim).
add_executable(poise_wbc_tests test_tasks.cpp test_preview_tasks.cpp test_registry.cpp
                               test_controller.cpp test_estimators.cpp test_gait_driver.cpp)
target_link_libraries(poise_wbc_tests PRIVATE poise_wbc poise_sim poise_warnings GTest::gtest_main)
target_compile_options(poise_wbc_tests PRIVATE ${POISE_WBC_TEST_OPTIONS})
target_compile_definitions(poise_wbc_tests PRIVATE POISE_WBC_TASKS_DIR="${CMAKE_SOURCE_DIR}/src/wbc/tasks"
                                                   POISE_DOCS_DIR="${CMAKE_SOURCE_DIR}/docs"
                                                   POISE_TALOSLIKE_DESCRIPTION="${CMAKE_SOURCE_DIR}/models/taloslike/robot.yaml"
                                                   POISE_ICUBLIKE_DESCRIPTION="${CMAKE_SOURCE_DIR}/models/icublike/robot.yaml")
gtest_discover_tests(poise_wbc_tests PROPERTIES LABELS wbc DISCOVERY_TIMEOUT 60)

# Counts heap allocations (tests/common/allocation_counter.hpp): its own executable.
add_executable(poise_wbc_alloc_tests test_alloc.cpp)
target_link_libraries(poise_wbc_alloc_tests PRIVATE poise_test_allocation_counter poise_wbc poise_sim
                                                    poise_warnings GTest::gtest_main)
target_compile_options(poise_wbc_alloc_tests PRIVATE ${POISE_WBC_TEST_OPTIONS})
# Symbol names in backtraces: the solver's allocations are counted apart.
target_link_options(poise_wbc_alloc_tests PRIVATE -rdynamic)
gtest_discover_tests(poise_wbc_alloc_tests PROPERTIES LABELS wbc DISCOVERY_TIMEOUT 60)

# The task-type table of docs/wbc.md is what `poise tasks` lists (tools/task-table regenerates it).
if(TARGET poise)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME wbc.task_table
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/task-table $<TARGET_FILE:poise>
                   ${CMAKE_SOURCE_DIR}/docs/wbc.md --check)
  set_tests_properties(wbc.task_table PROPERTIES LABELS wbc)
endif()
