cmake_minimum_required(VERSION 3.22)

project(dener
  VERSION 0.2.0
  DESCRIPTION "Drone swarms pursuing a learning evader: MPE world, DeNeR networking reward, MADDPG"
  LANGUAGES C CXX)

# The ABI major is the shared library's SOVERSION. Bump it on any incompatible change of dener.h.
set(DENER_ABI_VERSION 2)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Only symbols marked DENER_API leave the shared libraries.
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DENER_WERROR "Treat compiler warnings as errors" OFF)
option(DENER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DENER_BUILD_TESTS "Build the test suite" ON)
option(DENER_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(DENER_NATIVE "Compile for this machine's CPU (-march=native); off for portable packages" ON)
option(DENER_BUILD_DDS "Build libdener_dds (Cyclone DDS) and dener deploy / simproxy" ON)
option(DENER_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang only; preset fuzz)" OFF)

include(GNUInstallDirs)
include(cmake/DenerWarnings.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

if(DENER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DENER_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DENER_BUILD_FUZZERS needs clang (libFuzzer): use the preset fuzz")
  endif()
  # Coverage instrumentation on every library; the targets link libFuzzer (-fsanitize=fuzzer).
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# clang links the sanitizer runtimes into executables only, so a sanitized shared library has
# undefined __asan_* / __sanitizer_cov_* symbols until the program loads it: no --no-undefined.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND (DENER_SANITIZE OR DENER_BUILD_FUZZERS))
  set(DENER_NO_UNDEFINED "")
else()
  set(DENER_NO_UNDEFINED "LINKER:--no-undefined")
endif()
if(DENER_NATIVE)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-march=native>)
endif()

add_subdirectory(core)
add_subdirectory(capi)
add_subdirectory(bindings/cpp)     # dener.hpp, render.hpp: the header-only C++ binding
add_subdirectory(frontends)
if(DENER_BUILD_DDS)
  add_subdirectory(frontends/dds)
endif()
add_subdirectory(bindings/python)  # install rules of the Python package (nothing to build)

if(DENER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DENER_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

include(cmake/DenerInstall.cmake)
