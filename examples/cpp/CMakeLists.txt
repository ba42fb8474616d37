# A standalone project: build it against an installed dener, e.g.
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-example && ./build-example/dener_example_cpp
cmake_minimum_required(VERSION 3.22)
project(dener_example_cpp LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(dener REQUIRED)

add_executable(dener_example_cpp main.cpp)
# dener::cpp is the header-only wrapper; it brings dener::dener (libdener) with it.
target_link_libraries(dener_example_cpp PRIVATE dener::cpp)
