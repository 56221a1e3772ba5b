# Checks on the repository's own files (no build needed).
add_test(NAME repo.no_conflict_markers
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/no_conflict_markers.cmake)
set_tests_properties(repo.no_conflict_markers PROPERTIES LABELS repo)
