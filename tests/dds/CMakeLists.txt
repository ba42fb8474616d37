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

# libdener_dds exports dener_dds_* symbols only (plus the version node DENER_DDS_1), and every
# function dds.h declares.
add_test(NAME dds_exported_symbols
  COMMAND ${CMAKE_COMMAND}
    -DLIBRARY=$<TARGET_FILE:dener_dds>
    -DNM=${CMAKE_NM}
    -DHEADER=${PROJECT_SOURCE_DIR}/frontends/dds/include/dener/dds.h
    -DMIN_SYMBOLS=15
    -DPREFIX=dener_dds_
    -DVERSION_NODE=DENER_DDS_1
    -DAPI_MACRO=DENER_DDS_API
    -P ${PROJECT_SOURCE_DIR}/tests/capi/check_exports.cmake)
set_tests_properties(dds_exported_symbols PROPERTIES LABELS dds)

# dener deploy + dener simproxy as two processes on loopback (deploy_loop.py): a policy trained
# once by the fixture, then the chase, the faults (stale pose, NaN pose, emergency stop) and the
# ros2 wire, each with signal exits. About 15 s each, in real time.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(dds_loop_work ${CMAKE_CURRENT_BINARY_DIR}/deploy_loop)
  foreach(phase train chase faults ros2)
    add_test(NAME dds.loop.${phase}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/deploy_loop.py $<TARGET_FILE:dener_cli>
              ${PROJECT_SOURCE_DIR}/examples/configs/quick_knn.toml ${DENER_DDS_LOOPBACK_XML} ${dds_loop_work} ${phase})
    set_tests_properties(dds.loop.${phase} PROPERTIES LABELS dds TIMEOUT 300)
    if(phase STREQUAL "train")
      set_tests_properties(dds.loop.${phase} PROPERTIES FIXTURES_SETUP dds_policy)
    else()
      set_tests_properties(dds.loop.${phase} PROPERTIES FIXTURES_REQUIRED dds_policy)
    endif()
  endforeach()
else()
  message(WARNING "python3 not found: the deploy + simproxy loop tests (dds.loop.*) are skipped")
endif()
