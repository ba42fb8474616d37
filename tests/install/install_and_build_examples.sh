#!/bin/sh
# Install dener into a fresh prefix and build examples/c and examples/cpp against the installed
# copy, each with CMake (find_package(dener): dener::dener, dener::cpp, dener::render) and with
# pkg-config; run all four programs and check what they produce: the evaluation distances are
# finite and ordered, and snapshot.png is a valid PNG of the size the examples ask for that
# shows pursuers, the evader and obstacles; with libdener_dds (DDS_ABI set), build
# tests/install/dds_pkgconfig.c with pkg-config's dener-dds flags and run it on the installed
# loopback configuration. Called by ctest (tests/install/CMakeLists.txt),
# which passes everything through the environment:
#   CMAKE GENERATOR MAKE_PROGRAM BUILD_DIR CONFIG WORK_DIR SOURCE_DIR CC CXX PKG_CONFIG PYTHON
#   LIBDIR INCLUDEDIR PKGCONFIGDIR CMAKEDIR VERSION ABI RENDER_ABI DDS_ABI EXTRA_FLAGS
# Exit status: 0 pass, anything else fail.
set -eu

step() { printf '\n== %s\n' "$*"; }
fail() { printf 'FAIL: %s\n' "$*" >&2; exit 1; }

PREFIX="$WORK_DIR/prefix"
case "$LIBDIR" in /*) LIB="$LIBDIR" ;; *) LIB="$PREFIX/$LIBDIR" ;; esac
case "$PKGCONFIGDIR" in /*) PCDIR="$PKGCONFIGDIR" ;; *) PCDIR="$PREFIX/$PKGCONFIGDIR" ;; esac
case "$CMAKEDIR" in /*) CMDIR="$CMAKEDIR" ;; *) CMDIR="$PREFIX/$CMAKEDIR" ;; esac
case "$INCLUDEDIR" in /*) INCDIR="$INCLUDEDIR" ;; *) INCDIR="$PREFIX/$INCLUDEDIR" ;; esac
CHECK_PNG="$SOURCE_DIR/tests/install/check_png.py"

# What the examples draw (render.h defaults: body interiors are exactly these colours).
PURSUER_RGB=214,39,40
EVADER_RGB=44,160,44
OBSTACLE_RGB=128,128,128
IMAGE_W=480
IMAGE_H=360

# check_run NAME OUT_DIR LOG: the program's output and files are what the example promises.
check_run() {
  name=$1 out=$2 log=$3
  line=$(grep 'distance to the evader' "$log") || fail "$name printed no evaluation line"
  min=$(printf '%s\n' "$line" | sed -n 's/.*min=\([^ ]*\).*/\1/p')
  avg=$(printf '%s\n' "$line" | sed -n 's/.*avg=\([^ ]*\).*/\1/p')
  max=$(printf '%s\n' "$line" | sed -n 's/.*max=\([^ ]*\).*/\1/p')
  # Finite: plain decimals only (printf writes nan, -nan, inf for the others).
  for v in "$min" "$avg" "$max"; do
    printf '%s\n' "$v" | grep -Eq '^[0-9]+\.[0-9]+$' || fail "$name: distance '$v' is not a finite number: $line"
  done
  awk -v a="$min" -v b="$avg" -v c="$max" 'BEGIN { exit !(a > 0 && a <= b && b <= c) }' ||
    fail "$name: distances are not 0 < min <= avg <= max: $line"
  echo "ok  $name: min $min <= avg $avg <= max $max"
  [ -s "$out/policy.safetensors" ] || fail "$name wrote no $out/policy.safetensors"
  "$PYTHON" "$CHECK_PNG" "$out/snapshot.png" "$IMAGE_W" "$IMAGE_H" "$PURSUER_RGB" "$EVADER_RGB" "$OBSTACLE_RGB" ||
    fail "$name: bad snapshot"
}

# run NAME EXE [LIBPATH]: run an example in a fresh output directory, then check it. CMake
# builds find the installed libraries through their RPATH; plain compiler builds are given
# LIBPATH in LD_LIBRARY_PATH.
run() {
  name=$1 exe=$2 libpath=${3:-}
  out="$WORK_DIR/out-$name"
  mkdir -p "$out"
  LD_LIBRARY_PATH="$libpath${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$exe" "$out" > "$out/log.txt" 2>&1 || {
    status=$?
    cat "$out/log.txt"
    fail "$name exited with $status"
  }
  cat "$out/log.txt"
  check_run "$name" "$out" "$out/log.txt"
}

