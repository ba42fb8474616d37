# Front ends use only the C ABI (C++ ones through dener.hpp, bindings/cpp).
add_subdirectory(cli)
add_subdirectory(render)
