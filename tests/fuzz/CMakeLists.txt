# libFuzzer targets (DENER_BUILD_FUZZERS, preset fuzz: clang, ASan + UBSan). Each target is one
# file that says what it covers and asserts; scripts/fuzz.sh runs them with their corpus
# (corpus/<target>/) and dictionary (dict/<target>.dict). `dener_fuzzers` builds them all and
# nothing else of the project (no renderer, no CLI program, no tests).
add_custom_target(dener_fuzzers)

function(dener_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE dener ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  dener_warnings(${name})
  add_dependencies(dener_fuzzers ${name})
endfunction()

dener_fuzzer(fuzz_policy_load)
dener_fuzzer(fuzz_checkpoint_load)
dener_fuzzer(fuzz_run_json)
dener_fuzzer(fuzz_world)
dener_fuzzer(fuzz_deploy)

# The DDS samples: Cyclone's CDR decoding (libddsc) and libdener_dds's conversions
# (frontends/dds/src/decode.hpp, internal), with the generated type descriptors compiled in.
if(DENER_BUILD_DDS)
  find_package(CycloneDDS REQUIRED)
  dener_fuzzer(fuzz_dds_samples dener_dds_idl CycloneDDS::ddsc)
  target_include_directories(fuzz_dds_samples PRIVATE ${PROJECT_SOURCE_DIR}/frontends/dds/src
    ${PROJECT_SOURCE_DIR}/frontends/dds/include)
  get_target_property(_fuzz_idl_sources dener_dds_idl INTERFACE_SOURCES)
  set_source_files_properties(${_fuzz_idl_sources} TARGET_DIRECTORY fuzz_dds_samples PROPERTIES COMPILE_OPTIONS "-w")
endif()

# Writes the binary seeds of corpus/ (policy and checkpoint files, CDR samples, run.json):
#   build/fuzz/tests/fuzz/fuzz_make_seeds tests/fuzz/corpus
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE dener)
if(DENER_BUILD_DDS)
  target_link_libraries(fuzz_make_seeds PRIVATE dener_dds_idl CycloneDDS::ddsc)
  target_compile_definitions(fuzz_make_seeds PRIVATE DENER_FUZZ_WITH_DDS)
endif()
dener_warnings(fuzz_make_seeds)

# The CLI's TOML run-config loader with toml++ compiled in from its headers (not Debian's
# shared library) so that it is instrumented and UBSan sees its TOML_UNREACHABLE. NDEBUG as in
# Debian's build: with assertions on, toml++ 3.3.0 asserts on "[#" (parse_key) where the
# release build reports a parse error (tests/fuzz/regressions/fuzz_run_config_toml/).
find_package(tomlplusplus REQUIRED)
get_target_property(_fuzz_toml_includes tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
add_library(dener_fuzz_cli_config STATIC
  ${PROJECT_SOURCE_DIR}/frontends/cli/config_file.cpp
  ${PROJECT_SOURCE_DIR}/frontends/cli/toml_file.cpp
  ${PROJECT_SOURCE_DIR}/frontends/cli/toml_guard.cpp)
target_include_directories(dener_fuzz_cli_config PUBLIC ${PROJECT_SOURCE_DIR}/frontends/cli ${_fuzz_toml_includes})
target_compile_definitions(dener_fuzz_cli_config PRIVATE TOML_HEADER_ONLY=1)
target_link_libraries(dener_fuzz_cli_config PUBLIC dener::cpp)
dener_fuzzer(fuzz_run_config_toml dener_fuzz_cli_config)
