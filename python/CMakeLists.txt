# The Python package focus: focus/__init__.py, focus/farm.py and the pybind11 extension focus._focus (module.cpp),
# laid out in <build>/python/focus as it is installed, under the prefix's Python site folder. Built for the Python
# whose site packages hold OpenImageIO's module (Debian's python3-openimageio: /usr/bin/python3, the default
# where it exists; -DPython_EXECUTABLE=… chooses another).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "pybind11 or Python 3's headers not found: the Python module is not built")
  return()
endif()

set(FOCUS_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/focus)
pybind11_add_module(focus_python MODULE NO_EXTRAS module.cpp)
target_link_libraries(focus_python PRIVATE focus_cli)
target_compile_options(focus_python PRIVATE ${FOCUS_WARNINGS})
target_compile_definitions(focus_python PRIVATE FOCUS_VERSION="${PROJECT_VERSION}")
set_target_properties(focus_python PROPERTIES OUTPUT_NAME _focus LIBRARY_OUTPUT_DIRECTORY ${FOCUS_PYTHON_PACKAGE_DIR})
foreach(source __init__.py farm.py)
  configure_file(focus/${source} ${FOCUS_PYTHON_PACKAGE_DIR}/${source} COPYONLY)
endforeach()

# Installed as the interpreter lays out its own site folder below its prefix (lib/python3/dist-packages on Debian).
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sys; print(sys.prefix)"
                OUTPUT_VARIABLE _focus_python_prefix OUTPUT_STRIP_TRAILING_WHITESPACE)
file(RELATIVE_PATH _focus_python_site ${_focus_python_prefix} ${Python_SITEARCH})
set(FOCUS_PYTHON_INSTALL_DIR ${_focus_python_site} CACHE PATH
    "Where the Python package focus is installed, relative to the prefix")
set(_focus_python_full_dir ${CMAKE_INSTALL_PREFIX}/${FOCUS_PYTHON_INSTALL_DIR}/focus)
focus_install_rpath(focus_python ${_focus_python_full_dir})
install(TARGETS focus_python LIBRARY DESTINATION ${FOCUS_PYTHON_INSTALL_DIR}/focus)
install(FILES focus/__init__.py focus/farm.py DESTINATION ${FOCUS_PYTHON_INSTALL_DIR}/focus)

# bin/focustool-farm: python3 -m focus.farm, finding the package relative to itself.
file(RELATIVE_PATH FOCUS_PYTHON_FROM_BINDIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${FOCUS_PYTHON_INSTALL_DIR})
configure_file(focustool-farm.in ${CMAKE_CURRENT_BINARY_DIR}/focustool-farm @ONLY)
install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/focustool-farm DESTINATION ${CMAKE_INSTALL_BINDIR})

# The install test runs the installed package with it.
set(FOCUS_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
if(FOCUS_BUILD_TESTS)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/python ${PROJECT_BINARY_DIR}/tests/python)
endif()
