# Install rules of the Python package `dener` (ctypes + NumPy; nothing to compile). The same
# package installs with pip (pyproject.toml here); this is the CMake way, for a prefix that also
# gets libdener.
#
# Where: the site-packages directory of the install prefix, laid out as the target interpreter
# lays it out (cmake/dener_python_sitedir.py), so that `import dener` works without PYTHONPATH
# whenever that interpreter looks in the prefix at all:
#   Debian's /usr/bin/python3:  /usr/local -> lib/python3.11/dist-packages,
#                               /usr       -> lib/python3/dist-packages;
#   a venv, or a python built with that prefix: its lib/python3.X/site-packages;
#   any other prefix: sysconfig's posix_prefix purelib, lib/python3.X/site-packages.
# The directory is chosen at configure time for CMAKE_INSTALL_PREFIX and is relative to the
# prefix, so `cmake --install --prefix <dir>` and DESTDIR put it at the same place under theirs.
# The target interpreter: DENER_INSTALL_PYTHON if set, else the find_package(Python3) one if it
# imports numpy, else /usr/bin/python3 if that one does (a pyenv python3 first on PATH usually
# has no numpy), else the find_package(Python3) one. DENER_INSTALL_PYTHONDIR, when set, is used
# as given instead (relative to the prefix, or absolute), e.g. lib/python3/dist-packages for a
# Debian package.
#
# Next to the package goes dener-<version>.dist-info with METADATA and INSTALLER ("cmake") and
# no RECORD: importlib.metadata.version("dener") and `pip show dener` work, pip counts the
# requirement `dener` as met, and pip refuses to uninstall files it did not install. The
# version is the package's __version__ (dener/__init__.py, pip's single source too).
#
# _install.py, generated here, holds the library directory relative to the installed package,
# so the package finds the libdener.so.2 installed with it without any environment variable,
# and keeps finding it when the whole prefix is moved (or installed with --prefix / DESTDIR).
string(CONCAT _dener_pydir_help "Where the Python package dener is installed, relative to the prefix "
  "(empty: the site-packages directory of DENER_INSTALL_PYTHON for CMAKE_INSTALL_PREFIX)")
set(DENER_INSTALL_PYTHONDIR "" CACHE STRING "${_dener_pydir_help}")
set(DENER_INSTALL_PYTHON "" CACHE FILEPATH "The Python whose site-packages layout DENER_INSTALL_PYTHONDIR \
follows (empty: find_package(Python3)'s or /usr/bin/python3, whichever imports numpy)")
mark_as_advanced(DENER_INSTALL_PYTHONDIR DENER_INSTALL_PYTHON)
# Build directories configured before the default became the site directory cached the old
# default, share/dener/python, with the old help text: that one is dropped (a value a user set
# has this file's help text and stays).
get_property(_dener_py_help CACHE DENER_INSTALL_PYTHONDIR PROPERTY HELPSTRING)
if(_dener_py_help STREQUAL "Where the Python package dener is installed, relative to the prefix"
   AND DENER_INSTALL_PYTHONDIR STREQUAL "${CMAKE_INSTALL_DATADIR}/dener/python")
  set_property(CACHE DENER_INSTALL_PYTHONDIR PROPERTY VALUE "")
  set(DENER_INSTALL_PYTHONDIR "")
endif()
set_property(CACHE DENER_INSTALL_PYTHONDIR PROPERTY HELPSTRING "${_dener_pydir_help}")

set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/dener/__init__.py" "${PROJECT_SOURCE_DIR}/cmake/dener_python_sitedir.py")
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/dener/__init__.py" _dener_py_version
  REGEX "^__version__ = \"[^\"]+\"" LIMIT_COUNT 1)
string(REGEX REPLACE "^__version__ = \"([^\"]+)\".*" "\\1" DENER_PYTHON_PACKAGE_VERSION "${_dener_py_version}")
if(NOT DENER_PYTHON_PACKAGE_VERSION)
  message(FATAL_ERROR "bindings/python/dener/__init__.py has no __version__ = \"...\" line")
endif()

set(_dener_python "")
if(DENER_INSTALL_PYTHONDIR)
  set(_dener_pydir "${DENER_INSTALL_PYTHONDIR}")
