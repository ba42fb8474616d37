# dener_boundary: the C ABI's machinery, header-only, shared by the three libraries that expose
# one (libdener, libdener_render, libdener_dds): the exception that carries a dener_status,
# guard(), the per-library thread-local last error, the struct_size rule, and the config tables
# against their C structs (field_c.hpp) and their reflection (field_reflect.hpp). It needs
# dener.h (dener_status) and nothing else: never core/, which render and dds must not see.
# Build-only (nothing is installed): each library compiles the headers into itself.
#
# dener_field: the one header of it that needs nothing but the standard library,
# dener/boundary/field.hpp (the config tables' columns, types, checks and messages). core's
# tables are written with it too, so core links this target, which puts the boundary's
# include directory on its path but not dener.h's: any other boundary header fails to compile
# in core, which keeps core below the C ABI.
add_library(dener_field INTERFACE)
target_include_directories(dener_field INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_library(dener_boundary INTERFACE)
target_include_directories(dener_boundary INTERFACE ${PROJECT_SOURCE_DIR}/capi/include)
target_link_libraries(dener_boundary INTERFACE dener_field)
