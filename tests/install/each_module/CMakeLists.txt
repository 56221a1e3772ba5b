# Every exported module target on its own, against an installed Poise: for each module in
# Poise_MODULES, a program that includes all of that module's installed headers and links only
# Poise::<module> (so a public header needing a dependency the target does not carry fails to
# compile). Run by tests/install/install_test.cmake:
#   cmake -S . -B B -DCMAKE_PREFIX_PATH=<prefix> -DPOISE_INCLUDE_DIR=<prefix>/include
#         [-DPOISE_VERSION_REQUEST=0.1]
cmake_minimum_required(VERSION 3.22)
project(poise_each_module LANGUAGES CXX)

set(POISE_VERSION_REQUEST "" CACHE STRING "version asked of find_package(Poise)")
find_package(Poise ${POISE_VERSION_REQUEST} REQUIRED)

foreach(module IN LISTS Poise_MODULES)
  # The headers of module m are poise/m/*.hpp, but hls_io's is poise/hls/io.hpp.
  if(module STREQUAL "hls_io")
    set(headers poise/hls/io.hpp)
  else()
    file(GLOB headers RELATIVE ${POISE_INCLUDE_DIR} ${POISE_INCLUDE_DIR}/poise/${module}/*.hpp)
    if(module STREQUAL "hls")
      list(REMOVE_ITEM headers poise/hls/io.hpp)
    endif()
  endif()
  if(NOT headers)
    message(FATAL_ERROR "Poise::${module}: no headers under ${POISE_INCLUDE_DIR}/poise/${module}")
  endif()
  set(text "")
  foreach(header IN LISTS headers)
    string(APPEND text "#include <${header}>\n")
  endforeach()
  string(APPEND text "int main() { return 0; }\n")
  file(WRITE ${CMAKE_BINARY_DIR}/uses_${module}.cpp "${text}")
  add_executable(uses_${module} ${CMAKE_BINARY_DIR}/uses_${module}.cpp)
  target_compile_features(uses_${module} PRIVATE cxx_std_20)
  # --no-as-needed: the library is loaded at run time even though main() calls nothing in it.
  target_link_libraries(uses_${module} PRIVATE Poise::${module} -Wl,--no-as-needed)
endforeach()
string(REPLACE ";" " " _modules "${Poise_MODULES}")
file(WRITE ${CMAKE_BINARY_DIR}/modules.txt "${_modules}")
