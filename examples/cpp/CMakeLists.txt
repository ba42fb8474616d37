# A standalone project: build it against an installed dener, e.g.
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-example && ./build-example/dener_example_cpp [out_dir]
cmake_minimum_required(VERSION 3.22)
project(dener_example_cpp LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(dener 0.1 REQUIRED COMPONENTS cpp render)

add_executable(dener_example_cpp main.cpp)
# dener::cpp is the header-only wrapper (dener.hpp, render.hpp); it brings dener::dener
# (libdener). render.hpp wraps libdener_render: dener::render.
target_link_libraries(dener_example_cpp PRIVATE dener::cpp dener::render)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(dener_example_cpp PRIVATE -Wall -Wextra -pedantic -Wconversion)
endif()
