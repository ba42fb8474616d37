# Unit tests of core (GoogleTest). Every test_*.cpp here joins one binary.
find_package(nlohmann_json 3 REQUIRED)
file(GLOB DENER_UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(dener_unit_tests ${DENER_UNIT_SOURCES})
target_link_libraries(dener_unit_tests PRIVATE dener_core GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(dener_unit_tests PRIVATE DENER_TEST_DATA_DIR="${DENER_TEST_DATA_DIR}")
dener_warnings(dener_unit_tests)
gtest_discover_tests(dener_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