step "fresh work dir $WORK_DIR"
rm -rf "$WORK_DIR"
mkdir -p "$WORK_DIR"

step "cmake --install $BUILD_DIR --prefix $PREFIX"
# CONFIG is the build's configuration ($<CONFIG>); empty when CMAKE_BUILD_TYPE is empty.
if [ -n "${CONFIG:-}" ]; then
  "$CMAKE" --install "$BUILD_DIR" --prefix "$PREFIX" --config "$CONFIG"
else
  "$CMAKE" --install "$BUILD_DIR" --prefix "$PREFIX"
fi

step "installed files"
for f in "$INCDIR/dener/dener.h" "$INCDIR/dener/dener.hpp" "$INCDIR/dener/render.h" "$INCDIR/dener/render.hpp" \
         "$LIB/libdener.so" "$LIB/libdener.so.$ABI" "$LIB/libdener_render.so" "$LIB/libdener_render.so.$RENDER_ABI" \
         "$CMDIR/denerConfig.cmake" "$CMDIR/denerConfigVersion.cmake" \
         "$CMDIR/denerTargets.cmake" "$PCDIR/dener.pc"; do
  [ -e "$f" ] || fail "not installed: $f"
  echo "ok  $f"
done
if [ -n "${DDS_ABI:-}" ]; then
  for f in "$INCDIR/dener/dds.h" "$LIB/libdener_dds.so" "$LIB/libdener_dds.so.$DDS_ABI" "$PCDIR/dener-dds.pc"; do
    [ -e "$f" ] || fail "not installed: $f"
    echo "ok  $f"
  done
fi
[ -L "$LIB/libdener.so" ] || fail "$LIB/libdener.so is not a symlink (namelink)"
[ -L "$LIB/libdener.so.$ABI" ] || fail "$LIB/libdener.so.$ABI is not a symlink (soname link)"
leaked=$(find "$PREFIX" -name '*dener_core*' -print)
[ -z "$leaked" ] || fail "the private dener_core was installed: $leaked"
# Relocatable: nothing installed may point back into the build or source tree.
if grep -rIlF -e "$BUILD_DIR" -e "$SOURCE_DIR" "$CMDIR" "$PCDIR"; then
  fail "installed package files refer to the build or source tree (listed above)"
fi

step "find_package(dener): targets, version, components"
mkdir -p "$WORK_DIR/package-check"
cat > "$WORK_DIR/package-check/CMakeLists.txt" <<'CMAKE_EOF'
cmake_minimum_required(VERSION 3.22)
project(dener_package_check NONE)
find_package(dener ${EXPECT_VERSION} EXACT REQUIRED COMPONENTS c cpp render)
foreach(t dener::dener dener::cpp dener::render)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "find_package(dener) did not define ${t}")
  endif()
