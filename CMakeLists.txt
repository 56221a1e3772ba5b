cmake_minimum_required(VERSION 3.22)
project(poise VERSION 0.1.0 LANGUAGES CXX)

# Poise: whole-body controller with long-term balance constraints (Sherikov et al. 2014).
# One library per module under src/<module>; public headers under include/poise/<module>.
# Dependencies between modules go one way (docs/architecture.md): robot and scenario use yaml;
# wbc uses hls, walk and robot; sim uses robot; experiment uses scenario, wbc, sim and hls_io;
# render only MuJoCo; the poise command uses them all.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
include(cmake/layout.cmake)

option(POISE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(POISE_NATIVE "Optimise for the building machine (-march=native)" ON)
option(POISE_BUILD_TESTS "Build the tests" ON)
option(POISE_BUILD_BENCH "Build the benchmarks" ON)
option(POISE_BUILD_PYTHON "Build the Python module (python/)" ON)
# Fuzzing build (make fuzz): clang with libFuzzer, ASan and UBSan; builds tests/fuzz only.
option(POISE_FUZZ "Build the readers' fuzz targets with libFuzzer (clang)" OFF)

# Warnings are errors for our own code only (interface target linked by every Poise target).
add_library(poise_warnings INTERFACE)
target_compile_options(poise_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror
                                                -Wno-error=deprecated-declarations)
# GCC 12 with -march=native (AVX-512) reports false "may be used uninitialized" inside Eigen.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(poise_warnings INTERFACE -Wno-maybe-uninitialized)
endif()
if(POISE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POISE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(POISE_SANITIZE OFF)
  set(POISE_BUILD_TESTS OFF)
  set(POISE_BUILD_BENCH OFF)
  set(POISE_BUILD_PYTHON OFF)
  # Every object instrumented for coverage and the sanitizers; only the fuzz executables link
  # libFuzzer's main (tests/fuzz/CMakeLists.txt). The GCC-only warning switches elsewhere are
  # unknown to clang.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()
if(POISE_NATIVE AND NOT POISE_SANITIZE AND NOT POISE_FUZZ)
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
# tinyxml2 (libtinyxml2-dev, the XML parser MuJoCo 2.2.2 itself links): reading URDFs and
# completing their MuJoCo import (src/robot/urdf.cpp).
find_package(tinyxml2 REQUIRED)
find_package(Threads REQUIRED)
include(cmake/mujoco.cmake)

# Modules, in dependency order. A module folder that does not exist yet is skipped, so the
# tree builds at every stage of its growth.
set(POISE_MODULES hls walk yaml robot sim scenario wbc experiment render)
foreach(module IN LISTS POISE_MODULES)
  if(EXISTS ${CMAKE_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()

add_subdirectory(apps/poise)
include(cmake/install.cmake)
if(POISE_BUILD_PYTHON AND NOT POISE_SANITIZE)
  add_subdirectory(python)
endif()

if(POISE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests/common)
  foreach(module IN LISTS POISE_MODULES)
    if(EXISTS ${CMAKE_SOURCE_DIR}/tests/${module}/CMakeLists.txt)
      add_subdirectory(tests/${module})
    endif()
  endforeach()
  add_subdirectory(tests/python)
  add_subdirectory(tests/install)
  add_subdirectory(tests/repo)
  # Development programs that are not tests (some use the tests' fixtures): tools/CMakeLists.txt.
  add_subdirectory(tools)
endif()

# The fuzz targets (replay drivers in the regular build, libFuzzer executables with POISE_FUZZ).
if(POISE_BUILD_TESTS OR POISE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(POISE_BUILD_BENCH AND NOT POISE_SANITIZE)
  find_package(benchmark REQUIRED)
  foreach(module IN LISTS POISE_MODULES)
    if(EXISTS ${CMAKE_SOURCE_DIR}/bench/${module}/CMakeLists.txt)
      add_subdirectory(bench/${module})
    endif()
  endforeach()
endif()
