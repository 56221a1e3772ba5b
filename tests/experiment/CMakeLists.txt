# GCC 12 reports false "maybe-uninitialized" inside its AVX-512 intrinsics when Eigen vectorises
# with -march=native (as in src/hls); keep it a warning.
set(_poise_experiment_no_false_warnings -Wno-error=maybe-uninitialized -Wno-maybe-uninitialized)

# A test executable of the experiment module: SOURCES linked with poise_experiment (and LIBS),
# the project's scenarios at POISE_SCENARIOS_DIR (scenario_runs.hpp).
function(poise_experiment_test target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE poise_experiment ${ARG_LIBS} poise_warnings
                                          GTest::gtest_main)
  target_compile_options(${target} PRIVATE ${_poise_experiment_no_false_warnings})
  target_compile_definitions(${target} PRIVATE POISE_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios")
endfunction()

# Summary metrics on synthetic logs (fast, label experiment).
poise_experiment_test(poise_experiment_tests SOURCES test_metrics.cpp test_pushmap.cpp)
gtest_discover_tests(poise_experiment_tests PROPERTIES LABELS experiment)

# Closed-loop acceptance tests on the real scenarios (label closedloop). One ctest entry per
# simulation mode, so each scenario runs once per mode and its result is shared by the tests.
if(TARGET poise_sim AND TARGET poise_wbc AND TARGET poise_hls_io)
  poise_experiment_test(poise_experiment_closedloop_tests SOURCES test_closedloop.cpp)
  # Fast: controller keys onto the configuration; a 0.1 s run writing its folder and problems.
  poise_experiment_test(poise_experiment_runner_tests SOURCES test_runner.cpp test_soak.cpp
                        LIBS poise_hls_io)
  gtest_discover_tests(poise_experiment_runner_tests PROPERTIES LABELS experiment)

  # Cold = warm = reference on a short recorded run of Test 2 with a push (label hls).
  poise_experiment_test(poise_experiment_solver_replay_tests SOURCES test_solver_replay.cpp
                        LIBS poise_hls_io)
  target_include_directories(poise_experiment_solver_replay_tests
                             PRIVATE ${CMAKE_SOURCE_DIR}/tests/hls)
  add_test(NAME hls_solver_replay COMMAND poise_experiment_solver_replay_tests)
  set_tests_properties(hls_solver_replay PROPERTIES LABELS "hls;experiment" TIMEOUT 600)

  # Test 2 off the nominal model (scenarios/robust/), physics; label robust.
  poise_experiment_test(poise_experiment_robust_tests SOURCES test_robust.cpp)
  add_test(NAME robust_test2 COMMAND poise_experiment_robust_tests)
  set_tests_properties(robust_test2 PROPERTIES LABELS "experiment;closedloop;robust" TIMEOUT 900)

  # Controller faults: NaN state, unreachable or infinite targets, a 500 N*s push, a model
  # without sole sites (label experiment).
  poise_experiment_test(poise_experiment_fault_tests SOURCES test_faults.cpp)
  gtest_discover_tests(poise_experiment_fault_tests PROPERTIES LABELS experiment)

  # The soak run, shortened (make soak runs the full 120 s): random targets and pushes, no fall,
  # no fallback tick, finite torques (`poise soak` exits 1 otherwise). Without a solve budget, so
  # that the result does not depend on the machine: a stall of the test machine (14 ms of thread
  # CPU time on one tick, seen in CI) made a budget tick and its fallback. The budget has tests
  # of its own (SolverBudget.*, ShortRun.ATinySolveBudgetStopsSolvesAndTheControllerGoesOn).
  if(TARGET poise)
    add_test(NAME soak_short COMMAND poise soak --duration 40 --seed 1 --no-plots
                                     --solve-budget-ms 0 --out ${CMAKE_BINARY_DIR}/soak_short)
    set_tests_properties(soak_short PROPERTIES LABELS "experiment;closedloop;soak" TIMEOUT 300)
    # A negative or too long --seed is an error naming the option, not a seed wrapped or saturated
    # to 2^64 - 1.
    add_test(NAME poise_run_negative_seed
             COMMAND poise run ${CMAKE_SOURCE_DIR}/scenarios/robust/sensor_noise.yaml --seed -1
                     --duration 0.01 --summary-only --out ${CMAKE_BINARY_DIR}/negative_seed)
    add_test(NAME poise_soak_negative_seed
             COMMAND poise soak --seed -3 --duration 0.01 --no-plots
                     --out ${CMAKE_BINARY_DIR}/negative_seed_soak)
    add_test(NAME poise_run_seed_overflow
             COMMAND poise run ${CMAKE_SOURCE_DIR}/scenarios/robust/sensor_noise.yaml
                     --seed 99999999999999999999 --duration 0.01 --summary-only
                     --out ${CMAKE_BINARY_DIR}/negative_seed)
    set_tests_properties(poise_run_negative_seed poise_soak_negative_seed poise_run_seed_overflow
                         PROPERTIES LABELS experiment PASS_REGULAR_EXPRESSION
                                    "--seed: expected a non-negative integer.*got .(-[13]|9+).")
  endif()

  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  # `poise pushmap` end to end on a tiny grid (2 short ideal runs): map.json, table, heat maps,
  # --emit-jobs then --collect.
  if(TARGET poise)
    add_test(NAME poise_pushmap_cli
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_pushmap_cli.py
                     $<TARGET_FILE:poise> ${CMAKE_SOURCE_DIR}/scenarios)
    set_tests_properties(poise_pushmap_cli PROPERTIES LABELS experiment TIMEOUT 300)
  endif()

  # Walking anywhere: the turning scenarios (label closedloop), one ctest entry per mode.
  poise_experiment_test(poise_experiment_turning_tests SOURCES test_turning.cpp)

  # The other shipped robots: Tests 1 and 2 scaled to each (label closedloop), per mode.
  poise_experiment_test(poise_experiment_robots_tests SOURCES test_robots.cpp)

  foreach(mode IN ITEMS Physics Ideal)
    string(TOLOWER ${mode} mode_lower)
    add_test(NAME robots_${mode_lower}
             COMMAND poise_experiment_robots_tests --gtest_filter=${mode}/*:${mode}.*)
    set_tests_properties(robots_${mode_lower} PROPERTIES LABELS "experiment;closedloop"
                                                         TIMEOUT 600)
    add_test(NAME turning_${mode_lower}
             COMMAND poise_experiment_turning_tests --gtest_filter=${mode}/*)
    set_tests_properties(turning_${mode_lower} PROPERTIES LABELS "experiment;closedloop"
                                                          TIMEOUT 600)
    add_test(NAME closedloop_${mode_lower}
             COMMAND poise_experiment_closedloop_tests --gtest_filter=${mode}/*)
    set_tests_properties(closedloop_${mode_lower} PROPERTIES LABELS "experiment;closedloop"
                                                             TIMEOUT 600)
  endforeach()
endif()
