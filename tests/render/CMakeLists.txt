# libdener_render through render.h: pixel-level checks of snapshots, trajectories and videos,
# determinism and error paths (GoogleTest, label render), run with DISPLAY unset so that
# anything needing a display fails. The tests link the two shared libraries only (never
# dener_core); OpenCV is used in the test solely to read the written PNG and video files back.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs videoio)

add_executable(dener_render_tests test_render.cpp)
target_link_libraries(dener_render_tests PRIVATE dener_render dener GTest::gtest_main
  opencv_core opencv_imgcodecs opencv_videoio)
dener_warnings(dener_render_tests)
gtest_discover_tests(dener_render_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS render ENVIRONMENT_MODIFICATION "DISPLAY=unset:")

# render.h from plain C99 (-pedantic, no extensions), linking the two shared libraries only.
add_executable(dener_render_c99_test test_render_c99.c)
target_link_libraries(dener_render_c99_test PRIVATE dener_render dener)
set_target_properties(dener_render_c99_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(dener_render_c99_test PRIVATE -std=c99 -Wall -Wextra -pedantic -Werror)
add_test(NAME render_c99 COMMAND dener_render_c99_test)
set_tests_properties(render_c99 PROPERTIES LABELS render ENVIRONMENT_MODIFICATION "DISPLAY=unset:")

# The video tests again with OpenCV's FFmpeg backend switched off: the MJPG AVI fallback must
# carry the .mp4 request, and AVI must still work.
add_test(NAME render_video_without_ffmpeg
  COMMAND dener_render_tests --gtest_filter=RenderVideo.*:RenderEnvironment.*)
set_tests_properties(render_video_without_ffmpeg PROPERTIES
  LABELS render
  ENVIRONMENT "OPENCV_VIDEOIO_PRIORITY_FFMPEG=0"
  ENVIRONMENT_MODIFICATION "DISPLAY=unset:")

# libdener_render exports dener_render_* symbols only (plus the version node DENER_RENDER_2),
# and every function render.h declares.
add_test(NAME render_exported_symbols
  COMMAND ${CMAKE_COMMAND}
    -DLIBRARY=$<TARGET_FILE:dener_render>
    -DNM=${CMAKE_NM}
    -DHEADER=${PROJECT_SOURCE_DIR}/frontends/render/include/dener/render.h
    -DMIN_SYMBOLS=15
    -DPREFIX=dener_render_
    -DVERSION_NODE=DENER_RENDER_2
    -DAPI_MACRO=DENER_RENDER_API
    -P ${PROJECT_SOURCE_DIR}/tests/capi/check_exports.cmake)
set_tests_properties(render_exported_symbols PROPERTIES LABELS render)
