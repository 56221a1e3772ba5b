# The controller: variable layout, the task registry and the task types, the hierarchy as data,
# the estimators, the gait component, the controller itself.
#
# Task types: every src/wbc/tasks/<name>.cpp defines poise::wbc::tasks::register_<name>(). The
# list of those functions is generated here from the folder (a new file is picked up at the next
# build) into builtin_tasks.cpp, which TaskRegistry::global() calls. So each registration is
# referenced code: static linking cannot drop it, unlike a self-registering static object in an
# object file nobody references. docs/extending.md.
file(GLOB POISE_WBC_TASK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tasks/*.cpp)
list(SORT POISE_WBC_TASK_SOURCES)
set(POISE_WBC_TASK_DECLARATIONS "")
set(POISE_WBC_TASK_CALLS "")
foreach(source IN LISTS POISE_WBC_TASK_SOURCES)
  get_filename_component(task ${source} NAME_WE)
  string(MAKE_C_IDENTIFIER "${task}" identifier)
  if(NOT identifier STREQUAL task)
    message(FATAL_ERROR "src/wbc/tasks/${task}.cpp: a task file's name must be a C identifier "
                        "(it names the function register_${task})")
  endif()
  string(APPEND POISE_WBC_TASK_DECLARATIONS "void register_${task}(TaskRegistry& registry);\n")
  string(APPEND POISE_WBC_TASK_CALLS "  tasks::register_${task}(registry);\n")
endforeach()
configure_file(builtin_tasks.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_tasks.cpp @ONLY)

add_library(poise_wbc
  layout.cpp
  reference.cpp
  params.cpp
  task.cpp
  registry.cpp
  hierarchy.cpp
  estimators.cpp
  gait_driver.cpp
  controller.cpp
  ${POISE_WBC_TASK_SOURCES}
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_tasks.cpp)
target_include_directories(poise_wbc PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(poise_wbc PUBLIC poise_hls poise_walk poise_robot Eigen3::Eigen
                                       nlohmann_json::nlohmann_json PRIVATE poise_warnings)
# GCC 12 reports false -Wmaybe-uninitialized and -Warray-bounds inside Eigen's AVX-512 kernels under -march=native.
target_compile_options(poise_wbc PRIVATE -Wno-maybe-uninitialized -Wno-array-bounds)
