# The packages focus::focus's interface carries (OpenImageIO, OpenEXR, Imath, TBB, OpenColorIO), with their least
# versions and the distribution quirks mended where detected. The build finds them with find_package … REQUIRED
# (FocusDependencies.cmake), an installed focusConfig.cmake with find_dependency: this file and
# FocusPackageQuirks.cmake are installed beside it, so a consumer finds them as the build did.
include(${CMAKE_CURRENT_LIST_DIR}/FocusPackageQuirks.cmake)

# `finder` is find_package or find_dependency; the arguments after it (REQUIRED) go to each search.
macro(focus_find_interface_dependencies finder)
  cmake_language(CALL ${finder} OpenImageIO 2.4 CONFIG ${ARGN})
  cmake_language(CALL ${finder} OpenEXR 3.1 CONFIG ${ARGN})
  cmake_language(CALL ${finder} Imath 3.1 CONFIG ${ARGN})
  # Before OpenVDB: its find module defines TBB::tbb itself when TBB's config has not.
  cmake_language(CALL ${finder} TBB 2021 CONFIG ${ARGN})
  focus_find_opencolorio(2.1 ${finder} ${ARGN})
  focus_drop_missing_include_dirs(OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  focus_mend_include_dir(OpenColorIO::OpenColorIO OpenColorIO/OpenColorIO.h)
endmacro()
