# focustool's dependencies, found through each package's own CMake config (or, for OpenVDB, the find module it
# installs), with minimum versions. A distribution's packaging quirk is mended in FocusPackageQuirks.cmake, and
# only where it is detected, so a build against the packages' own installs (the VFX Reference Platform's, a
# user's) is left alone. The library's interface packages are listed in FocusInterfaceDependencies.cmake, which
# the installed package config shares.
include(FocusInterfaceDependencies)

focus_find_interface_dependencies(find_package REQUIRED)
find_package(nlohmann_json 3.9 CONFIG REQUIRED)
focus_find_openvdb(9.0)
