# cmake -DSOURCE_DIR=.. -P no_conflict_markers.cmake
# Fails naming file and line when a merge left conflict markers in a tracked source or doc file.
cmake_minimum_required(VERSION 3.22)

set(patterns "")
foreach(dir IN ITEMS apps bench cmake docs examples include models python scenarios scripts src
                     tests tools .ci)
  list(APPEND patterns ${SOURCE_DIR}/${dir}/*)
endforeach()
file(GLOB_RECURSE files LIST_DIRECTORIES false ${patterns})
file(GLOB top_level LIST_DIRECTORIES false ${SOURCE_DIR}/*)
list(APPEND files ${top_level})
list(FILTER files INCLUDE REGEX
     "(\\.(md|cpp|hpp|h|txt|cmake|in|py|yaml|yml|json|xml|sh)|/Makefile|/run|/install-deps)$")

set(found "")
foreach(file IN LISTS files)
  file(STRINGS ${file} lines REGEX "^(<<<<<<<|>>>>>>>)( |$)")
  foreach(line IN LISTS lines)
    file(RELATIVE_PATH name ${SOURCE_DIR} ${file})
    string(APPEND found "\n  ${name}: ${line}")
  endforeach()
endforeach()
if(found)
  message(FATAL_ERROR "merge conflict markers left in:${found}")
endif()
list(LENGTH files count)
message(STATUS "no conflict markers in ${count} files")
