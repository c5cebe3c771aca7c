# Files mirror src/ (lens_test.cpp tests src/lens.cpp); cli/ runs the focustool executable on real files.
include(GoogleTest)

add_library(focus_test_support STATIC test_support.cpp)
target_include_directories(focus_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(focus_test_support PUBLIC focus GTest::gtest GTest::gmock nlohmann_json::nlohmann_json)
target_compile_definitions(focus_test_support PUBLIC
  FOCUSTOOL_EXE="$<TARGET_FILE:focustool>"
  FOCUS_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test_plugins"
  FOCUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FOCUS_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

file(GLOB FOCUS_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(focus_unit_tests ${FOCUS_UNIT_TESTS})
target_link_libraries(focus_unit_tests PRIVATE focus_test_support GTest::gtest_main)
target_compile_options(focus_unit_tests PRIVATE ${FOCUS_WARNINGS})
target_precompile_headers(focus_unit_tests PRIVATE <gtest/gtest.h> <OpenImageIO/imagebufalgo.h> <cmath> <vector>)
gtest_discover_tests(focus_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

file(GLOB FOCUS_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cpp)
if(FOCUS_CLI_TESTS)
  add_executable(focus_cli_tests ${FOCUS_CLI_TESTS})
  target_link_libraries(focus_cli_tests PRIVATE focus_test_support GTest::gtest_main)
  target_compile_options(focus_cli_tests PRIVATE ${FOCUS_WARNINGS})
  target_precompile_headers(focus_cli_tests REUSE_FROM focus_unit_tests)
  # A command module loaded at run time through FOCUS_PLUGIN_PATH, to prove external plugins work.
  add_library(focus_test_plugin MODULE cli/hello_plugin.cpp)
  target_link_libraries(focus_test_plugin PRIVATE focus)
  set_target_properties(focus_test_plugin PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_plugins)
  add_dependencies(focus_cli_tests focustool focus_test_plugin)
  gtest_discover_tests(focus_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
