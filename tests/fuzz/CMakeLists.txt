# Fuzz targets for the three readers: scenario YAML, JSON problem, LexLS text problem.
#   -DPOISE_FUZZ=ON with clang (make fuzz): fuzz_<reader> linked with libFuzzer, ASan and UBSan.
#   Otherwise: fuzz_<reader>_replay runs the target once over the seed corpus and the regression
#   files (ctest fuzz_replay_<reader>, in `make test`; sanitized, `make fuzz` runs the same files).
set(_poise_fuzz_libraries scenario=poise_scenario json=poise_hls_io lexls=poise_hls_io)
foreach(entry IN LISTS _poise_fuzz_libraries)
  string(REPLACE "=" ";" pair ${entry})
  list(GET pair 0 reader)
  list(GET pair 1 library)
  if(POISE_FUZZ)
    set(target fuzz_${reader})
    add_executable(${target} fuzz_${reader}.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target fuzz_${reader}_replay)
    add_executable(${target} fuzz_${reader}.cpp replay_main.cpp)
    add_test(NAME fuzz_replay_${reader}
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${reader}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${reader})
    set_tests_properties(fuzz_replay_${reader} PROPERTIES LABELS fuzz)
  endif()
  target_link_libraries(${target} PRIVATE ${library} poise_warnings)
  # GCC 12 reports false "maybe-uninitialized" inside Eigen's AVX-512 code (as in poise_hls_io).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
endforeach()
