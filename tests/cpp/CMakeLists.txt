# Tests of the C++ wrappers dener.hpp and render.hpp. They link only dener::cpp (which brings
# libdener) and dener::render, never dener_core, so they see exactly what a user of the
# installed library sees. temp_dir.hpp (tests/unit) is a test helper, not library code.
file(GLOB DENER_CPP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(REMOVE_ITEM DENER_CPP_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_render_hpp.cpp)
add_executable(dener_cpp_tests ${DENER_CPP_TEST_SOURCES})
target_link_libraries(dener_cpp_tests PRIVATE dener::cpp GTest::gtest_main)
target_include_directories(dener_cpp_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
dener_warnings(dener_cpp_tests)
# The header must stay clean under the stricter warnings a user may enable.
target_compile_options(dener_cpp_tests PRIVATE -Wsign-conversion -Wold-style-cast -Wnon-virtual-dtor)
gtest_discover_tests(dener_cpp_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cpp)

# render.hpp needs libdener_render too; a separate program keeps dener_cpp_tests free of it.
add_executable(dener_cpp_render_tests test_render_hpp.cpp)
target_link_libraries(dener_cpp_render_tests PRIVATE dener::cpp dener::render GTest::gtest_main)
target_include_directories(dener_cpp_render_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
dener_warnings(dener_cpp_render_tests)
target_compile_options(dener_cpp_render_tests PRIVATE -Wsign-conversion -Wold-style-cast -Wnon-virtual-dtor)
gtest_discover_tests(dener_cpp_render_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "cpp;render" ENVIRONMENT_MODIFICATION "DISPLAY=unset:")
