#!/usr/bin/env bash
# Runs every test of dener: installs the Debian packages it needs, then builds and tests twice,
# in Release with warnings as errors (preset ci) and under ASan + UBSan (preset ci-asan).
# Usage: scripts/test.sh            (both builds)
#        DENER_TEST_PRESETS=ci scripts/test.sh   (only the Release build)
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh

jobs=$(nproc 2>/dev/null || echo 2)
presets=${DENER_TEST_PRESETS:-"ci ci-asan"}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

for preset in $presets; do
  echo "==> [$preset] configure"
  cmake --preset "$preset" >/dev/null
  echo "==> [$preset] build"
  cmake --build --preset "$preset" -j "$jobs"
  echo "==> [$preset] test"
  ctest --preset "$preset" -j "$jobs"
done
echo "==> all test builds passed: $presets"
