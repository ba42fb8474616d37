#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz (preset fuzz: clang-14, ASan + UBSan).
# Usage: scripts/fuzz.sh TARGET SECONDS     one target, e.g. scripts/fuzz.sh fuzz_world 300
#        scripts/fuzz.sh all SECONDS        every target, SECONDS each, one after the other
# Configures and builds the preset if needed. Each target runs on a copy of its committed
# corpus (tests/fuzz/corpus/<target>/, copied into build/fuzz/work/<target>/corpus, where new
# inputs accumulate between runs; the committed corpus is never written) with its dictionary
# (tests/fuzz/dict/<target>.dict, if there is one).
# Exits non-zero on any finding: a crash or assertion (abort), an ASan or UBSan report, a leak,
# an out-of-memory (-rss_limit_mb=2048) or a timeout (-timeout=10 s per input). The input that
# did it is saved as build/fuzz/work/<target>/artifacts/{crash,leak,oom,timeout}-<sha1>;
# reproduce it with  build/fuzz/tests/fuzz/<target> <that file>.
# Environment: DENER_FUZZ_JOBS (build jobs, default nproc), DENER_FUZZ_FRESH=1 (start from the
# committed corpus again), DENER_FUZZ_KNOWN=1 (fuzz_world: let in the issues being fixed).
set -euo pipefail
cd "$(dirname "$0")/.."

all_targets=(fuzz_policy_load fuzz_checkpoint_load fuzz_run_config_toml fuzz_run_json fuzz_world fuzz_deploy
  fuzz_dds_samples)

if [ $# -ne 2 ] || ! [[ "$2" =~ ^[0-9]+$ ]]; then
  echo "usage: $0 TARGET|all SECONDS   (targets: ${all_targets[*]})" >&2
  exit 2
fi
seconds=$2
if [ "$1" = all ]; then
  targets=("${all_targets[@]}")
else
  targets=("$1")
fi

build=build/fuzz
jobs=${DENER_FUZZ_JOBS:-$(nproc 2>/dev/null || echo 2)}
[ -f "$build/build.ninja" ] || cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs"

export ASAN_OPTIONS=${ASAN_OPTIONS_FUZZ:-halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS_FUZZ:-halt_on_error=1:abort_on_error=1:print_stacktrace=1:symbolize=1}

failed=()
for t in "${targets[@]}"; do
  bin=$build/tests/fuzz/$t
  if [ ! -x "$bin" ]; then
    echo "fuzz: $t: no such target ($bin; targets: ${all_targets[*]})" >&2
    failed+=("$t")
    continue
  fi
  work=$build/work/$t
  [ "${DENER_FUZZ_FRESH:-0}" = 1 ] && rm -rf "$work/corpus"
  mkdir -p "$work/corpus" "$work/artifacts" "$work/tmp"
  cp -r tests/fuzz/corpus/"$t"/. "$work/corpus/"
  dict=()
  [ -f tests/fuzz/dict/"$t".dict ] && dict=(-dict=tests/fuzz/dict/"$t".dict)
  echo "==> [fuzz] $t for ${seconds}s ($(find "$work/corpus" -type f | wc -l) corpus inputs)"
  rc=0
  TMPDIR=$PWD/$work/tmp "$bin" "$work/corpus" "${dict[@]}" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -error_exitcode=77 -timeout_exitcode=78 \
    -artifact_prefix="$work/artifacts/" -print_final_stats=1 -close_fd_mask=1 \
    >"$work/log" 2>&1 || rc=$?
  rm -rf "$work/tmp"
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log" | tail -1)
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $t: FINDING (exit $rc); the log is $work/log:" >&2
    grep -E "ERROR: |runtime error|FUZZ FINDING|Test unit written|SUMMARY|out-of-memory|timeout" "$work/log" | head -20 >&2
    failed+=("$t")
  else
    echo "    $t: ${runs:-?} runs, ${rate:-?} exec/s, no finding"
  fi
done

if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz: findings or errors in: ${failed[*]} (inputs under $build/work/<target>/artifacts/)" >&2
  exit 1
fi
echo "==> fuzz: ${targets[*]}: no finding in ${seconds}s each"
