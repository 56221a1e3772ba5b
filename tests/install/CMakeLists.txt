# The installed package as a new user meets it: install this build (no rebuild), move the tree,
# then the moved `poise` (info, and run with its plots), a separate CMake project
# (examples/consumer), each Poise::<module> alone (tests/install/each_module), the version file,
# the Python module and examples/python/reach.py on it.
add_test(NAME install.consumer
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DVERSION=${PROJECT_VERSION}
                 -DPYTHON=${POISE_PYTHON_FOR_TESTS}
                 -DPYTHON_INSTALL_DIR=${POISE_PYTHON_INSTALL_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS install TIMEOUT 600)