else()
  set(_dener_python "${DENER_INSTALL_PYTHON}")
  if(NOT _dener_python)
    find_package(Python3 COMPONENTS Interpreter)
    foreach(_py IN ITEMS "${Python3_EXECUTABLE}" /usr/bin/python3)
      if(_py AND NOT _dener_python)
        execute_process(COMMAND "${_py}" -c "import numpy" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
        if(_rc EQUAL 0)
          set(_dener_python "${_py}")
        endif()
      endif()
    endforeach()
    if(NOT _dener_python AND Python3_EXECUTABLE)
      set(_dener_python "${Python3_EXECUTABLE}")
      message(WARNING "${Python3_EXECUTABLE} cannot import numpy, which the Python package dener needs; "
                      "its site-packages directory is used all the same (set DENER_INSTALL_PYTHON)")
    endif()
  endif()
  set(_dener_pydir "")
  if(_dener_python)
    execute_process(
      COMMAND "${_dener_python}" -E -s "${PROJECT_SOURCE_DIR}/cmake/dener_python_sitedir.py" "${CMAKE_INSTALL_PREFIX}"
      OUTPUT_VARIABLE _dener_pydir RESULT_VARIABLE _rc OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT _rc EQUAL 0)
      set(_dener_pydir "")
    endif()
  endif()
  if(NOT _dener_pydir)
    set(_dener_pydir "${CMAKE_INSTALL_DATADIR}/dener/python")
    message(WARNING "no Python interpreter found to name its site-packages directory: the Python package dener "
                    "installs into <prefix>/${_dener_pydir} (put that on PYTHONPATH, or set DENER_INSTALL_PYTHONDIR)")
  endif()
endif()
# The directory in effect, for tests/python (python.installed).
set(DENER_INSTALL_PYTHONDIR_RESOLVED "${_dener_pydir}" CACHE INTERNAL "Where the Python package dener is installed")
if(IS_ABSOLUTE "${_dener_pydir}")
  set(_dener_pydir_shown "${_dener_pydir}")
else()
  set(_dener_pydir_shown "<prefix>/${_dener_pydir}")
endif()
if(_dener_python)
  set(_dener_pydir_shown "${_dener_pydir_shown} (${_dener_python}'s layout)")
endif()
message(STATUS "Python package dener ${DENER_PYTHON_PACKAGE_VERSION}: installs into ${_dener_pydir_shown}")

if(IS_ABSOLUTE "${_dener_pydir}" OR IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(_dener_py_libdir "${CMAKE_INSTALL_FULL_LIBDIR}")  # absolute paths are taken as given
else()
  file(RELATIVE_PATH _dener_py_libdir "/__prefix__/${_dener_pydir}/dener" "/__prefix__/${CMAKE_INSTALL_LIBDIR}")
endif()
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/_install.py" CONTENT
"# Written by cmake --install: where libdener is, relative to this package's directory.
LIBDIR = \"${_dener_py_libdir}\"
")

# The core metadata (https://packaging.python.org/specifications/core-metadata/): the fields
# of pyproject.toml's [project] table, which tests/python/installed.cmake compares with it.
set(_dener_distinfo "dener-${DENER_PYTHON_PACKAGE_VERSION}.dist-info")
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/${_dener_distinfo}/METADATA" CONTENT
"Metadata-Version: 2.1
Name: dener
Version: ${DENER_PYTHON_PACKAGE_VERSION}
Summary: Drone swarms pursuing a learning evader (MPE world, DeNeR networking reward, MADDPG), through libdener's C ABI
Requires-Python: >=3.9
Requires-Dist: numpy
Provides-Extra: pettingzoo
Requires-Dist: pettingzoo ; extra == \"pettingzoo\"
Requires-Dist: gymnasium ; extra == \"pettingzoo\"
")
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/${_dener_distinfo}/INSTALLER" CONTENT "cmake\n")

install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/dener"
  DESTINATION "${_dener_pydir}"
  COMPONENT python
  FILES_MATCHING PATTERN "*.py" PATTERN "py.typed"
  PATTERN "__pycache__" EXCLUDE
  PATTERN "_install.py" EXCLUDE)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_install.py"
  DESTINATION "${_dener_pydir}/dener"
  COMPONENT python)
# A dist-info of another version left by an earlier cmake --install (INSTALLER "cmake") would be
# a second, stale distribution dener: it is removed. pip's own (INSTALLER "pip") are left alone.
install(CODE "
  set(_dir \"${_dener_pydir}\")
  if(NOT IS_ABSOLUTE \"\${_dir}\")
    set(_dir \"\${CMAKE_INSTALL_PREFIX}/\${_dir}\")
  endif()
  file(GLOB _old LIST_DIRECTORIES true \"\$ENV{DESTDIR}\${_dir}/dener-*.dist-info\")
  foreach(_d IN LISTS _old)
    get_filename_component(_name \"\${_d}\" NAME)
    if(NOT _name STREQUAL \"${_dener_distinfo}\" AND EXISTS \"\${_d}/INSTALLER\")
      file(STRINGS \"\${_d}/INSTALLER\" _by LIMIT_COUNT 1)
      if(_by STREQUAL \"cmake\")
        message(STATUS \"Removing: \${_d} (an earlier version's)\")
        file(REMOVE_RECURSE \"\${_d}\")
      endif()
    endif()
  endforeach()"
  COMPONENT python)
install(DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/${_dener_distinfo}"
  DESTINATION "${_dener_pydir}"
  COMPONENT python)
