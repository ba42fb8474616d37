# libdener_dds: the Cyclone DDS front end (setpoints out, poses in, emergency stop), with its
# own C ABI in include/dener/dds.h. A front end: it uses only dener.h's types, never core/.
# The wire types are compiled from idl/*.idl by Cyclone's idlc at build time (Debian:
# cyclonedds-tools); nothing generated is committed. Only dener_dds_* symbols are exported
# (hidden visibility plus a linker version script, as libdener_render); the generated type
# descriptors stay inside. SOVERSION is its ABI major (DENER_DDS_ABI_VERSION in dds.h).
find_package(CycloneDDS REQUIRED)   # Debian: cyclonedds-dev; provides idlc_generate()

set(DENER_DDS_ABI_VERSION 2)

# @final is written in the IDL itself; -x final makes it the default for anything added later.
idlc_generate(TARGET dener_dds_idl
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/dener_native.idl ${CMAKE_CURRENT_SOURCE_DIR}/idl/dener_ros2.idl
  DEFAULT_EXTENSIBILITY final)

add_library(dener_dds SHARED
  src/api.cpp
  src/node.cpp
  src/options.cpp
  src/security.cpp
  src/services.cpp
  src/support.cpp
)
# DDS Security: Cyclone dlopens its plugins by name, and Debian installs them off the loader's
# path (libddsc0debian/); the folder found here is tried first (security.cpp). Without the
# plugins, a secured node fails to create its participant, saying so.
find_file(DENER_DDS_SECURITY_AUTH_PLUGIN libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} /usr/lib
  NO_DEFAULT_PATH)
add_library(dener::dds ALIAS dener_dds)
target_include_directories(dener_dds PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# dds.h includes dener.h (its status codes), so libdener is part of the interface.
target_link_libraries(dener_dds
  PUBLIC dener
  PRIVATE $<BUILD_INTERFACE:dener_dds_idl> $<BUILD_INTERFACE:dener_boundary> CycloneDDS::ddsc)
target_compile_definitions(dener_dds PRIVATE DENER_DDS_BUILDING_LIBRARY)
if(DENER_DDS_SECURITY_AUTH_PLUGIN)
  get_filename_component(_dener_dds_plugin_dir ${DENER_DDS_SECURITY_AUTH_PLUGIN} DIRECTORY)
  target_compile_definitions(dener_dds PRIVATE DENER_DDS_SECURITY_PLUGIN_DIR="${_dener_dds_plugin_dir}")
else()
  message(WARNING "Cyclone DDS's security plugins (libdds_security_auth.so) not found: secured DDS nodes will fail")
endif()
set_target_properties(dener_dds PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${DENER_DDS_ABI_VERSION}
  EXPORT_NAME dds
  INSTALL_RPATH "$ORIGIN")
target_link_options(dener_dds PRIVATE
  "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/dener_dds.map"
  ${DENER_NO_UNDEFINED})
set_property(TARGET dener_dds APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dener_dds.map)
# dener-dds.pc's Libs.private (cmake/DenerInstall.cmake, where CycloneDDS::ddsc is not visible):
# -lddsc, with its folder when the linker does not search it anyway.
set(_dener_dds_libs_private "-lddsc")
get_target_property(_dener_ddsc_location CycloneDDS::ddsc LOCATION)
if(_dener_ddsc_location)
  get_filename_component(_dener_ddsc_dir "${_dener_ddsc_location}" DIRECTORY)
  if(NOT _dener_ddsc_dir IN_LIST CMAKE_C_IMPLICIT_LINK_DIRECTORIES)
    set(_dener_dds_libs_private "-L${_dener_ddsc_dir} -lddsc")
  endif()
endif()
set_property(TARGET dener_dds PROPERTY DENER_PC_LIBS_PRIVATE "${_dener_dds_libs_private}")
dener_warnings(dener_dds)
# The generated C is Cyclone's, not ours: compiled into the library without our warning flags.
get_target_property(_dener_dds_idl_sources dener_dds_idl INTERFACE_SOURCES)
set_source_files_properties(${_dener_dds_idl_sources} PROPERTIES COMPILE_OPTIONS "-w")

install(TARGETS dener_dds
  EXPORT denerTargets
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT runtime NAMELINK_COMPONENT development
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT runtime)
install(FILES include/dener/dds.h
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/dener"
  COMPONENT development)
install(FILES config/loopback.xml
  DESTINATION "${CMAKE_INSTALL_DATADIR}/dener/dds"
  COMPONENT runtime)
