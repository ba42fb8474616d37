# libdener_dds (ctest -L dds): dds.h's entry points, the bytes on the wire against the CDR
# layout, the exported symbols, and the `dener deploy` + `dener simproxy` loop as two
# processes. Everything runs on the loopback interface only (frontends/dds/config/loopback.xml)
# in a DDS domain derived from the test process's PID, so concurrent runs do not meet.
find_package(CycloneDDS REQUIRED)
set(DENER_DDS_LOOPBACK_XML ${PROJECT_SOURCE_DIR}/frontends/dds/config/loopback.xml)

add_executable(dener_dds_tests test_dds_node.cpp test_dds_wire.cpp)
# The wire test reads with a plain Cyclone reader, so it needs the generated type descriptors
# (compiled again into the test; libdener_dds keeps its own copy hidden) and libddsc.
target_link_libraries(dener_dds_tests PRIVATE dener_dds dener dener_dds_idl CycloneDDS::ddsc GTest::gtest_main)
target_compile_definitions(dener_dds_tests PRIVATE DENER_DDS_LOOPBACK_XML="${DENER_DDS_LOOPBACK_XML}")
dener_warnings(dener_dds_tests)
get_target_property(_dener_dds_idl_sources dener_dds_idl INTERFACE_SOURCES)
set_source_files_properties(${_dener_dds_idl_sources} PROPERTIES COMPILE_OPTIONS "-w")
gtest_discover_tests(dener_dds_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds TIMEOUT 60)

