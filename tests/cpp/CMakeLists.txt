# Tests of the C++ wrapper dener.hpp. They link only dener::cpp (which brings libdener), never
# dener_core, so they see exactly what a user of the installed library sees.
file(GLOB DENER_CPP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(dener_cpp_tests ${DENER_CPP_TEST_SOURCES})
target_link_libraries(dener_cpp_tests PRIVATE dener::cpp GTest::gtest_main)
dener_warnings(dener_cpp_tests)
# The header must stay clean under the stricter warnings a user may enable.
target_compile_options(dener_cpp_tests PRIVATE -Wsign-conversion -Wold-style-cast -Wnon-virtual-dtor)
gtest_discover_tests(dener_cpp_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cpp)
