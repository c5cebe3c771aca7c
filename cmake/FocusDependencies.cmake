# focustool's dependencies, found through each package's own CMake config (or, for OpenVDB, the find module it
# installs), with minimum versions. A distribution's packaging quirk is mended in FocusPackageQuirks.cmake, and
# only where it is detected, so a build against the packages' own installs (the VFX Reference Platform's, a
# user's) is left alone.
include(FocusPackageQuirks)

find_package(OpenImageIO 2.4 CONFIG REQUIRED)
find_package(OpenEXR 3.1 CONFIG REQUIRED)
find_package(Imath 3.1 CONFIG REQUIRED)
# Before OpenVDB: its find module defines TBB::tbb itself when TBB's config has not.
find_package(TBB 2021 CONFIG REQUIRED)
focus_find_opencolorio(2.1)
find_package(nlohmann_json 3.9 CONFIG REQUIRED)
focus_find_openvdb(9.0)

focus_drop_missing_include_dirs(OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
focus_mend_include_dir(OpenColorIO::OpenColorIO OpenColorIO/OpenColorIO.h)
