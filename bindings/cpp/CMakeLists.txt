# The C++ binding: header-only RAII wrappers over the C ABI (dener.hpp over dener.h, render.hpp
# over render.h). Like the Python and Rust bindings it uses the C ABI only.
add_library(dener_cpp INTERFACE)
add_library(dener::cpp ALIAS dener_cpp)
target_include_directories(dener_cpp INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dener_cpp INTERFACE dener)
target_compile_features(dener_cpp INTERFACE cxx_std_20)