endforeach()
get_target_property(inc dener::dener INTERFACE_INCLUDE_DIRECTORIES)
foreach(path IN ITEMS "${inc}" "${dener_DIR}")
  string(FIND "${path}" "${EXPECT_PREFIX}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "${path} (dener::dener's include dir or dener_DIR) is not under ${EXPECT_PREFIX}")
  endif()
endforeach()
math(EXPR next_major "${dener_VERSION_MAJOR} + 1")
unset(dener_DIR CACHE)
find_package(dener ${next_major}.0 QUIET)
if(dener_FOUND)
  message(FATAL_ERROR "find_package(dener ${next_major}.0) accepted ${dener_VERSION} (want SameMajorVersion)")
endif()
message(STATUS "dener ${EXPECT_VERSION}: dener::dener, dener::cpp and dener::render from ${EXPECT_PREFIX}")
CMAKE_EOF
"$CMAKE" -S "$WORK_DIR/package-check" -B "$WORK_DIR/package-check/build" \
  -DCMAKE_PREFIX_PATH="$PREFIX" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  -DEXPECT_VERSION="$VERSION" -DEXPECT_PREFIX="$PREFIX"

# build_cmake NAME: configure and build examples/NAME against the installed package only.
build_cmake() {
  name=$1
  set -- -S "$SOURCE_DIR/examples/$name" -B "$WORK_DIR/build-$name" -G "$GENERATOR" \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER="$CC" -DCMAKE_CXX_COMPILER="$CXX" \
    -DCMAKE_PREFIX_PATH="$PREFIX" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
    -DCMAKE_C_FLAGS="$EXTRA_FLAGS" -DCMAKE_CXX_FLAGS="$EXTRA_FLAGS" -DCMAKE_EXE_LINKER_FLAGS="$EXTRA_FLAGS"
  [ -z "${MAKE_PROGRAM:-}" ] || set -- "$@" -DCMAKE_MAKE_PROGRAM="$MAKE_PROGRAM"
  "$CMAKE" "$@"
  found=$(sed -n 's/^dener_DIR:PATH=//p' "$WORK_DIR/build-$name/CMakeCache.txt")
  case "$found" in
    "$PREFIX"/*) echo "examples/$name uses $found" ;;
    *) fail "examples/$name found dener in '$found', not in $PREFIX" ;;
  esac
  "$CMAKE" --build "$WORK_DIR/build-$name" --config Release
}

for name in c cpp; do
  step "examples/$name with CMake (find_package(dener))"
  build_cmake "$name"
  exe="$WORK_DIR/build-$name/dener_example_$name"
  [ -x "$exe" ] || exe="$WORK_DIR/build-$name/Release/dener_example_$name"
  run "cmake-$name" "$exe"
done

step "examples/c and examples/cpp with $CC, $CXX and pkg-config"
command -v "$PKG_CONFIG" >/dev/null 2>&1 || fail "pkg-config ($PKG_CONFIG) is not installed"
PKG_CONFIG_PATH="$PCDIR"
export PKG_CONFIG_PATH
# pc_flags MODULE LIB...: sets $flags to pkg-config's --cflags --libs of MODULE, after checking
# that MODULE is found at $VERSION and that the flags name every LIB.
pc_flags() {
  module=$1
  shift
  got=$("$PKG_CONFIG" --modversion "$module") || fail "pkg-config does not find $module in $PCDIR"
  [ "$got" = "$VERSION" ] || fail "pkg-config says $module $got, want $VERSION"
  flags=$("$PKG_CONFIG" --cflags --libs "$module") || fail "pkg-config --cflags --libs $module failed"
  echo "pkg-config --cflags --libs $module: $flags"
  for lib in "$@"; do
    case " $flags " in *" $lib "*) ;; *) fail "$module's flags lack $lib: $flags" ;; esac
  done
}
pc_flags dener -ldener
# dener-render.pc requires dener.pc: its flags are both libraries'.
pc_flags dener-render -ldener_render -ldener
# $EXTRA_FLAGS and $flags are word-split on purpose.
# shellcheck disable=SC2086
"$CC" -std=c99 -Wall -Wextra -pedantic -Werror $EXTRA_FLAGS "$SOURCE_DIR/examples/c/main.c" \
  -o "$WORK_DIR/example_pc_c" $flags
run pkg-config-c "$WORK_DIR/example_pc_c" "$LIB"
# shellcheck disable=SC2086
"$CXX" -std=c++20 -Wall -Wextra -pedantic -Wconversion -Werror $EXTRA_FLAGS "$SOURCE_DIR/examples/cpp/main.cpp" \
  -o "$WORK_DIR/example_pc_cpp" $flags
run pkg-config-cpp "$WORK_DIR/example_pc_cpp" "$LIB"

if [ -n "${DDS_ABI:-}" ]; then
  step "libdener_dds with $CC and pkg-config (dener-dds.pc)"
  # dener-dds.pc requires dener.pc (dds.h includes dener.h): its flags are both libraries'.
  pc_flags dener-dds -ldener_dds -ldener
  loopback=$("$PKG_CONFIG" --variable=loopback_config dener-dds)
  [ -f "$loopback" ] || fail "dener-dds.pc's loopback_config '$loopback' is not an installed file"
  case "$loopback" in "$PREFIX"/*) ;; *) fail "loopback_config '$loopback' is not under $PREFIX" ;; esac
  # shellcheck disable=SC2086
  "$CC" -std=c99 -Wall -Wextra -pedantic -Werror $EXTRA_FLAGS "$SOURCE_DIR/tests/install/dds_pkgconfig.c" \
    -o "$WORK_DIR/dds_pkgconfig" $flags
  # A domain of its own per run (nothing is published; the loopback config keeps it on lo).
  LD_LIBRARY_PATH="$LIB${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$WORK_DIR/dds_pkgconfig" "$loopback" $((200 + $$ % 33)) ||
    fail "dds_pkgconfig (built with pkg-config's dener-dds flags) failed"
fi

step "PASS: installed dener builds and runs examples/c and examples/cpp with CMake and pkg-config"
