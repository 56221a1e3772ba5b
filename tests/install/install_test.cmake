# cmake -DBUILD_DIR=.. -DSOURCE_DIR=.. -DWORK_DIR=.. -DCXX_COMPILER=.. -DVERSION=<Poise's>
#       [-DPYTHON=.. -DPYTHON_INSTALL_DIR=..]
#       -P install_test.cmake
# Fails (FATAL_ERROR) at the first step that does not do what a user of the installed tree needs.
cmake_minimum_required(VERSION 3.22)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${what} failed (${status}):\n${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(staged ${WORK_DIR}/staged)
set(prefix ${WORK_DIR}/prefix)
# Nothing may lead the installed code back to this tree: no data override, no build libraries.
set(clean_env ${CMAKE_COMMAND} -E env --unset=POISE_DATA_DIR --unset=LD_LIBRARY_PATH
              --unset=PYTHONPATH)

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${staged})
# Relocatable: the tree works after a move.
file(RENAME ${staged} ${prefix})

# No path of the source (or build) tree in any installed file.
file(GLOB_RECURSE installed LIST_DIRECTORIES false ${prefix}/*)
foreach(file IN LISTS installed)
  file(STRINGS ${file} hits REGEX "${SOURCE_DIR}")
  if(hits)
    list(GET hits 0 hit)
    message(FATAL_ERROR "${file} names the source tree: ${hit}")
  endif()
endforeach()

# The moved `poise` finds the moved model.
run("installed poise info" ${clean_env} ${prefix}/bin/poise info)
string(FIND "${run_output}" "\"model\": \"${prefix}/share/poise/models/hrp2like/hrp2like.xml\""
       found)
if(found EQUAL -1)
  message(FATAL_ERROR "installed `poise info` did not use ${prefix}'s model:\n${run_output}")
endif()

# The moved `poise run` on an installed scenario, its plots by the installed plot script
# (poise run only warns when the script is missing, so the figures are checked).
set(run_dir ${WORK_DIR}/reach_run)
run("installed poise run" ${clean_env} ${prefix}/bin/poise run
    ${prefix}/share/poise/scenarios/reach.yaml --duration 1 --out ${run_dir})
foreach(file IN ITEMS summary.json log.csv top_view.png x_y_time.png solver.png)
  if(NOT EXISTS ${run_dir}/${file})
    message(FATAL_ERROR "installed `poise run` wrote no ${run_dir}/${file}:\n${run_output}")
  endif()
endforeach()

# A separate project against the package.
set(consumer ${WORK_DIR}/consumer)
run("configuring examples/consumer"
    ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/consumer -B ${consumer}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
run("building examples/consumer" ${CMAKE_COMMAND} --build ${consumer})
run("running examples/consumer" ${clean_env} ${consumer}/poise_consumer)
message(STATUS "${run_output}")
string(FIND "${run_output}" "data folder: ${prefix}/share/poise" found)
if(found EQUAL -1)
  message(FATAL_ERROR "the consumer did not use ${prefix}'s data:\n${run_output}")
endif()

# Each exported Poise::<module> on its own: all its headers compile and it loads.
string(REGEX MATCH "^([0-9]+)\\.([0-9]+)" same_minor "${VERSION}")
math(EXPR next_minor "${CMAKE_MATCH_2} + 1")
set(next_minor "${CMAKE_MATCH_1}.${next_minor}")
set(each ${WORK_DIR}/each_module)
run("configuring tests/install/each_module"
    ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR}/each_module -B ${each}
    -DCMAKE_PREFIX_PATH=${prefix} -DPOISE_INCLUDE_DIR=${prefix}/include
    -DPOISE_VERSION_REQUEST=${same_minor} -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
# One job: ctest runs other tests beside this one.
run("building tests/install/each_module" ${CMAKE_COMMAND} --build ${each})
file(READ ${each}/modules.txt modules)
string(REPLACE " " ";" modules "${modules}")
foreach(module IN ITEMS hls hls_io walk yaml robot sim scenario wbc experiment render)
  if(NOT module IN_LIST modules)
    message(FATAL_ERROR "the package exports no Poise::${module} (Poise_MODULES: ${modules})")
  endif()
endforeach()
foreach(module IN LISTS modules)
  run("running uses_${module} (Poise::${module} alone)" ${clean_env} ${each}/uses_${module})
endforeach()
message(STATUS "each of Poise::{${modules}} builds and loads on its own")

# The version file (SameMinorVersion): a request for the next minor version is refused.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR}/each_module
                        -B ${WORK_DIR}/wrong_version -DCMAKE_PREFIX_PATH=${prefix}
                        -DPOISE_INCLUDE_DIR=${prefix}/include -DPOISE_VERSION_REQUEST=${next_minor}
                        -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
                RESULT_VARIABLE status OUTPUT_QUIET ERROR_VARIABLE err)
string(REPLACE "." "\\." version_pattern "${VERSION}")
if(status EQUAL 0 OR NOT err MATCHES "PoiseConfig.cmake, version: ${version_pattern}")
  message(FATAL_ERROR "find_package(Poise ${next_minor}) accepted the ${VERSION} package (or "
                      "failed otherwise):\n${err}")
endif()

# The Python module from the installed tree (no ';' in the code: run() gets it as a list).
if(PYTHON)
  run("importing the installed Python module"
      ${clean_env} PYTHONPATH=${prefix}/${PYTHON_INSTALL_DIR} ${PYTHON} -c
      "import poise\nassert poise.__file__.startswith('${prefix}/'), poise.__file__\nprint(poise.data_dir())")
  string(STRIP "${run_output}" data_dir)
  if(NOT data_dir STREQUAL "${prefix}/share/poise")
    message(FATAL_ERROR "the installed Python module found its data in '${data_dir}'")
  endif()
  # examples/python/reach.py on the installed module: Test 1 shortened to 1 s, its figure.
  set(figure ${WORK_DIR}/reach_hand_path.png)
  run("examples/python/reach.py on the installed module"
      ${clean_env} PYTHONPATH=${prefix}/${PYTHON_INSTALL_DIR} ${PYTHON}
      ${SOURCE_DIR}/examples/python/reach.py --duration 1 --out ${figure})
  message(STATUS "${run_output}")
  if(NOT run_output MATCHES "reach: 200 ticks, .*fell: False" OR NOT EXISTS ${figure})
    message(FATAL_ERROR "reach.py on the installed module: expected 200 ticks, no fall and "
                        "${figure}, got:\n${run_output}")
  endif()
endif()
