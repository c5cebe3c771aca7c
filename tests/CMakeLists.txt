# tests/unit/<stage>/ mirrors src/<stage>/ (unit/camera/lens_test.cpp tests src/camera/lens.cpp); validation/ holds
# the slow comparisons against the thin-lens renderer (ctest label "validation"); cli/ runs the focustool
# executable on real files; support/ is what they share.
include(GoogleTest)

# Real data beside the repository adds cases (the Weta deep passes, the damaged-file corpus); tests that need it
# skip without it.
set(FOCUS_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Optional extra test data (shared/)")

add_library(focus_test_support STATIC support/test_support.cpp)
target_include_directories(focus_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(focus_test_support PUBLIC focus focus_cli GTest::gtest GTest::gmock nlohmann_json::nlohmann_json)
target_compile_definitions(focus_test_support PUBLIC
  FOCUSTOOL_EXE="$<TARGET_FILE:focustool>"
  FOCUS_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins"
  FOCUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FOCUS_SHARED_DIR="${FOCUS_TEST_DATA_DIR}")

function(focus_add_tests target)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE focus_test_support GTest::gtest_main)
  target_compile_options(${target} PRIVATE ${FOCUS_WARNINGS})
  if(TARGET focus_unit_tests AND NOT target STREQUAL focus_unit_tests)
    target_precompile_headers(${target} REUSE_FROM focus_unit_tests)
  else()
    target_precompile_headers(${target} PRIVATE <gtest/gtest.h> <OpenImageIO/imagebufalgo.h> <cmath> <vector>)
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${ARG_LABEL})
endfunction()

file(GLOB_RECURSE FOCUS_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
focus_add_tests(focus_unit_tests LABEL unit SOURCES ${FOCUS_UNIT_TESTS})

file(GLOB FOCUS_VALIDATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*_test.cpp)
focus_add_tests(focus_validation_tests LABEL validation SOURCES ${FOCUS_VALIDATION_TESTS})

file(GLOB FOCUS_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cpp)
focus_add_tests(focus_cli_tests LABEL cli SOURCES ${FOCUS_CLI_TESTS})
# A command module loaded at run time through FOCUS_PLUGIN_PATH, to prove external plugins work.
add_library(focus_test_plugin MODULE cli/hello_plugin.cpp)
target_link_libraries(focus_test_plugin PRIVATE focus_cli)
set_target_properties(focus_test_plugin PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_plugins)
add_dependencies(focus_cli_tests focustool focus_test_plugin)
