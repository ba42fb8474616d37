#!/bin/sh
# Install dener into a fresh prefix and build examples/c against the installed copy, with CMake
# and with pkg-config; run both programs. Called by ctest (tests/install/CMakeLists.txt), which
# passes everything through the environment:
#   CMAKE GENERATOR MAKE_PROGRAM BUILD_DIR CONFIG WORK_DIR EXAMPLE_DIR SOURCE_DIR CC PKG_CONFIG
#   LIBDIR INCLUDEDIR PKGCONFIGDIR CMAKEDIR VERSION ABI EXTRA_FLAGS
# Exit status: 0 pass, anything else fail.
set -eu

step() { printf '\n== %s\n' "$*"; }
fail() { printf 'FAIL: %s\n' "$*" >&2; exit 1; }

PREFIX="$WORK_DIR/prefix"
case "$LIBDIR" in /*) LIB="$LIBDIR" ;; *) LIB="$PREFIX/$LIBDIR" ;; esac
case "$PKGCONFIGDIR" in /*) PCDIR="$PKGCONFIGDIR" ;; *) PCDIR="$PREFIX/$PKGCONFIGDIR" ;; esac
case "$CMAKEDIR" in /*) CMDIR="$CMAKEDIR" ;; *) CMDIR="$PREFIX/$CMAKEDIR" ;; esac
case "$INCLUDEDIR" in /*) INCDIR="$INCLUDEDIR" ;; *) INCDIR="$PREFIX/$INCLUDEDIR" ;; esac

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
for f in "$INCDIR/dener/dener.h" "$LIB/libdener.so" "$LIB/libdener.so.$ABI" \
         "$CMDIR/denerConfig.cmake" "$CMDIR/denerConfigVersion.cmake" \
         "$CMDIR/denerTargets.cmake" "$PCDIR/dener.pc"; do
  [ -e "$f" ] || fail "not installed: $f"
  echo "ok  $f"
done
[ -L "$LIB/libdener.so" ] || fail "$LIB/libdener.so is not a symlink (namelink)"
[ -L "$LIB/libdener.so.$ABI" ] || fail "$LIB/libdener.so.$ABI is not a symlink (soname link)"
leaked=$(find "$PREFIX" -name '*dener_core*' -print)
[ -z "$leaked" ] || fail "the private dener_core was installed: $leaked"
# Relocatable: nothing installed may point back into the build or source tree.
if grep -rIlF -e "$BUILD_DIR" -e "$SOURCE_DIR" "$CMDIR" "$PCDIR/dener.pc"; then
  fail "installed package files refer to the build or source tree (listed above)"
fi

step "find_package(dener): targets, version, components"
mkdir -p "$WORK_DIR/package-check"
cat > "$WORK_DIR/package-check/CMakeLists.txt" <<'CMAKE_EOF'
cmake_minimum_required(VERSION 3.22)
project(dener_package_check NONE)
find_package(dener ${EXPECT_VERSION} EXACT REQUIRED COMPONENTS c cpp)
foreach(t dener::dener dener::cpp)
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
message(STATUS "dener ${EXPECT_VERSION}: dener::dener and dener::cpp from ${EXPECT_PREFIX}")
CMAKE_EOF
"$CMAKE" -S "$WORK_DIR/package-check" -B "$WORK_DIR/package-check/build" \
  -DCMAKE_PREFIX_PATH="$PREFIX" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  -DEXPECT_VERSION="$VERSION" -DEXPECT_PREFIX="$PREFIX"

step "examples/c with CMake (find_package(dener))"
set -- -S "$EXAMPLE_DIR" -B "$WORK_DIR/build-cmake" -G "$GENERATOR" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER="$CC" -DCMAKE_PREFIX_PATH="$PREFIX" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  -DCMAKE_C_FLAGS="$EXTRA_FLAGS" -DCMAKE_EXE_LINKER_FLAGS="$EXTRA_FLAGS"
[ -z "${MAKE_PROGRAM:-}" ] || set -- "$@" -DCMAKE_MAKE_PROGRAM="$MAKE_PROGRAM"
"$CMAKE" "$@"
found=$(sed -n 's/^dener_DIR:PATH=//p' "$WORK_DIR/build-cmake/CMakeCache.txt")
case "$found" in
  "$PREFIX"/*) echo "examples/c uses $found" ;;
  *) fail "examples/c found dener in '$found', not in $PREFIX" ;;
esac
"$CMAKE" --build "$WORK_DIR/build-cmake" --config Release
exe="$WORK_DIR/build-cmake/dener_example_c"
[ -x "$exe" ] || exe="$WORK_DIR/build-cmake/Release/dener_example_c"
"$exe" || fail "the CMake-built example exited with $?"

step "examples/c with $CC and pkg-config"
command -v "$PKG_CONFIG" >/dev/null 2>&1 || fail "pkg-config ($PKG_CONFIG) is not installed"
PKG_CONFIG_PATH="$PCDIR"
export PKG_CONFIG_PATH
got=$("$PKG_CONFIG" --modversion dener) || fail "pkg-config does not find dener in $PCDIR"
[ "$got" = "$VERSION" ] || fail "pkg-config says dener $got, want $VERSION"
flags=$("$PKG_CONFIG" --cflags --libs dener)
echo "pkg-config --cflags --libs dener: $flags"
# $EXTRA_FLAGS and $flags are word-split on purpose.
# shellcheck disable=SC2086
"$CC" -std=c99 -Wall -Wextra -pedantic -Werror $EXTRA_FLAGS "$EXAMPLE_DIR/main.c" -o "$WORK_DIR/example_pc" $flags -lm
LD_LIBRARY_PATH="$LIB${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$WORK_DIR/example_pc" ||
  fail "the pkg-config-built example exited with $?"

step "PASS: installed dener builds and runs examples/c with CMake and pkg-config"
