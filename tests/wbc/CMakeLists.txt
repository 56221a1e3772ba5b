# GCC 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels under -march=native.
set(POISE_WBC_TEST_OPTIONS -Wno-maybe-uninitialized)

# Tuning probe: the ideal closed loop with a printed trace (not a test).
add_executable(wbc_probe probe.cpp)
target_link_libraries(wbc_probe PRIVATE poise_wbc poise_warnings)
target_compile_options(wbc_probe PRIVATE ${POISE_WBC_TEST_OPTIONS})
