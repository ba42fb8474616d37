#!/usr/bin/env bash
# Runs every test of dener: installs the Debian packages it needs, starts a one-node Slurm
# (scripts/slurm-local.sh) for the sweep tests, then builds and tests twice,
# in Release with warnings as errors (preset ci) and under ASan + UBSan (preset ci-asan), then
# builds the libFuzzer targets (preset fuzz, clang) and runs each for DENER_FUZZ_SECONDS.
# Usage: scripts/test.sh            (both builds, then 30 s of each fuzz target)
#        DENER_TEST_PRESETS=ci scripts/test.sh   (only the Release build, then the fuzzers)
#        DENER_FUZZ_SECONDS=0 scripts/test.sh    (no fuzzing)
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh

jobs=$(nproc 2>/dev/null || echo 2)
presets=${DENER_TEST_PRESETS:-"ci ci-asan"}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# A one-node Slurm for the tests of dener sweep --executor slurm (label slurm), stopped by its
# daemons' PIDs when this script ends, however it ends.
slurm_dir=$(mktemp -d /tmp/dener-slurm.XXXXXX)
trap 'bash scripts/slurm-local.sh stop "$slurm_dir" >/dev/null || true; rm -rf "$slurm_dir"' EXIT
bash scripts/slurm-local.sh start "$slurm_dir"
export SLURM_CONF=$slurm_dir/slurm.conf

for preset in $presets; do
  echo "==> [$preset] configure"
  cmake --preset "$preset" >/dev/null
  echo "==> [$preset] build"
  cmake --build --preset "$preset" -j "$jobs"
  echo "==> [$preset] test"
  ctest --preset "$preset" -j "$jobs"
done
echo "==> all test builds passed: $presets"

# Fuzzing (scripts/fuzz.sh): any crash, sanitizer report, leak, OOM or timeout fails the run.
fuzz_seconds=${DENER_FUZZ_SECONDS:-30}
if [ "$fuzz_seconds" -gt 0 ]; then
  echo "==> [fuzz] configure, build, and every target for ${fuzz_seconds}s"
  DENER_FUZZ_JOBS=$jobs DENER_FUZZ_FRESH=1 bash scripts/fuzz.sh all "$fuzz_seconds"
else
  echo "==> [fuzz] skipped (DENER_FUZZ_SECONDS=0)"
fi
