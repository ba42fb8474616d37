# Tests of the `dener` program (ctest -L cli). The program is driven as a user would: exit
# statuses and messages through run_cli.cmake, JSON output through small Python scripts.
set(DENER_CLI_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
set(DENER_CLI_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(DENER_CONFIGS ${PROJECT_SOURCE_DIR}/examples/configs)
set(dener_cli_tests)

# dener_cli_test(NAME RC REGEX ARGS...): run `dener ARGS...`, expect exit status RC and REGEX
# in the output (an empty REGEX checks the status only).
function(dener_cli_test name rc regex)
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} -DEXPECT_RC=${rc} "-DEXPECT_REGEX=${regex}" -P ${DENER_CLI_DRIVER}
            -- $<TARGET_FILE:dener_cli> ${ARGN}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set(dener_cli_tests ${dener_cli_tests} cli.${name} PARENT_SCOPE)
endfunction()

dener_cli_test(version 0 "dener [0-9]+\\.[0-9]+\\.[0-9]+.*ABI version [0-9]+" version)
dener_cli_test(help 0 "sim.*train.*eval.*render.*bench.*version" --help)
dener_cli_test(render_help 0 "RUN_DIR\\|POLICY.*--seed.*--out.*--what.*snapshot.*trajectory.*video" render --help)
dener_cli_test(train_help 0 "--set KEY=VALUE.*--out DIR.*--resume.*--episodes" train --help)
dener_cli_test(eval_help 0 "RUN_DIR\\|POLICY.*--episodes.*--seed.*--json" eval --help)
dener_cli_test(sim_help 0 "--set KEY=VALUE.*--episodes.*--policy.*--json" sim --help)
dener_cli_test(no_subcommand 2 "dener: error: .*subcommand" "")
dener_cli_test(bad_option 2 "dener: error: .*--frobnicate" sim --frobnicate)
dener_cli_test(bad_policy 2 "dener: error: --policy" sim --policy sneaky)
dener_cli_test(bad_episodes 2 "dener: error: --episodes" sim --episodes 0)
dener_cli_test(bad_seed 2 "dener: error: --seed: '-1'" sim --seed -1)
dener_cli_test(sim_defaults 0 "distance of the pursuers to the evader.*mean reward per agent and step" sim --episodes 1)
dener_cli_test(bench_quick 0 "env steps/s.*vecenv B=256.*2 threads.*N = 10000" bench --quick)

# Every example config loads and runs (the paper's with its 10 + 1 agents and 3 obstacles).
file(GLOB example_configs CONFIGURE_DEPENDS ${DENER_CONFIGS}/*.toml)
foreach(cfg IN LISTS example_configs)
  get_filename_component(stem ${cfg} NAME_WE)
  if(stem MATCHES "^paper_")
    dener_cli_test(example.${stem} 0 "10 pursuers, 1 evader, 3 obstacles" sim ${cfg} --episodes 1)
  else()
    dener_cli_test(example.${stem} 0 "[0-9]+ pursuers, [0-9]+ evaders?, [0-9]+ obstacles" sim ${cfg} --episodes 1)
  endif()
endforeach()

# Every example sweep expands: its points' configs are built and checked (--dry-run).
file(GLOB example_sweeps CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/sweeps/*.toml)
foreach(spec IN LISTS example_sweeps)
  get_filename_component(stem ${spec} NAME_WE)
  dener_cli_test(example_sweep.${stem} 0 "[0-9]+ points from .*configs/" sweep ${spec}
                 --out ${CMAKE_CURRENT_BINARY_DIR}/never_made --dry-run --executor slurm)
endforeach()

dener_cli_test(report.no_sweep 2 "dener: error: .*no_such_sweep/sweep\\.json: no sweep here" report
               ${CMAKE_CURRENT_BINARY_DIR}/no_such_sweep)

# Bad configs: exit status 2 and a message naming the key.
dener_cli_test(config.unknown_key 2
  "dener: error: config: .*unknown_key\\.toml:3:[0-9]+: unknown key 'world\\.n_pursuer' \\(did you mean 'world\\.n_pursuers'\\?\\)"
  sim ${DENER_CLI_DATA}/unknown_key.toml)
dener_cli_test(config.wrong_type 2 "dener: error: config: .*key 'world\\.n_pursuers' must be an integer, not a string"
  sim ${DENER_CLI_DATA}/wrong_type.toml)
dener_cli_test(config.bad_enum 2 "dener: error: config: .*key 'world\\.protocol' = \"knm\" is not one of \"none\", \"cr\", \"knn\""
  sim ${DENER_CLI_DATA}/bad_enum.toml)
dener_cli_test(config.invalid_value 2 "dener: error: config: .*key 'world\\.n_pursuers'.*n_pursuers = 0"
  sim ${DENER_CLI_DATA}/invalid_value.toml)
dener_cli_test(config.unknown_table 2 "dener: error: config: .*unknown table \\[wrold\\] \\(did you mean \\[world\\]\\?\\)"
  sim ${DENER_CLI_DATA}/unknown_table.toml)
dener_cli_test(config.directory 2 "dener: error: config: .*: is a directory, not a config file"
  sim ${DENER_CLI_DATA})
# TOML that Debian's toml++ 3.3.0 must not see (toml_guard.hpp): refused with line and column.
dener_cli_test(config.non_ascii_after_value 2
  "dener: error: config: .*non_ascii_after_value\\.toml:3:15: the non-ASCII character U\\+00ED outside a string or comment"
  sim ${DENER_CLI_DATA}/non_ascii_after_value.toml)
dener_cli_test(config.nul_byte 2 "dener: error: config: .*nul_in_header\\.toml:1:5: a NUL byte"
  sim ${DENER_CLI_DATA}/nul_in_header.toml)
dener_cli_test(config.invalid_utf8 2 "dener: error: config: .*invalid_utf8\\.toml:2:31: invalid UTF-8"
  sim ${DENER_CLI_DATA}/invalid_utf8.toml)
# ... and non-ASCII where TOML allows it passes the guard: a string reaches the key's own check,
# a comment is ignored.
dener_cli_test(config.non_ascii_in_string 2 "key 'world\\.protocol' = \"knń\" is not one of"
  sim ${DENER_CLI_DATA}/non_ascii_in_string.toml)
dener_cli_test(config.non_ascii_in_comment 0 "4 pursuers, 1 evader"
  sim ${DENER_CLI_DATA}/non_ascii_in_comment.toml --episodes 1)
dener_cli_test(set.non_ascii_value 2 "key 'world\\.protocol' = \"knń\" is not one of"
  sim "--set=world.protocol=knń")
dener_cli_test(config.short_array 2 "dener: error: config: .*key 'world\\.np_weights' must have 3 numbers"
  sim ${DENER_CLI_DATA}/short_array.toml)
dener_cli_test(config.syntax_error 2 "dener: error: config: .*syntax_error\\.toml:[0-9]+:[0-9]+: "
  sim ${DENER_CLI_DATA}/syntax_error.toml)
dener_cli_test(config.missing_file 2 "dener: error: config: .*no_such_file\\.toml"
  sim ${DENER_CLI_DATA}/no_such_file.toml)
# The same checks for --set.
dener_cli_test(set.unknown_key 2 "dener: error: config: --set world\\.n_pursuer=3: unknown key 'world\\.n_pursuer' \\(did you mean 'world\\.n_pursuers'\\?\\)"
  sim --set world.n_pursuer=3)
dener_cli_test(set.missing_table 2 "unknown key 'n_pursuers' \\(did you mean 'world\\.n_pursuers'\\?\\)"
  sim --set n_pursuers=3)
dener_cli_test(set.wrong_type 2 "key 'world\\.arena_half_size' must be a number, not a string"
  sim --set world.arena_half_size=big)
dener_cli_test(set.bad_enum 2 "key 'world\\.obs_mode' = \"global\" is not one of \"mpe\", \"local\""
  sim --set world.obs_mode=global)
dener_cli_test(set.bad_integration 2 "key 'world\\.integration' = \"mpe3\" is not one of \"openai\", \"mpe2\""
  sim --set world.integration=mpe3)
dener_cli_test(set.invalid_value 2 "key 'world\\.n_pursuers'.*n_pursuers = 0"
  sim --set world.n_pursuers=0)
dener_cli_test(set.out_of_range 2 "key 'world\\.n_pursuers' = 4294967296 does not fit a 32-bit integer"
  sim --set world.n_pursuers=4294967296)
dener_cli_test(set.syntax 2 "--set oops: expected key=value" sim --set oops)
dener_cli_test(set.overrides_file 0 "4 pursuers, 1 evader, 3 obstacles"
  sim ${DENER_CONFIGS}/paper_2m_knn.toml --set world.n_pursuers=4 --episodes 1)
# [train] and [eval] keys: the same checks, for files and --set.
dener_cli_test(train.unknown_key_file 2
  "dener: error: config: .*unknown_train_key\\.toml:5:[0-9]+: unknown key 'train\\.batch_sise' \\(did you mean 'train\\.batch_size'\\?\\)"
  train ${DENER_CLI_DATA}/unknown_train_key.toml --out ${CMAKE_CURRENT_BINARY_DIR}/never_made)
dener_cli_test(train.unknown_key 2
  "dener: error: config: --set train\\.batch_sise=64: unknown key 'train\\.batch_sise' \\(did you mean 'train\\.batch_size'\\?\\)"
  train --set train.batch_sise=64 --out ${CMAKE_CURRENT_BINARY_DIR}/never_made)
dener_cli_test(train.moved_key 2 "unknown key 'train\\.eval_episodes' \\(did you mean 'eval\\.episodes'\\?\\)"
  train --set train.eval_episodes=5 --out ${CMAKE_CURRENT_BINARY_DIR}/never_made)
dener_cli_test(train.wrong_type 2 "key 'train\\.share_pursuers' must be true or false, not a string"
  train ${DENER_CLI_DATA}/train_wrong_type.toml --out ${CMAKE_CURRENT_BINARY_DIR}/never_made)
dener_cli_test(train.bad_enum 2 "key 'train\\.critic_input' = \"global\" is not one of \"state\", \"obs\""
  train --set train.critic_input=global --out ${CMAKE_CURRENT_BINARY_DIR}/never_made)
dener_cli_test(train.invalid_value 2 "invalid value of key 'train\\.batch_size': batch_size = 0"
  train --set train.batch_size=0 --out ${CMAKE_CURRENT_BINARY_DIR}/never_made)
dener_cli_test(train.invalid_episodes 2 "invalid value of key 'train\\.episodes'"
  train --set train.episodes=0 --out ${CMAKE_CURRENT_BINARY_DIR}/never_made)
dener_cli_test(train.invalid_eval 2 "invalid value of key 'eval\\.episodes'"
  train --set eval.episodes=-1 --out ${CMAKE_CURRENT_BINARY_DIR}/never_made)
dener_cli_test(train.invalid_world 2 "invalid value of key 'world\\.n_pursuers'"
  train --set world.n_pursuers=0 --out ${CMAKE_CURRENT_BINARY_DIR}/never_made)
dener_cli_test(train.resume_needs_out 2 "--resume needs --out DIR" train --resume)
dener_cli_test(train.resume_nothing 2 "--resume: .*checkpoint\\.safetensors does not exist"
  train --resume --out ${CMAKE_CURRENT_BINARY_DIR}/no_such_run)
dener_cli_test(eval.needs_policy 2 "dener: error: .*policy.*required" eval)
dener_cli_test(eval.missing 1 "dener: error: cannot load the policy '.*no_such\\.safetensors'"
  eval ${CMAKE_CURRENT_BINARY_DIR}/no_such.safetensors)
dener_cli_test(eval.bad_seed 2 "dener: error: --seed: '-3'" eval ${CMAKE_CURRENT_BINARY_DIR}/no_such.safetensors --seed -3)

# A failure at run time exits 1.
dener_cli_test(json_unwritable 1 "dener: error: cannot open '.*no_such_dir/out\\.json'"
  sim --episodes 1 --json ${CMAKE_CURRENT_BINARY_DIR}/no_such_dir/out.json)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.sim_json
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/sim_json.py $<TARGET_FILE:dener_cli>
            ${DENER_CONFIGS}/paper_2m_knn.toml ${CMAKE_CURRENT_BINARY_DIR}/sim_json)
  add_test(NAME cli.chase_beats_random
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/chase_vs_random.py $<TARGET_FILE:dener_cli>
            ${DENER_CONFIGS}/paper_2m_none.toml ${CMAKE_CURRENT_BINARY_DIR}/chase_vs_random)
  list(APPEND dener_cli_tests cli.sim_json cli.chase_beats_random)
  add_test(NAME cli.report_files
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/report_files_cli.py $<TARGET_FILE:dener_cli>
            ${DENER_TEST_DATA_DIR}/compat/v0.1.0/policy.safetensors ${CMAKE_CURRENT_BINARY_DIR}/report_files)
  list(APPEND dener_cli_tests cli.report_files)
  # dener train / eval on tiny runs of quick_knn.toml. run -> resume -> eval share one run
  # directory (fixtures order them); the others have their own.
  set(train_work ${CMAKE_CURRENT_BINARY_DIR}/train_cli)
  # learns trains 2,000 episodes (a few seconds in Release): it checks learning, not memory
  # safety, and takes minutes under the sanitizers, so those builds leave it out.
  set(train_phases run resume eval corrupt signal eval_signal tty long_stop restart second_signal)
  if(NOT DENER_SANITIZE)
    list(APPEND train_phases learns)
  endif()
  foreach(phase IN LISTS train_phases)
    add_test(NAME cli.train.${phase}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/train_cli.py $<TARGET_FILE:dener_cli>
              ${DENER_CONFIGS}/quick_knn.toml ${train_work} ${phase})
    list(APPEND dener_cli_tests cli.train.${phase})
  endforeach()
  # SIGKILL at every step of the checkpoint protocol and at random moments, 20+ times: every
  # resume finishes bit-identical (a minute or two: its own, longer timeout below).
  add_test(NAME cli.checkpoint_kill
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_kill.py $<TARGET_FILE:dener_cli>
            ${DENER_CONFIGS}/quick_knn.toml ${CMAKE_CURRENT_BINARY_DIR}/checkpoint_kill)
  list(APPEND dener_cli_tests cli.checkpoint_kill)
  # dener render and the run folder's pictures, decoded and checked pixel by pixel.
  add_test(NAME cli.render
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/render_cli.py $<TARGET_FILE:dener_cli>
            ${DENER_CONFIGS}/quick_knn.toml ${CMAKE_CURRENT_BINARY_DIR}/render_cli)
  list(APPEND dener_cli_tests cli.render)
  # dener sweep with the local executor: specs, a grid, a retry, SIGINT and resume.
  foreach(phase spec run retry interrupt)
    add_test(NAME cli.sweep.${phase}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli.py $<TARGET_FILE:dener_cli>
              ${DENER_CONFIGS}/quick_knn.toml ${CMAKE_CURRENT_BINARY_DIR}/sweep_cli ${phase})
    list(APPEND dener_cli_tests cli.sweep.${phase})
  endforeach()
  # dener keystore, its files checked with the openssl command line.
  add_test(NAME cli.keystore
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/keystore_cli.py $<TARGET_FILE:dener_cli>
            ${CMAKE_CURRENT_BINARY_DIR}/keystore_cli)
  list(APPEND dener_cli_tests cli.keystore)
  # ... and as a Slurm job array, on a real Slurm ($SLURM_CONF's, or one it starts with
  # scripts/slurm-local.sh): label slurm; skipped (77) only where slurm-wlm is not installed.
  add_test(NAME cli.sweep.slurm
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/sweep_slurm.py $<TARGET_FILE:dener_cli>
            ${DENER_CONFIGS}/quick_knn.toml ${PROJECT_SOURCE_DIR}/scripts/slurm-local.sh
            ${CMAKE_CURRENT_BINARY_DIR}/sweep_slurm)
  set_tests_properties(cli.sweep.slurm PROPERTIES LABELS "cli;slurm" TIMEOUT 1200 SKIP_RETURN_CODE 77)
  set_tests_properties(cli.train.run PROPERTIES FIXTURES_SETUP dener_cli_run)
  set_tests_properties(cli.train.resume PROPERTIES FIXTURES_REQUIRED dener_cli_run FIXTURES_SETUP dener_cli_resumed)
  set_tests_properties(cli.train.eval PROPERTIES FIXTURES_REQUIRED "dener_cli_run;dener_cli_resumed")
else()
  message(WARNING "python3 not found: the JSON tests of the dener program (cli.sim_json, cli.chase_beats_random, cli.train.*) are skipped")
endif()

# examples/plots/plot_runs.py needs Debian's matplotlib, which /usr/bin/python3 has (the first
# python3 on PATH may be another interpreter).
execute_process(COMMAND /usr/bin/python3 -c "import matplotlib" RESULT_VARIABLE dener_no_matplotlib
                OUTPUT_QUIET ERROR_QUIET)
if(dener_no_matplotlib EQUAL 0)
  add_test(NAME cli.plot_runs
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_runs_cli.py /usr/bin/python3 $<TARGET_FILE:dener_cli>
            ${DENER_CONFIGS}/quick_knn.toml ${PROJECT_SOURCE_DIR}/examples/plots/plot_runs.py
            ${CMAKE_CURRENT_BINARY_DIR}/plot_runs_cli)
  list(APPEND dener_cli_tests cli.plot_runs)
else()
  message(WARNING "/usr/bin/python3 has no matplotlib (Debian: python3-matplotlib): cli.plot_runs is skipped")
endif()

# The CLI's TOML guard on its own (GoogleTest): byte-level cases a config file test cannot name.
find_package(GTest REQUIRED)
add_executable(dener_toml_guard_tests test_toml_guard.cpp ${PROJECT_SOURCE_DIR}/frontends/cli/toml_guard.cpp)
target_include_directories(dener_toml_guard_tests PRIVATE ${PROJECT_SOURCE_DIR}/frontends/cli)
target_link_libraries(dener_toml_guard_tests PRIVATE GTest::gtest_main)
dener_warnings(dener_toml_guard_tests)
gtest_discover_tests(dener_toml_guard_tests TEST_PREFIX cli. DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)

set_tests_properties(${dener_cli_tests} PROPERTIES LABELS cli TIMEOUT 120)
if(TEST cli.checkpoint_kill)
  set_tests_properties(cli.checkpoint_kill PROPERTIES TIMEOUT 600)
  set_tests_properties(cli.sweep.interrupt cli.sweep.run PROPERTIES TIMEOUT 600)
endif()