# dds.h from plain C99 (-pedantic, no extensions), linking the two shared libraries only.
add_executable(dener_dds_c99_test test_dds_c99.c)
target_link_libraries(dener_dds_c99_test PRIVATE dener_dds dener)
target_compile_definitions(dener_dds_c99_test PRIVATE DENER_DDS_LOOPBACK_XML="${DENER_DDS_LOOPBACK_XML}")
set_target_properties(dener_dds_c99_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(dener_dds_c99_test PRIVATE -std=c99 -Wall -Wextra -pedantic -Werror)
add_test(NAME dds_c99 COMMAND dener_dds_c99_test)
set_tests_properties(dds_c99 PROPERTIES LABELS dds TIMEOUT 60)

# A hostile participant for the secured loop (secure_loop.py), written against dds.h alone.
add_executable(dener_dds_rogue dds_rogue.c)
target_link_libraries(dener_dds_rogue PRIVATE dener_dds dener)
set_target_properties(dener_dds_rogue PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(dener_dds_rogue PRIVATE -std=c99 -Wall -Wextra -pedantic -Werror)
target_link_libraries(dener_dds_rogue PRIVATE m)

# libdener_dds exports dener_dds_* symbols only (plus the version node DENER_DDS_2), and every
# function dds.h declares.
add_test(NAME dds_exported_symbols
  COMMAND ${CMAKE_COMMAND}
    -DLIBRARY=$<TARGET_FILE:dener_dds>
    -DNM=${CMAKE_NM}
    -DHEADER=${PROJECT_SOURCE_DIR}/frontends/dds/include/dener/dds.h
    -DMIN_SYMBOLS=15
    -DPREFIX=dener_dds_
    -DVERSION_NODE=DENER_DDS_2
    -DAPI_MACRO=DENER_DDS_API
    -P ${PROJECT_SOURCE_DIR}/tests/capi/check_exports.cmake)
set_tests_properties(dds_exported_symbols PROPERTIES LABELS dds)

# dener deploy + dener simproxy as two processes on loopback (deploy_loop.py): a policy trained
# once by the fixture, then the chase, the faults (stale pose, NaN pose, emergency stop), the
# ros2 wire, mocap poses (one NamedPoseArray, with a body deploy does not know), simulated
# time (/clock, paused for a second) and Crazyswarm2's services (takeoff, the landing, the
# emergency stop), each with signal exits. About 15 s each, in real time (the training: 5 s of CPU).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(dds_loop_work ${CMAKE_CURRENT_BINARY_DIR}/deploy_loop)
  # Under the sanitizers the training would take minutes: a barely trained policy, and the
  # checks that need a learnt chase are left out (deploy_loop.py --sanitizers).
  set(dds_loop_flags)
  if(DENER_SANITIZE)
    set(dds_loop_flags --sanitizers)
  endif()
  foreach(phase train chase faults rearm ros2 mocap clock services services_estop services_fallback services_refused
          evader_policy)
    add_test(NAME dds.loop.${phase}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/deploy_loop.py $<TARGET_FILE:dener_cli>
              ${PROJECT_SOURCE_DIR}/examples/configs/quick_knn.toml ${DENER_DDS_LOOPBACK_XML} ${dds_loop_work} ${phase} ${dds_loop_flags})
    set_tests_properties(dds.loop.${phase} PROPERTIES LABELS dds TIMEOUT 300)
    if(phase STREQUAL "train")
      set_tests_properties(dds.loop.${phase} PROPERTIES FIXTURES_SETUP dds_policy)
    else()
      set_tests_properties(dds.loop.${phase} PROPERTIES FIXTURES_REQUIRED dds_policy)
    endif()
  endforeach()
  # DDS Security (secure_loop.py): a keystore from dener keystore, secured deploy + simproxy
  # chasing while rogues without a valid identity, with a foreign CA's, with a valid identity
  # but no grant, and with forged permissions spoof setpoints, poses and the emergency stop;
  # then, unsecured, a 50 Hz flood of bad and future-stamped poses that must not stop the chase.
  foreach(phase secure flood)
    add_test(NAME dds.secure.${phase}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/secure_loop.py $<TARGET_FILE:dener_cli>
              $<TARGET_FILE:dener_dds_rogue> ${DENER_DDS_LOOPBACK_XML} ${dds_loop_work} ${phase} ${dds_loop_flags})
    set_tests_properties(dds.secure.${phase} PROPERTIES LABELS dds TIMEOUT 300 FIXTURES_REQUIRED dds_policy)
  endforeach()
else()
  message(WARNING "python3 not found: the deploy + simproxy loop tests (dds.loop.*) are skipped")
endif()

# Usage errors of deploy and simproxy: exit 2 and a message naming the problem (run_cli.cmake of
# the CLI tests). Those that need a policy use the fixture's; every run stays on loopback.
set(dds_policy ${dds_loop_work}/policy/policy.safetensors)
set(dds_cli_tests)
function(dds_cli_test name rc regex)
  add_test(NAME dds.cli.${name}
    COMMAND ${CMAKE_COMMAND} -DEXPECT_RC=${rc} "-DEXPECT_REGEX=${regex}" -P ${PROJECT_SOURCE_DIR}/tests/cli/run_cli.cmake
            -- $<TARGET_FILE:dener_cli> ${ARGN})
  set(dds_cli_tests ${dds_cli_tests} dds.cli.${name} PARENT_SCOPE)
endfunction()
dds_cli_test(deploy_help 0 "--policy FILE.*--pursuers.*--evader.*--fence.*--mode.*--dds-config.*--poses.*--clock.*--setpoint.*--use-services"
  deploy --help)
dds_cli_test(simproxy_help 0 "--drones.*--evader-policy.*--stale-drone.*--nan-drone.*--clock-freeze-after.*--estop-after"
  simproxy --help)
dds_cli_test(deploy_needs_policy 2 "--policy is required" deploy --pursuers cf1 --evader cf2)
dds_cli_test(deploy_bad_mode 2 "--mode: .*dds" deploy --policy x --pursuers cf1 --evader cf2 --mode dds)
dds_cli_test(deploy_fence_count 2 "--fence" deploy --policy x --pursuers cf1 --evader cf2 --fence 1,2,3)
dds_cli_test(deploy_no_such_policy 1 "cannot load the policy '.*no_such\\.safetensors'"
  deploy --policy ${CMAKE_CURRENT_BINARY_DIR}/no_such.safetensors --pursuers cf1 --evader cf2)
dds_cli_test(deploy_count 2 "--pursuers names 2 drones; the policy flies 5 pursuers"
  deploy --policy ${dds_policy} --pursuers cf1,cf2 --evader cf6)
dds_cli_test(deploy_twice 2 "drone 'cf1' is named twice"
  deploy --policy ${dds_policy} --pursuers cf1,cf2,cf3,cf4,cf1 --evader cf6)
dds_cli_test(deploy_bad_name 2 "drone names: .*drone_names\\[4\\] = \"cf-5\" may hold only letters, digits and '_'"
  deploy --policy ${dds_policy} --pursuers cf1,cf2,cf3,cf4,cf-5 --evader cf6 --dds-config ${DENER_DDS_LOOPBACK_XML})
dds_cli_test(deploy_bad_fence 2 "the controller rejects the options: .*fence"
  deploy --policy ${dds_policy} --pursuers cf1,cf2,cf3,cf4,cf5 --evader cf6 --fence 1,-1,0,-1,1,1.5)
# A policy whose world has obstacles (0.1.0's compat policy: 2) needs --obstacles (issue 15).
dds_cli_test(deploy_needs_obstacles 2 "the policy's world has 2 obstacles: give their positions with --obstacles"
  deploy --policy ${PROJECT_SOURCE_DIR}/tests/data/compat/v0.1.0/policy.safetensors --pursuers cf1,cf2,cf3 --evader cf4)
dds_cli_test(deploy_no_config 2 "--dds-config: '.*no_such\\.xml' is not a file"
  deploy --policy ${dds_policy} --pursuers cf1,cf2,cf3,cf4,cf5 --evader cf6 --dds-config ${CMAKE_CURRENT_BINARY_DIR}/no_such.xml)
# --poses: per-drone or mocap[:TOPIC], mocap in ros2 mode only; checked before the policy loads.
dds_cli_test(deploy_poses_bogus 2 "--poses: 'bogus' is not per-drone or mocap\\[:TOPIC\\]"
  deploy --policy x --pursuers cf1 --evader cf2 --mode ros2 --poses bogus)
dds_cli_test(deploy_poses_empty_topic 2 "--poses mocap: the topic after ':' is empty"
  deploy --policy x --pursuers cf1 --evader cf2 --mode ros2 --poses mocap:)
dds_cli_test(deploy_poses_native 2 "--poses mocap needs --mode ros2 .*--mode is native"
  deploy --policy x --pursuers cf1 --evader cf2 --poses mocap)
dds_cli_test(deploy_poses_bad_topic 2 "--poses: mocap_topic = \"/lab//poses\" has an empty token"
  deploy --policy ${dds_policy} --pursuers cf1,cf2,cf3,cf4,cf5 --evader cf6 --mode ros2 --poses mocap:/lab//poses
  --dds-config ${DENER_DDS_LOOPBACK_XML})
dds_cli_test(simproxy_poses_native 2 "--poses mocap:/lab/poses needs --mode ros2"
  simproxy --drones cf1,cf2 --evader cf2 --poses mocap:/lab/poses)
dds_cli_test(simproxy_poses_bogus 2 "--poses: 'per_drone' is not per-drone or mocap"
  simproxy --drones cf1,cf2 --evader cf2 --poses per_drone)
# --clock: system or ros, ros in ros2 mode only; simproxy's pause fault needs --clock ros.
dds_cli_test(deploy_clock_bogus 2 "--clock: .*sim" deploy --policy x --pursuers cf1 --evader cf2 --mode ros2 --clock sim)
dds_cli_test(deploy_clock_native 2 "--clock ros needs --mode ros2 .*--mode is native"
  deploy --policy x --pursuers cf1 --evader cf2 --clock ros)
dds_cli_test(simproxy_clock_native 2 "--clock ros needs --mode ros2" simproxy --drones cf1,cf2 --evader cf2 --clock ros)
dds_cli_test(simproxy_freeze_needs_ros 2 "--clock-freeze-after needs --clock ros"
  simproxy --drones cf1,cf2 --evader cf2 --mode ros2 --clock-freeze-after 1)
dds_cli_test(simproxy_freeze_for_alone 2 "--clock-freeze-for needs --clock-freeze-after"
  simproxy --drones cf1,cf2 --evader cf2 --mode ros2 --clock ros --clock-freeze-for 1)
# --ros-node: ros2 mode only (native has no ROS 2 graph); the name's syntax is the library's.
dds_cli_test(deploy_ros_node_native 2 "--ros-node dener_deploy needs --mode ros2 .*--mode is native"
  deploy --policy x --pursuers cf1 --evader cf2 --ros-node dener_deploy)
dds_cli_test(simproxy_ros_node_bad 2 "--ros-node: ros_node_name = \"dener-sim\" may hold only letters, digits and '_'"
  simproxy --drones cf1,cf2 --evader cf2 --mode ros2 --ros-node dener-sim --dds-config ${DENER_DDS_LOOPBACK_XML})
# --use-services: Crazyswarm2's services are ROS 2 services, so ros2 mode only (checked before
# the policy loads or DDS starts).
dds_cli_test(deploy_services_native 2 "--use-services needs --mode ros2 .*--mode is native"
  deploy --policy x --pursuers cf1 --evader cf2 --use-services)
dds_cli_test(simproxy_services_native 2 "--use-services needs --mode ros2 .*--mode is native"
  simproxy --drones cf1,cf2 --evader cf2 --use-services)
dds_cli_test(simproxy_silent_needs_services 2 "--services-silent-after needs --use-services"
  simproxy --drones cf1,cf2 --evader cf2 --mode ros2 --services-silent-after 1)
dds_cli_test(simproxy_unknown_evader 2 "--evader 'cf3' is not one of --drones" simproxy --drones cf1,cf2 --evader cf3)
dds_cli_test(simproxy_fault_pair 2 "--stale-drone and --stale-after go together"
  simproxy --drones cf1,cf2 --evader cf2 --stale-drone cf1)
dds_cli_test(simproxy_start_count 2 "--start gives 3 numbers; 2 drones need 4" simproxy --drones cf1,cf2 --evader cf2 --start=1,2,3)
dds_cli_test(simproxy_policy_count 2 "--evader-policy: the policy's world has 5 pursuers and 1 evader"
  simproxy --drones cf1,cf2 --evader cf2 --evader-policy ${dds_policy})
set_tests_properties(${dds_cli_tests} PROPERTIES LABELS dds TIMEOUT 60
  ENVIRONMENT "CYCLONEDDS_URI=file://${DENER_DDS_LOOPBACK_XML}")
set_tests_properties(dds.cli.deploy_count dds.cli.deploy_twice dds.cli.deploy_bad_name dds.cli.deploy_bad_fence
  dds.cli.deploy_no_config dds.cli.simproxy_policy_count dds.cli.deploy_poses_bad_topic
  PROPERTIES FIXTURES_REQUIRED dds_policy)
