# Front ends use only the C ABI (C++ ones through dener.hpp).
add_subdirectory(cpp)
add_subdirectory(cli)
add_subdirectory(render)
