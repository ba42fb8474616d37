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

# The README's C and C++ examples ("## Using it from C", "## Using it from C++"), extracted at
# build time exactly as they are written there, compiled with warnings as errors and run in a
# scratch directory (they write policy.safetensors and snapshot.png).
set(_dener_readme ${PROJECT_SOURCE_DIR}/README.md)
set(_dener_extract ${CMAKE_CURRENT_SOURCE_DIR}/extract_readme_snippet.cmake)
foreach(_lang c cpp)
  if(_lang STREQUAL "c")
    set(_section "Using it from C")
  else()
    set(_section "Using it from C++")
  endif()
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/readme_snippet.${_lang})
  add_custom_command(OUTPUT ${_out}
    COMMAND ${CMAKE_COMMAND} -DREADME=${_dener_readme} "-DSECTION=${_section}" -DLANG=${_lang} -DOUT=${_out}
      -P ${_dener_extract}
    DEPENDS ${_dener_readme} ${_dener_extract}
    COMMENT "README.md: the ${_lang} block of \"${_section}\""
    VERBATIM)
  add_executable(dener_readme_${_lang} ${_out})
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/readme_${_lang})
  add_test(NAME readme_${_lang} COMMAND dener_readme_${_lang}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/readme_${_lang})
  set_tests_properties(readme_${_lang} PROPERTIES LABELS docs ENVIRONMENT_MODIFICATION "DISPLAY=unset:")
endforeach()
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/readme_snippet.c PROPERTIES LANGUAGE C)
set_target_properties(dener_readme_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(dener_readme_c PRIVATE dener)
target_compile_options(dener_readme_c PRIVATE -std=c99 -Wall -Wextra -pedantic -Werror)
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/readme_snippet.cpp PROPERTIES LANGUAGE CXX)
target_link_libraries(dener_readme_cpp PRIVATE dener::cpp dener::render)
dener_warnings(dener_readme_cpp)
target_compile_options(dener_readme_cpp PRIVATE -Werror)
