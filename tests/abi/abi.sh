#!/bin/sh
# The ABI of a dener shared library as libabigail sees it, and its comparison with a baseline.
#
#   abi.sh dump  LIBRARY OUT.abi HEADER_DIR...
#   abi.sh check LIBRARY BASELINE.abi SUPPRESSIONS WORK_DIR HEADER_DIR...
#
# dump writes the library's ABI to OUT.abi: every exported function and variable with the
# types reachable from its declaration, as DWARF describes them (the library needs -g). Only
# types defined in the public headers under HEADER_DIR... are kept, so the private definitions
# behind opaque handles (struct dener_world and the C++ classes inside it) are not part of it.
# Nothing of the build is in it: no paths (corpus, compilation directory, source locations;
# translation units by file name only), no undefined symbols (sanitizer and C++ runtime
# imports), no DT_NEEDED list, and type ids are hashes of the types. So an unchanged ABI
# compares equal whatever the build directory, optimisation level or sanitizers.
#
# check dumps LIBRARY the same way and compares it with BASELINE.abi. It passes when the ABIs
# are equal or differ only by what dener's rules make compatible: new functions or variables,
# and data members appended at the end of a struct that begins with uint32_t struct_size. It
# fails on anything else:
#  - a removed function or variable: abidiff's ABIDIFF_ABI_INCOMPATIBLE_CHANGE (exit bit 3);
#  - any changed type or signature: abidiff reports these only as ABIDIFF_ABI_CHANGE (bit 2)
#    and leaves the verdict to a human, but for a C ABI a changed parameter or a reordered
#    field is always incompatible. abidiff runs again without the additions and with the
#    appended-field suppression (SUPPRESSIONS, abi/dener.abignore): anything still reported
#    fails. libabigail's suppression also hides reordered or retyped members of those structs,
#    so struct_layout.py then checks every struct member by member.
# When the library's SONAME (hence ABI major) differs from the baseline's, the major was bumped
# on purpose: incompatible changes are allowed, and the check fails saying that the baseline
# must be regenerated (scripts/update-abi-baseline.sh) and committed with the bump.
#
# Tools from the environment: ABIDW, ABIDIFF (default abidw, abidiff: Debian's abigail-tools),
# PYTHON (default python3).
set -eu

ABIDW=${ABIDW:-abidw}
ABIDIFF=${ABIDIFF:-abidiff}
PYTHON=${PYTHON:-python3}
HERE=$(cd "$(dirname "$0")" && pwd)

fail() { printf 'FAIL: %s\n' "$*" >&2; exit 1; }

dump() {
  lib=$1 out=$2
  shift 2
  [ -f "$lib" ] || fail "no library at $lib"
  command -v "$ABIDW" >/dev/null 2>&1 || fail "$ABIDW not found: install abigail-tools (scripts/install-deps.sh)"
  hd=""
  for d in "$@"; do hd="$hd --headers-dir $d"; done
  # $hd is word-split on purpose (directories without spaces: the project's own).
  # shellcheck disable=SC2086
  "$ABIDW" --exported-interfaces-only --no-corpus-path --no-comp-dir-path --no-show-locs --no-elf-needed \
    --drop-undefined-syms --type-id-style hash $hd --drop-private-types --out-file "$out.tmp" "$lib" ||
    fail "$ABIDW could not read $lib"
  # Each translation unit is named by its absolute source path: keep the file name only.
  sed "s|\(<abi-instr [^>]*path='\)[^']*/\([^'/]*'\)|\1\2|" "$out.tmp" > "$out"
  rm -f "$out.tmp"
  # Without DWARF abidw still lists the symbols but no types: a dump that cannot see a struct is
  # no baseline and no check.
  grep -q '<class-decl' "$out" || fail "$lib has no debug info for its types (build it with -g)"
}

soname_of() { sed -n "s/.*<abi-corpus [^>]*soname='\([^']*\)'.*/\1/p" "$1" | head -n 1; }

check() {
  lib=$1 baseline=$2 suppr=$3 work=$4
  shift 4
  [ -f "$baseline" ] || fail "no baseline $baseline: generate it with scripts/update-abi-baseline.sh"
  mkdir -p "$work"
  name=$(basename "$baseline" .abi)
  current="$work/$name.abi"
  dump "$lib" "$current" "$@"

  old=$(soname_of "$baseline")
  new=$(soname_of "$current")
  if [ "$old" != "$new" ]; then
    fail "the SONAME is $new, the baseline's is $old: the ABI major was changed, so incompatible changes are" \
      "allowed; now regenerate the baseline (scripts/update-abi-baseline.sh) and commit abi/"
  fi

  status=0
  "$ABIDIFF" --no-default-suppression --no-show-locs "$baseline" "$current" > "$work/$name.diff" 2>&1 || status=$?
  cat "$work/$name.diff"
  if [ $((status & 3)) -ne 0 ]; then fail "abidiff failed (exit status $status)"; fi
  if [ "$status" -eq 0 ]; then
    echo "PASS: $lib has the ABI of $baseline"
    return 0
  fi
  if [ $((status & 8)) -ne 0 ]; then
    fail "incompatible ABI change against $baseline (a removed function or variable, above)." \
      "Restore it, or bump the ABI major (DENER_ABI_VERSION / DENER_RENDER_ABI_VERSION)"
  fi
  # Bit 2 alone. Is anything left once additions and appended struct fields are set aside?
  status=0
  "$ABIDIFF" --no-default-suppression --suppressions "$suppr" --no-show-locs --no-added-syms \
    "$baseline" "$current" > "$work/$name.remaining.diff" 2>&1 || status=$?
  if [ $((status & 3)) -ne 0 ]; then fail "abidiff failed (exit status $status)"; fi
  if [ "$status" -ne 0 ]; then
    echo "== changes other than additions:"
    cat "$work/$name.remaining.diff"
    fail "changed types or signatures against $baseline (above): incompatible for a C ABI." \
      "Undo them (append struct fields at the end, add functions rather than change them)," \
      "or bump the ABI major"
  fi
  "$PYTHON" "$HERE/struct_layout.py" "$baseline" "$current" ||
    fail "struct layouts changed against $baseline (above): incompatible for a C ABI. Append fields" \
      "at the end of struct_size-first structs only, or bump the ABI major"
  echo "PASS: only compatible additions against $baseline (listed above);" \
    "regenerate the baseline (scripts/update-abi-baseline.sh) so that the check covers them"
}

case "${1:-}" in
  dump) shift; [ $# -ge 3 ] || fail "usage: abi.sh dump LIBRARY OUT.abi HEADER_DIR..."; dump "$@" ;;
  check) shift; [ $# -ge 5 ] || fail "usage: abi.sh check LIBRARY BASELINE.abi SUPPRESSIONS WORK_DIR HEADER_DIR..."; check "$@" ;;
  *) fail "usage: abi.sh dump|check ..." ;;
esac
