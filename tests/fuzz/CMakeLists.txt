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
