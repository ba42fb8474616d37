# The boundary machinery libdener, libdener_render and libdener_dds share (header-only).
add_subdirectory(boundary)

# libdener: the C ABI of core. Only dener_* symbols are exported (hidden visibility plus a
# linker version script), and SOVERSION is the ABI major.
add_library(dener SHARED
  src/convert.cpp
  src/reflect_api.cpp
  src/status.cpp
  src/vecenv_api.cpp
  src/trainer_api.cpp
  src/world_api.cpp
  src/deploy_api.cpp
  src/eval_api.cpp
  src/records.cpp
  src/run_api.cpp
)
add_library(dener::dener ALIAS dener)
target_include_directories(dener PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dener PRIVATE $<BUILD_INTERFACE:dener_core> $<BUILD_INTERFACE:dener_boundary>)
target_compile_definitions(dener PRIVATE DENER_BUILDING_LIBRARY)
set_target_properties(dener PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${DENER_ABI_VERSION}
  EXPORT_NAME dener)
# Keep the static core's and the C++ runtime's symbols out of the dynamic symbol table.
target_link_options(dener PRIVATE
  "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/dener.map"
  "LINKER:--exclude-libs,ALL"
  ${DENER_NO_UNDEFINED})
set_property(TARGET dener APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dener.map)
dener_warnings(dener)
