# Mends for packaging quirks, each applied only when its symptom is found (see the Debian notes in docs/).

# OpenColorIO: some distributions (Debian 12) install its config in <prefix>/share/cmake, outside CMake's default
# search, so look there when the default search fails. `finder` (find_package or find_dependency) makes that
# second search, with the arguments after it (REQUIRED).
macro(focus_find_opencolorio version finder)
  find_package(OpenColorIO ${version} CONFIG QUIET)
  if(NOT OpenColorIO_FOUND)
    foreach(_prefix ${CMAKE_PREFIX_PATH} ${CMAKE_SYSTEM_PREFIX_PATH})
      list(APPEND _focus_ocio_hints ${_prefix}/share/cmake)
    endforeach()
    cmake_language(CALL ${finder} OpenColorIO ${version} CONFIG ${ARGN} HINTS ${_focus_ocio_hints})
    message(STATUS "OpenColorIO's config found in ${OpenColorIO_DIR}")
  endif()
endmacro()

# OpenVDB installs a find module (FindOpenVDB.cmake) rather than a config; add its folder to the module path
# wherever the installation put it (lib/<multiarch>/cmake/OpenVDB on Debian, lib/cmake/OpenVDB or
# lib64/cmake/OpenVDB elsewhere), unless the caller's module path already finds it.
macro(focus_find_openvdb version)
  find_file(FOCUS_FIND_OPENVDB_MODULE FindOpenVDB.cmake
            PATH_SUFFIXES lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB lib/cmake/OpenVDB lib64/cmake/OpenVDB
            NO_CMAKE_ENVIRONMENT_PATH)
  if(FOCUS_FIND_OPENVDB_MODULE)
    get_filename_component(_focus_vdb_module_dir "${FOCUS_FIND_OPENVDB_MODULE}" DIRECTORY)
    list(APPEND CMAKE_MODULE_PATH "${_focus_vdb_module_dir}")
  endif()
  find_package(OpenVDB ${version} REQUIRED COMPONENTS openvdb)
endmacro()

# An imported target that lists an include folder which does not exist (Debian 12's OpenImageIO names
# /usr/include/opencv4, which only OpenCV's package would create): the folder is dropped, rather than OpenCV
# installed for nothing.
function(focus_drop_missing_include_dirs)
  foreach(tgt ${ARGN})
    get_target_property(_inc ${tgt} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _inc)
      continue()
    endif()
    set(_kept "")
    foreach(dir ${_inc})
      if(dir MATCHES "^\\$<" OR EXISTS "${dir}")
        list(APPEND _kept "${dir}")
      else()
        message(STATUS "${tgt}: dropping the missing include folder ${dir}")
      endif()
    endforeach()
    if(NOT _kept STREQUAL _inc)
      set_target_properties(${tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}"
                                              INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "")
    endif()
  endforeach()
endfunction()

# An imported target whose include folders do not hold its own header (Debian 12's OpenColorIO points at
# /include): the folder that does is found and set.
function(focus_mend_include_dir tgt header)
  get_target_property(_inc ${tgt} INTERFACE_INCLUDE_DIRECTORIES)
  foreach(dir ${_inc})
    if(EXISTS "${dir}/${header}")
      return()
    endif()
  endforeach()
  find_path(_focus_header_dir ${header} REQUIRED)
  message(STATUS "${tgt}: ${header} found in ${_focus_header_dir}, not in its target's ${_inc}")
  set_target_properties(${tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_focus_header_dir}")
endfunction()
