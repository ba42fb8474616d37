# cmake --install into a fresh prefix under the build tree, then build examples/c and
# examples/cpp against the installed copy, each twice: with CMake (find_package(dener)) and with
# the compiler + pkg-config. All four programs must run, print finite evaluation distances and
# write a valid snapshot PNG (checked by check_png.py). With libdener_dds built, dds_pkgconfig.c
# is built with pkg-config's dener-dds flags alone and brings up a node on the installed
# loopback configuration.
find_program(DENER_PKG_CONFIG NAMES pkg-config pkgconf)
if(NOT DENER_PKG_CONFIG)
  set(DENER_PKG_CONFIG pkg-config)  # the script reports that it is missing
endif()
find_program(DENER_PYTHON3 NAMES python3)
if(NOT DENER_PYTHON3)
  set(DENER_PYTHON3 python3)
endif()

# Where DenerInstall.cmake puts the package files. It is include()d after the tests, so on a
# first configure its cache variables do not exist yet: use the same defaults then.
if(DEFINED DENER_INSTALL_CMAKEDIR)
  set(_dener_cmakedir "${DENER_INSTALL_CMAKEDIR}")
else()
  set(_dener_cmakedir "${CMAKE_INSTALL_LIBDIR}/cmake/dener")
endif()
if(DEFINED DENER_INSTALL_PKGCONFIGDIR)
  set(_dener_pkgconfigdir "${DENER_INSTALL_PKGCONFIGDIR}")
else()
  set(_dener_pkgconfigdir "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
endif()

# A sanitized libdener needs the ASan/UBSan runtime in the program that loads it: build the
# examples with the same flags as the library (see DENER_SANITIZE in the top-level CMakeLists).
set(_dener_example_flags "")
if(DENER_SANITIZE)
  set(_dener_example_flags "-fsanitize=address,undefined -fno-omit-frame-pointer")
endif()

# DDS_ABI: libdener_dds's SOVERSION, or empty when it is not built (the script then skips it).
set(_dener_dds_abi "")
if(DENER_BUILD_DDS)
  set(_dener_dds_abi "$<TARGET_PROPERTY:dener_dds,SOVERSION>")
endif()

add_test(NAME install_and_build_examples
  COMMAND ${CMAKE_COMMAND} -E env
    "CMAKE=${CMAKE_COMMAND}"
    "GENERATOR=${CMAKE_GENERATOR}"
    "MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
    "BUILD_DIR=${PROJECT_BINARY_DIR}"
    "CONFIG=$<CONFIG>"
    "WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_and_build_examples"
    "SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "CC=${CMAKE_C_COMPILER}"
    "CXX=${CMAKE_CXX_COMPILER}"
    "PKG_CONFIG=${DENER_PKG_CONFIG}"
    "PYTHON=${DENER_PYTHON3}"
    "LIBDIR=${CMAKE_INSTALL_LIBDIR}"
    "INCLUDEDIR=${CMAKE_INSTALL_INCLUDEDIR}"
    "PKGCONFIGDIR=${_dener_pkgconfigdir}"
    "CMAKEDIR=${_dener_cmakedir}"
    "VERSION=${PROJECT_VERSION}"
    "ABI=${DENER_ABI_VERSION}"
    "RENDER_ABI=$<TARGET_PROPERTY:dener_render,SOVERSION>"
    "DDS_ABI=${_dener_dds_abi}"
    "EXTRA_FLAGS=${_dener_example_flags}"
    sh ${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_examples.sh)
set_tests_properties(install_and_build_examples PROPERTIES
  LABELS install
  TIMEOUT 600)
