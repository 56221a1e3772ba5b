# MuJoCo 2.2.2 from Debian 12 (libmujoco-dev). Its exported target lists the libqhull_r include
# folder, which exists only with libqhull-dev; drop that path if it is absent so the build does
# not depend on a package it never uses. Included after find_package(mujoco) by this build and by
# the installed PoiseConfig.cmake.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
if(_mujoco_includes)
  set(_kept "")
  foreach(dir IN LISTS _mujoco_includes)
    if(EXISTS "${dir}")
      list(APPEND _kept "${dir}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
endif()
