cmake_minimum_required(VERSION 3.22)
project(poise VERSION 0.1.0 LANGUAGES CXX)

# Poise: whole-body controller with long-term balance constraints (Sherikov et al. 2014).
# One library per module under src/<module>; public headers under include/poise/<module>.
# Dependencies between modules go one way (docs/architecture.md): wbc uses hls, walk and robot;
# sim uses robot; experiment uses scenario, wbc, sim and hls_io; render only MuJoCo; the poise
# command uses them all.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(POISE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(POISE_NATIVE "Optimise for the building machine (-march=native)" ON)
option(POISE_BUILD_TESTS "Build the tests" ON)
option(POISE_BUILD_BENCH "Build the benchmarks" ON)

# Warnings are errors for our own code only (interface target linked by every Poise target).
add_library(poise_warnings INTERFACE)
target_compile_options(poise_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror
                                                -Wno-error=deprecated-declarations)
# GCC 12 with -march=native (AVX-512) reports false "may be used uninitialized" inside Eigen.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(poise_warnings INTERFACE -Wno-maybe-uninitialized)
endif()
if(POISE_NATIVE AND NOT POISE_SANITIZE)
  add_compile_options(-march=native)
endif()
if(POISE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
include(cmake/mujoco.cmake)

# Modules, in dependency order. A module folder that does not exist yet is skipped, so the
# tree builds at every stage of its growth.
set(POISE_MODULES hls walk robot sim scenario wbc experiment render)
foreach(module IN LISTS POISE_MODULES)
  if(EXISTS ${CMAKE_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()

add_subdirectory(apps/poise)

if(POISE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  foreach(module IN LISTS POISE_MODULES)
    if(EXISTS ${CMAKE_SOURCE_DIR}/tests/${module}/CMakeLists.txt)
      add_subdirectory(tests/${module})
    endif()
  endforeach()
endif()

if(POISE_BUILD_BENCH AND NOT POISE_SANITIZE)
  find_package(benchmark REQUIRED)
  foreach(module IN LISTS POISE_MODULES)
    if(EXISTS ${CMAKE_SOURCE_DIR}/bench/${module}/CMakeLists.txt)
      add_subdirectory(bench/${module})
    endif()
  endforeach()
endif()
