#!/usr/bin/env bash
# Lists the functions of core, capi, the CLI and the C++ binding that are longer than the
# conventions allow (docs/conventions.md, "Style": functions under about 80 lines), with
# clang-tidy's readability-function-size; exits 1 if there is any.
#
# Usage: scripts/check-function-size.sh [BUILD_DIR] [MAX_LINES]
#   BUILD_DIR: a configured build with compile_commands.json (default build/default); the C++
#   binding's headers are checked through the tests and the CLI that include them.
#   MAX_LINES: the longest body allowed, in lines with blank lines and comments (default 80).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=${1:-build/default}
max=${2:-80}
[ -f "$build/compile_commands.json" ] || { echo "check-function-size: no $build/compile_commands.json: configure first" >&2; exit 2; }

mapfile -t files < <(ls frontends/cli/*.cpp capi/src/*.cpp tests/cpp/test_*.cpp; find core/src -name '*.cpp' | sort)
config="{Checks: '-*,readability-function-size', CheckOptions: [{key: readability-function-size.LineThreshold, value: $max}]}"
found=$(for f in "${files[@]}"; do
  clang-tidy -p "$build" --quiet -config="$config" --header-filter="^$root/(core|capi|frontends/cli|bindings/cpp)/" "$f" \
    2>/dev/null | grep -A3 "exceeds recommended size" | grep -E "warning:|note: [0-9]+ lines" || true
done | paste - - | sed -E "s|^$root/||; s/: warning: function (.*) exceeds.*note: ([0-9]+) lines.*/: \\1, \\2 lines/" |
  grep -v '^tests/' | sort -u || true)  # the tests are there for the headers they include
if [ -n "$found" ]; then
  echo "$found"
  echo "check-function-size: $(echo "$found" | wc -l) function(s) over $max lines" >&2
  exit 1
fi
echo "check-function-size: no function over $max lines in ${#files[@]} files and the headers they include"
