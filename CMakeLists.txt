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

# Dependencies, all from Debian (see ../shared/notes/build-on-debian.md for the quirks handled below).
find_package(OpenImageIO CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(OpenColorIO CONFIG REQUIRED PATHS /usr/share/cmake)
find_package(nlohmann_json CONFIG REQUIRED)
# OpenVDB slot (volume issue): list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
#                              find_package(OpenVDB REQUIRED COMPONENTS openvdb)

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
                                   OpenColorIO::OpenColorIO OpenEXR::OpenEXR Imath::Imath TBB::tbb
                            PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_options(focus PRIVATE ${FOCUS_WARNINGS})
target_compile_definitions(focus PRIVATE FOCUS_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")

# The commands: every plugins/<command>/ folder is linked into focustool and registers itself at start-up.
file(GLOB FOCUS_PLUGIN_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plugins/*/*.cpp)
file(GLOB FOCUS_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/focustool/*.cpp)
add_executable(focustool ${FOCUS_TOOL_SOURCES} ${FOCUS_PLUGIN_SOURCES})
target_link_libraries(focustool PRIVATE focus nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_options(focustool PRIVATE ${FOCUS_WARNINGS})
target_compile_definitions(focustool PRIVATE PROJECT_VERSION_STRING="${PROJECT_VERSION}")

if(FOCUS_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(FOCUS_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()
