cmake_minimum_required(VERSION 3.20)
project(focustool VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(FOCUS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FOCUS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FOCUS_SANITIZE "Instrument everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FOCUS_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang; implies FOCUS_SANITIZE)" OFF)

# Before any target, so the library, the tool and the tests are all instrumented; any report ends the run.
if(FOCUS_SANITIZE OR FOCUS_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FOCUS_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Dependencies, all from Debian (see ../shared/notes/build-on-debian.md for the quirks handled below).
find_package(OpenImageIO CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(OpenColorIO CONFIG REQUIRED PATHS /usr/share/cmake)
find_package(nlohmann_json CONFIG REQUIRED)
# Debian's FindOpenVDB; it needs TBB's config found first (above).
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED COMPONENTS openvdb)

# Debian quirk: OIIO's target names a non-existent /usr/include/opencv4.
foreach(tgt OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  get_target_property(_inc ${tgt} INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc)
    list(FILTER _inc EXCLUDE REGEX "opencv")
    set_target_properties(${tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_inc}"
                                            INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "")
  endif()
endforeach()
# Debian quirk: OCIO's target points at /include.
set_target_properties(OpenColorIO::OpenColorIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include)

set(FOCUS_WARNINGS -Wall -Wextra -Wno-unused-parameter)

# The library: one .cpp per public header.
file(GLOB FOCUS_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/detail/*.cpp)
add_library(focus SHARED ${FOCUS_SOURCES})
target_include_directories(focus PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(focus PUBLIC OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util
                                   OpenColorIO::OpenColorIO OpenEXR::OpenEXR OpenEXR::OpenEXRCore Imath::Imath TBB::tbb
                            PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_options(focus PRIVATE ${FOCUS_WARNINGS})
target_compile_definitions(focus PRIVATE FOCUS_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
# OpenImageIO's headers are most of every translation unit's parse: precompiled once per target, the
# Release build takes 320 s instead of 417 s on 2 cores.
target_precompile_headers(focus PRIVATE <OpenImageIO/imagebuf.h> <OpenImageIO/parallel.h> <OpenImageIO/strutil.h>
                          <algorithm> <cmath> <string> <vector>)
# OpenVDB's headers dominate build time, so one translation unit (src/vdb/) includes them, behind an
# OpenVDB-free interface; only that object library sees OpenVDB's compile flags.
add_library(focus_vdb OBJECT ${PROJECT_SOURCE_DIR}/src/vdb/fog_grids.cpp)
target_include_directories(focus_vdb PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(focus_vdb PRIVATE OpenVDB::openvdb OpenImageIO::OpenImageIO_Util Imath::Imath)
target_compile_options(focus_vdb PRIVATE ${FOCUS_WARNINGS})
target_link_libraries(focus PRIVATE focus_vdb $<LINK_ONLY:OpenVDB::openvdb>)

# The commands: every plugins/<command>/ folder is linked into focustool and registers itself at start-up.
file(GLOB FOCUS_PLUGIN_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plugins/*/*.cpp)
file(GLOB FOCUS_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/focustool/*.cpp)
add_executable(focustool ${FOCUS_TOOL_SOURCES} ${FOCUS_PLUGIN_SOURCES})
target_link_libraries(focustool PRIVATE focus nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_options(focustool PRIVATE ${FOCUS_WARNINGS})
target_compile_definitions(focustool PRIVATE PROJECT_VERSION_STRING="${PROJECT_VERSION}")
target_precompile_headers(focustool PRIVATE <OpenImageIO/imagebuf.h> <OpenImageIO/strutil.h> <string> <vector>)

if(FOCUS_FUZZ)
  # The readers' harness; .ci/sanitize runs it for a minute, fuzz/read_fuzzer.cpp says how to run it longer.
  add_executable(focus_read_fuzzer ${PROJECT_SOURCE_DIR}/fuzz/read_fuzzer.cpp)
  target_link_libraries(focus_read_fuzzer PRIVATE focus)
  target_link_options(focus_read_fuzzer PRIVATE -fsanitize=fuzzer)
endif()
if(FOCUS_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(FOCUS_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()
