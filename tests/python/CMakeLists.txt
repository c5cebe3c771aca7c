# The Python tests (pytest, run by the interpreter the module is built for, whose site packages hold Debian's
# OpenImageIO, NumPy, pytest and Dask). A run that collects no test (pytest's exit 5) or skips every one reads
# as skipped.
execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy, OpenImageIO"
                RESULT_VARIABLE _focus_python_test_modules OUTPUT_QUIET ERROR_QUIET)
if(NOT _focus_python_test_modules EQUAL 0)
  message(STATUS "${Python_EXECUTABLE} lacks pytest, numpy or OpenImageIO: the Python tests are not run")
  return()
endif()

function(focus_add_python_test name file label)
  add_test(NAME ${name}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/${name} ${CMAKE_CURRENT_SOURCE_DIR}/${file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT 600 SKIP_RETURN_CODE 5
    SKIP_REGULAR_EXPRESSION "\n[0-9]+ skipped in "
    ENVIRONMENT "PYTHONPATH=${FOCUS_PYTHON_PACKAGE_DIR}/..;FOCUSTOOL=$<TARGET_FILE:focustool>;FOCUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

focus_add_python_test(python_module test_module.py python)
focus_add_python_test(python_farm test_farm.py python)
