# The C ABI from plain C99 (every entry point, every error path), and the exported-symbol check.

# A test program in strict C99, warnings as errors: what a C caller of the headers compiles.
function(dener_c99_test_executable target source)
  add_executable(${target} ${source})
  set_target_properties(${target} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -std=c99 -Wall -Wextra -pedantic -Werror)
endfunction()

dener_c99_test_executable(dener_capi_test test_capi.c)
# Only the shared library: the test sees dener.h and nothing of core. libm for sqrt/sin.
target_link_libraries(dener_capi_test PRIVATE dener m)
add_test(NAME capi_c99 COMMAND dener_capi_test)
# Pass/fail is the exit status (non-zero on any failed check, a crash, or a sanitizer report).
set_tests_properties(capi_c99 PROPERTIES LABELS capi)

# libdener exports dener_* symbols only (plus the version node DENER_2), at least 25 of them,
# and every function dener.h declares.
add_test(NAME capi_exported_symbols
  COMMAND ${CMAKE_COMMAND}
    -DLIBRARY=$<TARGET_FILE:dener>
    -DNM=${CMAKE_NM}
    -DHEADER=${PROJECT_SOURCE_DIR}/capi/include/dener/dener.h
    -DMIN_SYMBOLS=25
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
set_tests_properties(capi_exported_symbols PROPERTIES LABELS capi)

# The deployment controller's C ABI from C99: every dener_deploy_* error path, rejected poses
# leave the controller unchanged, and tick allocates nothing (this program's malloc counter).
dener_c99_test_executable(dener_deploy_c_test test_deploy_c.c)
target_link_libraries(dener_deploy_c_test PRIVATE dener m)
add_test(NAME capi_deploy_c99 COMMAND dener_deploy_c_test)
set_tests_properties(capi_deploy_c99 PROPERTIES LABELS capi)

# The learner's entry points (dener_trainer_*, dener_policy_*) from plain C99: every error path,
# with files written to (and removed from) a scratch directory in the build tree.
dener_c99_test_executable(dener_trainer_c_test test_trainer_c.c)
target_link_libraries(dener_trainer_c_test PRIVATE dener m)
add_test(NAME capi_trainer_c99 COMMAND dener_trainer_c_test ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(capi_trainer_c99 PROPERTIES LABELS capi)

# A trainer whose training diverged (fuzz_checkpoint_load's input, a checkpoint of huge finite
# parameters): no NaN action as DENER_OK, no file written that would not load.
dener_c99_test_executable(dener_trainer_diverged_c_test test_trainer_diverged_c.c)
target_link_libraries(dener_trainer_diverged_c_test PRIVATE dener m)
add_test(NAME capi_trainer_diverged_c99 COMMAND dener_trainer_diverged_c_test
  ${PROJECT_SOURCE_DIR}/tests/fuzz/regressions/fuzz_checkpoint_load/diverging_huge_parameters.safetensors
  ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(capi_trainer_diverged_c99 PROPERTIES LABELS capi)

# Evaluation (dener_eval_config_default, dener_policy_evaluate) from plain C99: every error path,
# outputs untouched on error, the callback's contract; a policy file in a scratch directory.
dener_c99_test_executable(dener_eval_c_test test_eval_c.c)
target_link_libraries(dener_eval_c_test PRIVATE dener m)
add_test(NAME capi_eval_c99 COMMAND dener_eval_c_test ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(capi_eval_c99 PROPERTIES LABELS capi)

# Run directories (dener_run_*, dener_eval_report_json) from plain C99: every error path and what
# a rejected call leaves as it was; then that a run stopped and continued (destroy, open, train)
# leaves byte-identical checkpoint and policy files and the same metrics.csv rows as a run trained
# in one go, with a torn metrics.csv row cut on resume.
foreach(name run run_resume)
  dener_c99_test_executable(dener_${name}_c_test test_${name}_c.c)
  target_link_libraries(dener_${name}_c_test PRIVATE dener m)
  add_test(NAME capi_${name}_c99 COMMAND dener_${name}_c_test ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(capi_${name}_c99 PROPERTIES LABELS capi)
endforeach()

# One boundary for the three libraries from plain C99: every *_default, output and input struct
# of libdener, libdener_render and libdener_dds follows the same struct_size rule, and a failing
# call of each sets only its own last error. libdener_dds only when it is built.
dener_c99_test_executable(dener_boundary_c_test test_boundary_c.c)
target_link_libraries(dener_boundary_c_test PRIVATE dener dener_render)
set(_dener_boundary_labels capi render)
if(DENER_BUILD_DDS)
  target_link_libraries(dener_boundary_c_test PRIVATE dener_dds)
  target_compile_definitions(dener_boundary_c_test PRIVATE DENER_TEST_DDS)
  list(APPEND _dener_boundary_labels dds)
endif()
add_test(NAME capi_boundary_c99 COMMAND dener_boundary_c_test)
set_tests_properties(capi_boundary_c99 PROPERTIES LABELS "${_dener_boundary_labels}"
  ENVIRONMENT_MODIFICATION "DISPLAY=unset:")

# The front ends' options described by their libraries (dener_render_options_field_*, and
# dener_dds_options_field_* when libdener_dds is built) from plain C99: every member against
# this compiler's offsetof and sizeof, the defaults against *_options_default, each bound, and
# the error paths.
dener_c99_test_executable(dener_options_fields_c_test test_options_fields_c.c)
target_link_libraries(dener_options_fields_c_test PRIVATE dener dener_render)
set(_dener_options_labels capi render)
if(DENER_BUILD_DDS)
  target_link_libraries(dener_options_fields_c_test PRIVATE dener_dds)
  target_compile_definitions(dener_options_fields_c_test PRIVATE DENER_TEST_DDS)
  list(APPEND _dener_options_labels dds)
endif()
add_test(NAME capi_options_fields_c99 COMMAND dener_options_fields_c_test)
set_tests_properties(capi_options_fields_c99 PROPERTIES LABELS "${_dener_options_labels}"
  ENVIRONMENT_MODIFICATION "DISPLAY=unset:")

# Copying a world through the C ABI from plain C99 (issue 16): dener_world_counters_set's errors,
# a copy made from config, state and counters continues bit-identically (steps and the next
# reset) under both integration orders, and dener_world_info / dener_world_config at 0.2's sizes.
dener_c99_test_executable(dener_world_copy_c_test test_world_copy_c.c)
target_link_libraries(dener_world_copy_c_test PRIVATE dener m)
add_test(NAME capi_world_copy_c99 COMMAND dener_world_copy_c_test)
set_tests_properties(capi_world_copy_c99 PROPERTIES LABELS capi)
