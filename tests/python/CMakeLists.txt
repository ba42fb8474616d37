# The Python binding (bindings/python, package dener) under pytest, with the libraries of this
# build: one ctest test per test file (label python), plus the example, the CMake-installed and
# the pip-installed package, and mypy. /usr/bin/python3 is Debian's interpreter, the one
# python3-numpy and python3-pytest install into (a pyenv or venv python on PATH would not have
# them).
set(DENER_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter for the binding's tests (needs numpy, pytest)")

# Under the sanitizers libdener is ASan-instrumented, and loading it into an uninstrumented
# python needs libasan preloaded (LD_PRELOAD) and leak reports from the interpreter itself
# silenced; the binding only calls the C ABI, which the C and C++ tests already run under ASan.
# So these tests are registered in plain builds only.
if(DENER_SANITIZE)
  message(STATUS "Python binding tests skipped: DENER_SANITIZE is ON (see tests/python/CMakeLists.txt)")
  return()
endif()

execute_process(COMMAND ${DENER_PYTHON} -c "import numpy, pytest"
  RESULT_VARIABLE _dener_py_ok OUTPUT_QUIET ERROR_QUIET)
if(NOT _dener_py_ok EQUAL 0)
  message(WARNING "Python binding tests skipped: ${DENER_PYTHON} cannot import numpy and pytest "
                  "(Debian: apt-get install python3-numpy python3-pytest)")
  return()
endif()

# Helpers: a C program printing the headers' struct layouts (test_layout.py), and libraries that
# are not the libdener the binding expects (test_errors.py).
# The layout program needs the headers only (it calls nothing).
add_executable(dener_python_layout layout.c)
target_include_directories(dener_python_layout PRIVATE
  $<TARGET_PROPERTY:dener,INTERFACE_INCLUDE_DIRECTORIES>
  $<TARGET_PROPERTY:dener_render,INTERFACE_INCLUDE_DIRECTORIES>)
add_library(dener_python_fake_abi MODULE fake_lib.c)
target_compile_definitions(dener_python_fake_abi PRIVATE FAKE_ABI=3)
add_library(dener_python_not_dener MODULE fake_lib.c)

set(_dener_py_env
  "DENER_LIBRARY=$<TARGET_FILE:dener>"
  "DENER_RENDER_LIBRARY=$<TARGET_FILE:dener_render>"
  "PYTHONPATH=${PROJECT_SOURCE_DIR}/bindings/python"
  "PYTHONDONTWRITEBYTECODE=1"
  "DENER_TEST_LAYOUT_PROGRAM=$<TARGET_FILE:dener_python_layout>"
  "DENER_TEST_FAKE_ABI_LIBRARY=$<TARGET_FILE:dener_python_fake_abi>"
  "DENER_TEST_NOT_DENER_LIBRARY=$<TARGET_FILE:dener_python_not_dener>")

file(GLOB _dener_py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
set(_dener_py_names)
foreach(test_file IN LISTS _dener_py_tests)
  get_filename_component(stem ${test_file} NAME_WE)
  string(REGEX REPLACE "^test_" "" stem ${stem})
  add_test(NAME python.${stem}
    COMMAND ${DENER_PYTHON} -m pytest -q -p no:cacheprovider ${test_file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  list(APPEND _dener_py_names python.${stem})
endforeach()

# The example trains a tiny swarm, evaluates it and writes a snapshot PNG (its exit status).
add_test(NAME python.example
  COMMAND ${DENER_PYTHON} ${PROJECT_SOURCE_DIR}/examples/python/train_and_render.py
          ${CMAKE_CURRENT_BINARY_DIR}/example_out
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
list(APPEND _dener_py_names python.example)

set_tests_properties(${_dener_py_names} PROPERTIES
  LABELS python TIMEOUT 120
  ENVIRONMENT "${_dener_py_env}"
  ENVIRONMENT_MODIFICATION "DISPLAY=unset:")

# The installed package finds the installed libraries by itself: no DENER_* variables; and
# importlib.metadata finds its dist-info.
add_test(NAME python.installed
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_prefix
          -DPYTHON=${DENER_PYTHON} -DPYDIR=${DENER_INSTALL_PYTHONDIR_RESOLVED} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/installed.cmake)
set(_dener_py_install_tests python.installed)
# `pip install` into a venv (offline, Debian's pip, setuptools and wheel), used with only
# $DENER_LIBRARY set.
execute_process(COMMAND ${DENER_PYTHON} -c "import importlib.util as u, sys
sys.exit(any(u.find_spec(m) is None for m in ('pip', 'setuptools', 'wheel', 'venv')))"
  RESULT_VARIABLE _dener_pip_rc OUTPUT_QUIET ERROR_QUIET)
if(_dener_pip_rc EQUAL 0)
  add_test(NAME python.pip_install
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/pip_install
            -DPYTHON=${DENER_PYTHON} -DDENER_LIBRARY=$<TARGET_FILE:dener>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/pip_install.cmake)
  list(APPEND _dener_py_install_tests python.pip_install)
else()
  message(STATUS "python.pip_install skipped: ${DENER_PYTHON} lacks pip, setuptools, wheel or venv "
                 "(Debian: apt-get install python3-pip python3-setuptools python3-wheel python3-venv)")
endif()
set_tests_properties(${_dener_py_install_tests} PROPERTIES LABELS python TIMEOUT 120
  ENVIRONMENT_MODIFICATION "DENER_LIBRARY=unset:;DENER_RENDER_LIBRARY=unset:;DENER_LIB_DIR=unset:;PYTHONPATH=unset:")

# mypy (Debian's python3-mypy) on the package, with bindings/python/pyproject.toml's [tool.mypy]
# (its overrides skip the modules not typed yet, as test_typing.py's SKIP does); its cache goes
# to the build tree.
execute_process(COMMAND ${DENER_PYTHON} -m mypy --version RESULT_VARIABLE _dener_mypy_rc OUTPUT_QUIET ERROR_QUIET)
if(_dener_mypy_rc EQUAL 0)
  add_test(NAME python.mypy
    COMMAND ${DENER_PYTHON} -m mypy --config-file ${PROJECT_SOURCE_DIR}/bindings/python/pyproject.toml
            --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/mypy_cache ${PROJECT_SOURCE_DIR}/bindings/python/dener
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.mypy PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT_MODIFICATION "PYTHONPATH=unset:;MYPYPATH=unset:")
else()
  message(STATUS "python.mypy skipped: ${DENER_PYTHON} has no mypy (Debian: apt-get install python3-mypy)")
endif()

# The ecosystem's own conformance checks (label conformance): PettingZoo's tests on ParallelEnv,
# MPE2's simple_tag_v3 against dener.simple_tag_v3, Gymnasium's spaces against the stand-ins.
# PettingZoo, Gymnasium and MPE2 are unmodified copies in ../shared/thirdparty, reached through
# PYTHONPATH and never copied here; without them the tests skip (77) with a message, except
# when CI is set, where that is a failure (tests/python/conformance/conftest.py).
set(DENER_THIRDPARTY_DIR "${PROJECT_SOURCE_DIR}/../shared/thirdparty"
  CACHE PATH "PettingZoo, Gymnasium and MPE2 for the conformance tests (../shared/thirdparty)")
file(GLOB _dener_conformance_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/conformance/test_*.py)
foreach(test_file IN LISTS _dener_conformance_tests)
  get_filename_component(stem ${test_file} NAME_WE)
  string(REGEX REPLACE "^test_" "" stem ${stem})
  add_test(NAME python.conformance.${stem}
    COMMAND ${DENER_PYTHON} -m pytest -q -p no:cacheprovider ${test_file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.conformance.${stem} PROPERTIES
    LABELS "python;conformance" TIMEOUT 600 SKIP_RETURN_CODE 77
    ENVIRONMENT "${_dener_py_env};PYTHONPATH=${PROJECT_SOURCE_DIR}/bindings/python:${DENER_THIRDPARTY_DIR}"
    ENVIRONMENT_MODIFICATION "DISPLAY=unset:;WAYLAND_DISPLAY=unset:;SDL_VIDEODRIVER=unset:")
endforeach()
