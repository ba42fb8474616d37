find_package(GTest REQUIRED)
include(GoogleTest)

# Test data copied from ../shared/reference (the project tests without ../shared).
set(DENER_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_subdirectory(unit)   # core, against the reference vectors (GoogleTest)
add_subdirectory(capi)   # the C ABI from plain C99, and the exported-symbol check
add_subdirectory(cpp)    # dener.hpp
add_subdirectory(cli)    # the dener program
add_subdirectory(render) # libdener_render: pixel-level checks, offscreen (DISPLAY unset)
add_subdirectory(python) # the Python binding under pytest, with /usr/bin/python3
if(DENER_BUILD_DDS)
  add_subdirectory(dds)  # libdener_dds, dener deploy + simproxy on loopback
endif()
add_subdirectory(abi)    # libdener and libdener_render against the ABI baselines in abi/
add_subdirectory(install) # cmake --install, then build examples/c and examples/cpp with CMake and pkg-config
add_subdirectory(rust)   # bindings/rust and examples/rust with cargo (when cargo is found)
if(DENER_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
