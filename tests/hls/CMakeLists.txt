# Solver tests: the main executable poise_hls_tests (`make test-sanitize` also runs it under
# ASan+UBSan), and the allocation-counting test in its own binary
# (tests/common/allocation_counter.hpp).
add_executable(poise_hls_tests test_solver.cpp test_problem.cpp)
target_link_libraries(poise_hls_tests PRIVATE poise_hls poise_warnings GTest::gtest_main)
target_compile_options(poise_hls_tests PRIVATE -Wno-error=maybe-uninitialized -Wno-maybe-uninitialized)
gtest_discover_tests(poise_hls_tests PROPERTIES LABELS hls)

# Exactness: recorded controller ticks (fixtures/), the controller-realistic family, the
# certificate, damping (docs/hls.md, "Exactness").
add_executable(poise_hls_exactness_tests test_exactness.cpp)
target_link_libraries(poise_hls_exactness_tests PRIVATE poise_hls_io poise_warnings GTest::gtest_main)
target_compile_options(poise_hls_exactness_tests PRIVATE -Wno-error=maybe-uninitialized
                                                         -Wno-maybe-uninitialized)
target_compile_definitions(poise_hls_exactness_tests
                           PRIVATE POISE_HLS_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
gtest_discover_tests(poise_hls_exactness_tests PROPERTIES LABELS hls)

# --- hls_io: problem files and `poise solve` (owner: hls_io helper; keep this block) ---
add_executable(poise_hls_io_tests test_io_json.cpp test_io_lexls.cpp test_io_common.cpp)
target_link_libraries(poise_hls_io_tests PRIVATE poise_hls_io poise_warnings GTest::gtest_main)
# Same GCC 12 false positive inside Eigen's AVX-512 code as poise_hls_tests.
target_compile_options(poise_hls_io_tests PRIVATE -Wno-error=maybe-uninitialized
                                                  -Wno-maybe-uninitialized)
target_compile_definitions(poise_hls_io_tests
                           PRIVATE POISE_EXAMPLES_DIR="${CMAKE_SOURCE_DIR}/examples")
gtest_discover_tests(poise_hls_io_tests PROPERTIES LABELS hls)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME poise_solve_cli
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_io_cli.py
                 $<TARGET_FILE:poise> ${CMAKE_SOURCE_DIR}/examples)
set_tests_properties(poise_solve_cli PROPERTIES LABELS hls)
# --- end hls_io ---
add_executable(poise_hls_alloc_tests test_allocations.cpp)
target_link_libraries(poise_hls_alloc_tests PRIVATE poise_test_allocation_counter poise_hls
                                                    poise_warnings GTest::gtest_main)
target_compile_options(poise_hls_alloc_tests PRIVATE -Wno-error=maybe-uninitialized -Wno-maybe-uninitialized)
gtest_discover_tests(poise_hls_alloc_tests PROPERTIES LABELS hls)
