# Unit tests of core (GoogleTest). Every test_*.cpp here joins one binary.
find_package(nlohmann_json 3 REQUIRED)
file(GLOB DENER_UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# alloc_counter.cpp defines malloc for the whole binary (the allocation tests; see there).
list(APPEND DENER_UNIT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter.cpp)
add_executable(dener_unit_tests ${DENER_UNIT_SOURCES})
target_link_libraries(dener_unit_tests PRIVATE dener_core GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(dener_unit_tests PRIVATE DENER_TEST_DATA_DIR="${DENER_TEST_DATA_DIR}")
dener_warnings(dener_unit_tests)
gtest_discover_tests(dener_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
# The FIFO test hangs if the open-before-stat bug comes back: run it once more under a timeout.
add_test(NAME unit.non_regular_files
  COMMAND dener_unit_tests --gtest_filter=SafetensorsReject.NonRegularFilesAreRefusedBeforeOpening:RunDirectory.AFifoInPlaceOfRunJsonOrMetricsCsvIsRefusedNotOpened)
set_tests_properties(unit.non_regular_files PROPERTIES LABELS unit TIMEOUT 60)

# NumPy interop of safetensors files (python3-numpy; the pyenv python3 may lack it).
find_package(Python3 COMPONENTS Interpreter)
set(DENER_NUMPY_PYTHON "" CACHE FILEPATH "python3 with NumPy for unit.safetensors_numpy (empty: probe)")
if(NOT DENER_NUMPY_PYTHON)
  foreach(_py IN ITEMS "${Python3_EXECUTABLE}" /usr/bin/python3)
    if(_py AND NOT DENER_NUMPY_PYTHON)
      execute_process(COMMAND "${_py}" -c "import numpy" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
      if(_rc EQUAL 0)
        set(DENER_NUMPY_PYTHON "${_py}")
      endif()
    endif()
  endforeach()
endif()
if(DENER_NUMPY_PYTHON)
  add_test(NAME unit.safetensors_numpy
    COMMAND ${DENER_NUMPY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/safetensors_numpy_check.py
            $<TARGET_FILE:dener_unit_tests> ${CMAKE_CURRENT_BINARY_DIR}/safetensors_numpy)
  set_tests_properties(unit.safetensors_numpy PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)
else()
  message(WARNING "no python3 with numpy: the safetensors interop test (unit.safetensors_numpy) is skipped")
endif()
