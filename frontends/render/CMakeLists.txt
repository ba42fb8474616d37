# libdener_render: the offscreen OpenCV renderer, with its own C ABI in include/dener/render.h.
# A front end: it uses only the C ABI of libdener (dener.h), never core/. Only dener_render_*
# symbols are exported (hidden visibility plus a linker version script); SOVERSION is its ABI
# major (DENER_RENDER_ABI_VERSION in render.h).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)

set(DENER_RENDER_ABI_VERSION 2)

add_library(dener_render SHARED
  src/api.cpp
  src/common.cpp
  src/draw.cpp
  src/io.cpp
  src/options.cpp
)
add_library(dener::render ALIAS dener_render)
target_include_directories(dener_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# render.h includes dener.h, so libdener is part of the interface.
target_link_libraries(dener_render
  PUBLIC dener
  PRIVATE $<BUILD_INTERFACE:dener_boundary> opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_compile_definitions(dener_render PRIVATE DENER_RENDER_BUILDING_LIBRARY)
set_target_properties(dener_render PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${DENER_RENDER_ABI_VERSION}
  EXPORT_NAME render
  # The installed library finds libdener next to it in any prefix.
  INSTALL_RPATH "$ORIGIN")
target_link_options(dener_render PRIVATE
  "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/dener_render.map"
  "LINKER:--exclude-libs,ALL"
  ${DENER_NO_UNDEFINED})
set_property(TARGET dener_render APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dener_render.map)
dener_warnings(dener_render)

# Installed into the project's CMake package as dener::render (export set denerTargets of
# cmake/DenerInstall.cmake, same components as libdener).
install(TARGETS dener_render
  EXPORT denerTargets
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT runtime NAMELINK_COMPONENT development
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT runtime)
install(FILES include/dener/render.h
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/dener"
  COMPONENT development)
