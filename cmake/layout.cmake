# The build tree mirrors the install tree: bin/, lib/ and share/poise/ (the model, the scenarios
# and the plot scripts, linked from the source tree). The code finds its data relative to the
# library that holds it (src/robot/data_dir.cpp), so the same lookup works in both trees and no
# source path is compiled into anything that gets installed (docs/library.md).
include(GNUInstallDirs)
foreach(dir IN ITEMS BINDIR LIBDIR DATADIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${dir}}")
    message(FATAL_ERROR "CMAKE_INSTALL_${dir}: expected a path relative to the install prefix "
                        "(the installed tree is relocatable), got ${CMAKE_INSTALL_${dir}}")
  endif()
endforeach()

# Shared libraries: an installed library finds share/poise next to itself, and the exported
# targets carry no private dependencies (EGL, GLFW, yaml-cpp stay inside the libraries).
set(BUILD_SHARED_LIBS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
# Shared objects normally let every exported function be interposed, which stops GCC from
# inlining them inside the library; Poise's functions are never meant to be replaced.
add_compile_options(-fno-semantic-interposition)

set(POISE_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/poise)
set(POISE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/Poise)
file(RELATIVE_PATH POISE_DATA_FROM_LIBDIR /${CMAKE_INSTALL_LIBDIR} /${POISE_INSTALL_DATADIR})
file(RELATIVE_PATH _poise_bin_to_lib /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
# Installed libraries find each other next to themselves, the executable in ../lib.
set(CMAKE_INSTALL_RPATH "$ORIGIN;$ORIGIN/${_poise_bin_to_lib}")

# Data staged in the build tree as links to the source folders (edits show up without a rebuild).
set(POISE_BUILD_DATADIR ${CMAKE_BINARY_DIR}/${POISE_INSTALL_DATADIR})
file(MAKE_DIRECTORY ${POISE_BUILD_DATADIR})
foreach(dir IN ITEMS models scenarios tools)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${POISE_BUILD_DATADIR}/${dir} SYMBOLIC)
endforeach()
