# The Rust bindings (bindings/rust: cargo test of dener-sys and dener, doc tests included) and
# examples/rust, built with cargo against the libdener and libdener_render of this build
# (label rust). Registered only when a cargo is on PATH; whichever is found is used and printed.
#
# Skipped under DENER_SANITIZE: the libraries are then built with -fsanitize=address,undefined
# and need the ASan runtime loaded before anything else, which a Rust program does not do (stable
# rustc cannot build with sanitizers, and LD_PRELOADing libasan into an uninstrumented Rust
# harness gives reports about the harness, not about the bindings). The Release build (preset ci)
# runs these tests; the sanitizers cover the C ABI through the C and C++ tests.
if(DENER_SANITIZE)
  message(STATUS "Rust binding tests: skipped under DENER_SANITIZE")
  return()
endif()

find_program(DENER_CARGO cargo)
if(NOT DENER_CARGO)
  message(STATUS "Rust binding tests: no cargo on PATH, not registered")
  return()
endif()
execute_process(COMMAND ${DENER_CARGO} --version
  OUTPUT_VARIABLE _dener_cargo_version OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
message(STATUS "Rust binding tests: ${DENER_CARGO} (${_dener_cargo_version})")

# layout_probe.c compiled by the project's C compiler from this tree's headers: dener-sys's
# layout test compares the Rust structs with what it prints. Linked only for the include dirs.
add_executable(dener_rust_layout_probe ${PROJECT_SOURCE_DIR}/bindings/rust/dener-sys/tests/layout_probe.c)
target_link_libraries(dener_rust_layout_probe PRIVATE dener_render dener)
set_target_properties(dener_rust_layout_probe PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(dener_rust_layout_probe PRIVATE -Wall -Wextra -pedantic -Werror)

# One cargo target directory in the build tree for both tests (the example reuses the crates'
# artifacts); the RESOURCE_LOCK keeps ctest -j from running them at once on cargo's lock. The
# build scripts find the libraries by directory and record them as rpaths: no LD_LIBRARY_PATH.
# --locked: the committed Cargo.lock files are used as they are, never rewritten in the tree.
set(_dener_cargo_env
  "CARGO_TARGET_DIR=${CMAKE_CURRENT_BINARY_DIR}/cargo-target"
  "DENER_LIB_DIR=$<TARGET_FILE_DIR:dener>"
  "DENER_RENDER_LIB_DIR=$<TARGET_FILE_DIR:dener_render>"
  "DENER_LAYOUT_PROBE=$<TARGET_FILE:dener_rust_layout_probe>")
if(DENER_WERROR)
  list(APPEND _dener_cargo_env "RUSTFLAGS=-D warnings")
endif()

add_test(NAME rust_cargo_test
  COMMAND ${CMAKE_COMMAND} -E env ${_dener_cargo_env}
    ${DENER_CARGO} test --offline --locked --workspace
      --manifest-path ${PROJECT_SOURCE_DIR}/bindings/rust/Cargo.toml)

# Trains, evaluates and draws; any failed dener call makes it exit non-zero.
add_test(NAME rust_example
  COMMAND ${CMAKE_COMMAND} -E env ${_dener_cargo_env}
    ${DENER_CARGO} run --offline --locked
      --manifest-path ${PROJECT_SOURCE_DIR}/examples/rust/Cargo.toml
      -- 300 --snapshot ${CMAKE_CURRENT_BINARY_DIR}/rust_example_snapshot.png)

# Long timeouts: the first run compiles the crates (about a minute on a busy 2-core machine).
set_tests_properties(rust_cargo_test rust_example PROPERTIES
  LABELS rust
  TIMEOUT 900
  RESOURCE_LOCK dener_cargo_target
  ENVIRONMENT_MODIFICATION "DISPLAY=unset:")
