# Installs the build into a scratch prefix, moves the prefix, and uses it as a consumer would: a CMake project
# with find_package(focus CONFIG REQUIRED), a program built from pkg-config's flags, the moved focustool, and
# the Python package (FOCUS_PYTHON: the interpreter it is built for) where there is one.
add_test(NAME install
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/scratch ${CMAKE_CXX_COMPILER}
                 ${CMAKE_CXX_COMPILER_LAUNCHER})
set_tests_properties(install PROPERTIES LABELS install TIMEOUT 600 ENVIRONMENT "CMAKE_GENERATOR=${CMAKE_GENERATOR};FOCUS_PYTHON=${FOCUS_PYTHON_EXECUTABLE}")
