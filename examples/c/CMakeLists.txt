# Standalone: builds against an installed dener.
#   cmake -S examples/c -B build-example -DCMAKE_PREFIX_PATH=<dener prefix>
#   cmake --build build-example && ./build-example/dener_example_c [out_dir]
cmake_minimum_required(VERSION 3.22)
project(dener_example_c C)

# c: libdener (dener/dener.h); render: libdener_render (dener/render.h).
find_package(dener 0.1 REQUIRED COMPONENTS c render)

add_executable(dener_example_c main.c)
set_target_properties(dener_example_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(dener_example_c PRIVATE dener::dener dener::render)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(dener_example_c PRIVATE -Wall -Wextra -pedantic)
endif()
