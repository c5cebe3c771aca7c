cmake_minimum_required(VERSION 3.20)
project(focustool VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

option(FOCUS_BUILD_TESTS "Build the GoogleTest suite (skipped when GoogleTest is not found)" ON)
option(FOCUS_BUILD_BENCH "Build the Google Benchmark programs (skipped when Google Benchmark is not found)" ON)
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

include(FocusDependencies)

set(FOCUS_WARNINGS -Wall -Wextra -Wno-unused-parameter)

# The library, focus::focus: include/focus/ is its API, src/<stage>/ its implementation (docs/architecture.md).
set(FOCUS_STAGES math util io camera samples psf defocus frequency refocus render volume)
set(FOCUS_SOURCES "")
foreach(stage ${FOCUS_STAGES})
  file(GLOB_RECURSE _stage_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${stage}/*.cpp)
  list(APPEND FOCUS_SOURCES ${_stage_sources})
endforeach()
list(FILTER FOCUS_SOURCES EXCLUDE REGEX "/src/volume/vdb/|/src/math/fftw/")
add_library(focus SHARED ${FOCUS_SOURCES})
add_library(focus::focus ALIAS focus)
target_include_directories(focus PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                 PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(focus PUBLIC OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util
                                   OpenColorIO::OpenColorIO OpenEXR::OpenEXR OpenEXR::OpenEXRCore Imath::Imath TBB::tbb
                            PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_options(focus PRIVATE ${FOCUS_WARNINGS})
# OpenImageIO's headers are most of every translation unit's parse: precompiled once per target.
target_precompile_headers(focus PRIVATE <OpenImageIO/imagebuf.h> <OpenImageIO/parallel.h> <OpenImageIO/strutil.h>
                          <algorithm> <cmath> <string> <vector>)
# OpenVDB's headers dominate build time, so one translation unit (src/volume/vdb/) includes them, behind an
# OpenVDB-free interface; only that object library sees OpenVDB's compile flags.
add_library(focus_vdb OBJECT ${PROJECT_SOURCE_DIR}/src/volume/vdb/fog_grids.cpp)
target_include_directories(focus_vdb PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(focus_vdb PRIVATE OpenVDB::openvdb OpenImageIO::OpenImageIO_Util Imath::Imath)
target_compile_options(focus_vdb PRIVATE ${FOCUS_WARNINGS})
if(FOCUS_SANITIZE OR FOCUS_FUZZ)
  # TBB's concurrent_hash_map (inside OpenVDB's tree accessors, instantiated here) downcasts a sentinel pointer
  # that UBSan reports as misaligned; that header code is not ours to change.
  target_compile_options(focus_vdb PRIVATE -fno-sanitize=alignment)
endif()
target_link_libraries(focus PRIVATE focus_vdb $<LINK_ONLY:OpenVDB::openvdb>)
# FFTW behind FftPlan (src/math/fftw/), where found (cmake/FocusDependencies.cmake).
if(FOCUS_HAVE_FFTW)
  target_sources(focus PRIVATE ${PROJECT_SOURCE_DIR}/src/math/fftw/fftw_plan.cpp)
  target_compile_definitions(focus PRIVATE FOCUS_WITH_FFTW)
  target_link_libraries(focus PRIVATE PkgConfig::FFTW3F)
endif()

# The shipped OCIO config, where the library looks for it beside itself: <libdir>/share/focus/configs in the
# build tree, <prefix>/share/focus/configs (beside lib/) once installed.
configure_file(${PROJECT_SOURCE_DIR}/configs/focus.ocio ${CMAKE_BINARY_DIR}/share/focus/configs/focus.ocio COPYONLY)

# The command interface, focus::cli: Session, Modifiers, the registry, the plugin loader, the command line
# (focus::runCommandLine) and every built-in command, one plugins/<command>/ folder each, registered when the
# library loads. Shared, so focustool, a host calling runCommandLine and every run-time plugin see one registry
# and the built-ins' static registrars are never dropped by the linker.
file(GLOB FOCUS_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp ${PROJECT_SOURCE_DIR}/plugins/*/*.cpp)
add_library(focus_cli SHARED ${FOCUS_CLI_SOURCES})
add_library(focus::cli ALIAS focus_cli)
target_link_libraries(focus_cli PUBLIC focus PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_include_directories(focus_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the header-only io/srgb.h
target_compile_options(focus_cli PRIVATE ${FOCUS_WARNINGS})
target_compile_definitions(focus_cli PRIVATE PROJECT_VERSION_STRING="${PROJECT_VERSION}")
target_precompile_headers(focus_cli PRIVATE <OpenImageIO/imagebuf.h> <OpenImageIO/strutil.h> <string> <vector>)

# The tool: tools/focustool/ (main: signals, the process's heap tuning, plugin loading).
add_library(focus_tuned_heap OBJECT ${PROJECT_SOURCE_DIR}/tools/focustool/tuned_heap.cpp)
target_include_directories(focus_tuned_heap INTERFACE ${PROJECT_SOURCE_DIR}/tools/focustool)
add_executable(focustool ${PROJECT_SOURCE_DIR}/tools/focustool/main.cpp)
target_link_libraries(focustool PRIVATE focus_cli focus_tuned_heap)
target_compile_options(focustool PRIVATE ${FOCUS_WARNINGS})

if(FOCUS_FUZZ)
  # The readers' harness; .ci/sanitize runs it for a minute, fuzz/read_fuzzer.cpp says how to run it longer.
  add_executable(focus_read_fuzzer ${PROJECT_SOURCE_DIR}/fuzz/read_fuzzer.cpp)
  target_link_libraries(focus_read_fuzzer PRIVATE focus)
  target_link_options(focus_read_fuzzer PRIVATE -fsanitize=fuzzer)
endif()
if(FOCUS_BUILD_TESTS)
  find_package(GTest 1.10 CONFIG)
  if(GTest_FOUND)
    enable_testing()
    add_subdirectory(tests)
  else()
    message(STATUS "GoogleTest not found: the tests are not built")
  endif()
endif()
if(FOCUS_BUILD_BENCH)
  find_package(benchmark 1.5 CONFIG)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: the benchmarks are not built")
  endif()
endif()

# The install tree and its CMake and pkg-config packages (cmake/FocusInstall.cmake).
include(FocusInstall)
if(FOCUS_BUILD_TESTS)
  enable_testing()
endif()
# The Python package focus (python/, with its tests in tests/python/), built wherever pybind11 and Python 3's
# headers are found; not in a sanitized build, whose instrumented module an uninstrumented Python cannot load.
option(FOCUS_BUILD_PYTHON "Build the Python module (skipped when pybind11 or Python's headers are not found)" ON)
if(FOCUS_BUILD_PYTHON AND NOT (FOCUS_SANITIZE OR FOCUS_FUZZ))
  add_subdirectory(python)
endif()
if(FOCUS_BUILD_TESTS)
  add_subdirectory(tests/install)
endif()
