# The Python module `poise` (pybind11): a package folder with __init__.py and the extension
# _poise, which links the module libraries (docs/python.md). The build tree holds the package
# where the install tree does (lib/python3.X/dist-packages/poise), so PYTHONPATH is the same
# relative path in both and the libraries find their data the same way.
#
# Debian's interpreter: its python3-dev headers and python3-numpy match it; another python3 may
# come first in PATH (pyenv, a virtualenv).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the module and the tests")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

set(POISE_PYTHON_INSTALL_DIR
    lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages
    CACHE STRING "Folder for the `poise` package, relative to the install prefix")
set(POISE_PYTHON_INSTALL_DIR ${POISE_PYTHON_INSTALL_DIR} PARENT_SCOPE)
set(POISE_PYTHON_FOR_TESTS ${Python3_EXECUTABLE} PARENT_SCOPE)
set(_package_dir ${CMAKE_BINARY_DIR}/${POISE_PYTHON_INSTALL_DIR}/poise)
file(MAKE_DIRECTORY ${_package_dir})

# NO_EXTRAS: no link-time optimisation of the bindings (they only forward to the libraries) to
# keep the build short.
pybind11_add_module(poise_python NO_EXTRAS src/module.cpp src/hls.cpp src/experiment.cpp
                                             src/control.cpp)
set_target_properties(poise_python PROPERTIES OUTPUT_NAME _poise
                                              LIBRARY_OUTPUT_DIRECTORY ${_package_dir})
target_link_libraries(poise_python PRIVATE Poise::hls Poise::hls_io Poise::robot
                                           Poise::scenario Poise::sim Poise::experiment
                                           poise_warnings)
# The bindings are glue, not hot code: -O1 compiles pybind11's templates much faster.
target_compile_options(poise_python PRIVATE -O1 -Wno-maybe-uninitialized)
file(RELATIVE_PATH _module_to_lib /${POISE_PYTHON_INSTALL_DIR}/poise /${CMAKE_INSTALL_LIBDIR})
set_target_properties(poise_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_module_to_lib}")

set(_python_sources __init__.py)
foreach(file IN LISTS _python_sources)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/poise/${file} ${_package_dir}/${file} SYMBOLIC)
  install(FILES poise/${file} DESTINATION ${POISE_PYTHON_INSTALL_DIR}/poise)
endforeach()
install(TARGETS poise_python LIBRARY DESTINATION ${POISE_PYTHON_INSTALL_DIR}/poise)
