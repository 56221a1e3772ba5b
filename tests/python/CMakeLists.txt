# The Python module's tests (pytest), against the module in this build tree.
if(TARGET poise_python)
  add_test(NAME python.pytest
           COMMAND ${CMAKE_COMMAND} -E env --unset=POISE_DATA_DIR
                   PYTHONPATH=${CMAKE_BINARY_DIR}/${POISE_PYTHON_INSTALL_DIR}
                   POISE_EXECUTABLE=$<TARGET_FILE:poise> POISE_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                   ${POISE_PYTHON_FOR_TESTS} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 600)
endif()

# examples/python/reach.py keeps working: Test 1 shortened to 3 s, its figure written.
if(TARGET poise_python)
  add_test(NAME python.reach_example
           COMMAND ${CMAKE_COMMAND} -E env --unset=POISE_DATA_DIR
                   PYTHONPATH=${CMAKE_BINARY_DIR}/${POISE_PYTHON_INSTALL_DIR}
                   ${POISE_PYTHON_FOR_TESTS} ${PROJECT_SOURCE_DIR}/examples/python/reach.py
                   --duration 3 --out ${CMAKE_CURRENT_BINARY_DIR}/reach_hand_path.png)
  set_tests_properties(python.reach_example PROPERTIES LABELS python
                       PASS_REGULAR_EXPRESSION "reach: 600 ticks, [0-9]+ steps.*fell: False")
endif()
