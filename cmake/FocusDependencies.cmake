# focustool's dependencies, found through each package's own CMake config (or, for OpenVDB, the find module it
# installs), with minimum versions. A distribution's packaging quirk is mended in FocusPackageQuirks.cmake, and
# only where it is detected, so a build against the packages' own installs (the VFX Reference Platform's, a
# user's) is left alone. The library's interface packages are listed in FocusInterfaceDependencies.cmake, which
# the installed package config shares.
include(FocusInterfaceDependencies)

focus_find_interface_dependencies(find_package REQUIRED)
find_package(nlohmann_json 3.9 CONFIG REQUIRED)
focus_find_openvdb(9.0)

# FFTW (single precision) for the fft method's transforms, where found. It is GPL-2+: a binary built with it is
# distributed under the GPL, so FOCUS_WITH_FFTW=OFF builds the built-in transform alone. Debian ships FFTW's
# pkg-config files but no CMake config for libfftw3f.
option(FOCUS_WITH_FFTW "Use FFTW (GPL-2+) for the fft method's transforms where it is found" ON)
set(FOCUS_HAVE_FFTW OFF)
if(FOCUS_WITH_FFTW)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(FFTW3F QUIET IMPORTED_TARGET fftw3f>=3.3)
  endif()
  if(FFTW3F_FOUND)
    set(FOCUS_HAVE_FFTW ON)
    message(STATUS "focustool: FFTW ${FFTW3F_VERSION} for the fft method (GPL-2+: binaries built with it are GPL)")
  else()
    message(STATUS "focustool: FFTW (libfftw3f) not found, the fft method uses the built-in transform")
  endif()
endif()
