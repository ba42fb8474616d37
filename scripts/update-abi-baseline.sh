#!/usr/bin/env bash
# Regenerates the ABI baselines abi/libdener.abi and abi/libdener_render.abi, which the ctest
# checks abi_compat_dener / abi_compat_render (tests/abi) compare the built libraries with.
#
# Run it after a compatible addition to dener.h or render.h (new functions, fields appended to a
# struct_size-first struct) so the check covers the new entry points, or after bumping an ABI
# major (DENER_ABI_VERSION / DENER_RENDER_ABI_VERSION), then commit abi/.
#
# Usage: scripts/update-abi-baseline.sh [BUILD_DIR]
#   BUILD_DIR: an existing build whose libdener and libdener_render carry DWARF (any build with
#   tests enabled: tests/abi adds -g to the two libraries; or a RelWithDebInfo/Debug build). It
#   is brought up to date first. Without it, build/abi-baseline is configured (RelWithDebInfo,
#   no tests) and built. The dumps do not depend on the build directory, the optimisation level
#   or the sanitizers (tests/abi/abi.sh keeps only what the public headers define).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

build=${1:-}
if [ -z "$build" ]; then
  build=build/abi-baseline
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDENER_BUILD_TESTS=OFF \
    -DDENER_BUILD_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$build" --target dener dener_render

dener_lib="$build/capi/libdener.so"
render_lib="$build/frontends/render/libdener_render.so"

sh tests/abi/abi.sh dump "$dener_lib" abi/libdener.abi "$root/capi/include/dener"
sh tests/abi/abi.sh dump "$render_lib" abi/libdener_render.abi "$root/frontends/render/include/dener" \
  "$root/capi/include/dener"
echo "update-abi-baseline: wrote abi/libdener.abi ($(grep -c '<elf-symbol ' abi/libdener.abi) symbols) and" \
  "abi/libdener_render.abi ($(grep -c '<elf-symbol ' abi/libdener_render.abi) symbols) from $build"
git --no-pager diff --stat -- abi/ 2>/dev/null || true
