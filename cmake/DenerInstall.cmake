# Install rules: libdener (with its SOVERSION symlinks), the C and C++ headers, a relocatable
# CMake package (find_package(dener) -> dener::dener, dener::cpp, ...) and dener.pc, dener-render.pc
# and (when libdener_dds is built) dener-dds.pc.
#
# dener_core is a private static library linked into libdener through $<BUILD_INTERFACE:...>;
# it is never installed and never appears in the exported targets.
#
# Works with any prefix, given at configure time (CMAKE_INSTALL_PREFIX) or at install time
# (cmake --install <build> --prefix <dir>, DESTDIR=...): the CMake package and dener.pc locate
# the prefix relative to their own installed location.
include(CMakePackageConfigHelpers)

set(DENER_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/dener"
  CACHE STRING "Where denerConfig.cmake is installed, relative to the prefix")
set(DENER_INSTALL_PKGCONFIGDIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig"
  CACHE STRING "Where dener.pc is installed, relative to the prefix")
mark_as_advanced(DENER_INSTALL_CMAKEDIR DENER_INSTALL_PKGCONFIGDIR)

# The header-only C++ wrapper is dener::cpp in the installed package, as in the build tree.
set_target_properties(dener_cpp PROPERTIES EXPORT_NAME cpp)

install(TARGETS dener dener_cpp
  EXPORT denerTargets
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT runtime NAMELINK_COMPONENT development
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT runtime)
# (The include directory comes with the targets' own $<INSTALL_INTERFACE:include>.)

# Headers: the C ABI (dener.h and any future dener/*.h) and the C++ wrapper (dener/*.hpp).
install(DIRECTORY "${PROJECT_SOURCE_DIR}/capi/include/dener/"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/dener"
  COMPONENT development
  FILES_MATCHING PATTERN "*.h")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/bindings/cpp/include/dener/"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/dener"
  COMPONENT development
  FILES_MATCHING PATTERN "*.hpp")

# CMake package
install(EXPORT denerTargets
  NAMESPACE dener::
  FILE denerTargets.cmake
  DESTINATION "${DENER_INSTALL_CMAKEDIR}"
  COMPONENT development)
configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/denerConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/denerConfig.cmake"
  INSTALL_DESTINATION "${DENER_INSTALL_CMAKEDIR}")
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/denerConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}"
  COMPATIBILITY SameMajorVersion)
install(FILES
  "${PROJECT_BINARY_DIR}/denerConfig.cmake"
  "${PROJECT_BINARY_DIR}/denerConfigVersion.cmake"
  DESTINATION "${DENER_INSTALL_CMAKEDIR}"
  COMPONENT development)

# pkg-config. ${pcfiledir} makes the file relocatable: the prefix is found from where dener.pc
# lies. Absolute libdir/includedir (e.g. -DCMAKE_INSTALL_LIBDIR=/opt/lib) are written as given.
if(IS_ABSOLUTE "${DENER_INSTALL_PKGCONFIGDIR}")
  set(DENER_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH _dener_pc_up "/__prefix__/${DENER_INSTALL_PKGCONFIGDIR}" "/__prefix__")
  string(REGEX REPLACE "/$" "" _dener_pc_up "${_dener_pc_up}")
  set(DENER_PC_PREFIX "\${pcfiledir}/${_dener_pc_up}")
endif()
foreach(_dener_dir LIBDIR INCLUDEDIR DATADIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${_dener_dir}}")
    set(DENER_PC_${_dener_dir} "${CMAKE_INSTALL_${_dener_dir}}")
  else()
    set(DENER_PC_${_dener_dir} "\${prefix}/${CMAKE_INSTALL_${_dener_dir}}")
  endif()
endforeach()
configure_file("${PROJECT_SOURCE_DIR}/cmake/dener.pc.in" "${PROJECT_BINARY_DIR}/dener.pc" @ONLY)
# dener-render.pc: the renderer (it requires dener, so --libs dener-render gives both).
configure_file("${PROJECT_SOURCE_DIR}/cmake/dener-render.pc.in" "${PROJECT_BINARY_DIR}/dener-render.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/dener.pc" "${PROJECT_BINARY_DIR}/dener-render.pc"
  DESTINATION "${DENER_INSTALL_PKGCONFIGDIR}"
  COMPONENT development)
# dener-dds.pc: the DDS front end (it requires dener: dds.h includes dener.h). dds.h includes no
# Cyclone header, so consumers need none of Cyclone's flags, and libdener_dds (shared only)
# carries its own DT_NEEDED on libddsc: Cyclone is Libs.private (for --static), not
# Requires.private, which would make every `pkg-config --cflags dener-dds` fail where Cyclone's
# development files (CycloneDDS.pc) are not installed and hand its -DDDS_NDEBUG to consumers.
if(TARGET dener_dds)
  get_target_property(DENER_PC_DDS_ABI dener_dds SOVERSION)
  get_target_property(DENER_PC_DDS_LIBS_PRIVATE dener_dds DENER_PC_LIBS_PRIVATE)  # frontends/dds
  configure_file("${PROJECT_SOURCE_DIR}/cmake/dener-dds.pc.in" "${PROJECT_BINARY_DIR}/dener-dds.pc" @ONLY)
  install(FILES "${PROJECT_BINARY_DIR}/dener-dds.pc"
    DESTINATION "${DENER_INSTALL_PKGCONFIGDIR}"
    COMPONENT development)
endif()
