# Install rules of the Python package `dener` (ctypes + NumPy; nothing to compile).
#
# The package goes to <prefix>/share/dener/python/dener by default: a directory of its own,
# the same for every Python version, to be put on PYTHONPATH. A distribution package can set
# DENER_INSTALL_PYTHONDIR=lib/python3/dist-packages (with prefix /usr) instead.
#
# _install.py, generated here, holds the library directory relative to the installed package,
# so the package finds the libdener.so.2 installed with it without any environment variable,
# and keeps finding it when the whole prefix is moved (or installed with --prefix / DESTDIR).
set(DENER_INSTALL_PYTHONDIR "${CMAKE_INSTALL_DATADIR}/dener/python"
  CACHE STRING "Where the Python package dener is installed, relative to the prefix")
mark_as_advanced(DENER_INSTALL_PYTHONDIR)

if(IS_ABSOLUTE "${DENER_INSTALL_PYTHONDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(_dener_py_libdir "${CMAKE_INSTALL_FULL_LIBDIR}")  # absolute paths are taken as given
else()
  file(RELATIVE_PATH _dener_py_libdir "/__prefix__/${DENER_INSTALL_PYTHONDIR}/dener"
       "/__prefix__/${CMAKE_INSTALL_LIBDIR}")
endif()
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/_install.py" CONTENT
"# Written by cmake --install: where libdener is, relative to this package's directory.
LIBDIR = \"${_dener_py_libdir}\"
")

install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/dener"
  DESTINATION "${DENER_INSTALL_PYTHONDIR}"
  COMPONENT python
  FILES_MATCHING PATTERN "*.py"
  PATTERN "__pycache__" EXCLUDE
  PATTERN "_install.py" EXCLUDE)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_install.py"
  DESTINATION "${DENER_INSTALL_PYTHONDIR}/dener"
  COMPONENT python)
