# dener_boundary: the C ABI's machinery, header-only, shared by the three libraries that expose
# one (libdener, libdener_render, libdener_dds): the exception that carries a dener_status,
# guard(), the per-library thread-local last error, and the struct_size rule. It needs dener.h
# (dener_status) and nothing else: never core/, which render and dds must not see. Build-only
# (nothing is installed): each library compiles the headers into itself.
add_library(dener_boundary INTERFACE)
target_include_directories(dener_boundary INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/capi/include)
