#!/usr/bin/env bash
# Are `dener eval` and the evaluation at the end of `dener train` of two builds byte-identical?
# For a change that must not move the numbers (such as moving the evaluation into the library).
#
# Usage: [OLD_LIB_DIR=DIR] [NEW_LIB_DIR=DIR] scripts/compare-eval-output.sh OLD_DENER NEW_DENER [WORK_DIR]
#   OLD_DENER, NEW_DENER: two `dener` programs. Each finds its own libdener through its rpath;
#   for a copied program, OLD_LIB_DIR / NEW_LIB_DIR name the directory of its libraries (its
#   LD_LIBRARY_PATH alone). WORK_DIR defaults to a fresh temporary directory.
#
# OLD_DENER trains two small runs (kNN with the mpe observation in 2 m x 2 m; CR with the local
# observation in 10 m x 10 m) whose files both programs then evaluate; each program also trains
# the same two runs itself (training is deterministic) and evaluates at its end. Every table,
# message, eval.json and picture is compared byte for byte; only wall times are masked ("seconds"
# in eval.json, the rates and durations in train's lines). Exit status 0: identical.
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,15p' "$0"; exit 2; }
work=$(realpath -m "${3:-$(mktemp -d)}")
mkdir -p "$work"
# program NAME DENER LIB_DIR: $work/NAME-dener runs DENER with its own libraries.
program() {
  printf '#!/bin/sh\n%sexec %s "$@"\n' "${3:+LD_LIBRARY_PATH='$3' }" "'$(realpath "$2")'" >"$work/$1-dener"
  chmod +x "$work/$1-dener"
  echo "$work/$1-dener"
}
old=$(program old "$1" "${OLD_LIB_DIR:-}") new=$(program new "$2" "${NEW_LIB_DIR:-}")
configs=$(cd "$(dirname "$0")/../examples/configs" && pwd)
tiny=(--set train.learning_starts=200 --set train.batch_size=64 --set train.update_every=50
      --set train.checkpoint_every=1000)

train() {  # train DENER OUT_PREFIX: the two runs, with their evaluations
  "$1" train "$configs/quick_knn.toml" "${tiny[@]}" --set train.episodes=200 --set eval.episodes=20 \
    --out "$2knn" >"$2knn.out" 2>"$2knn.err"
  "$1" train "$configs/paper_10m_cr.toml" "${tiny[@]}" --set train.episodes=16 --set eval.episodes=6 \
    --set train.n_worlds=1 --out "$2cr" >"$2cr.out" 2>"$2cr.err"
}

side() {  # side DENER NAME: everything NAME's program writes, in $work/NAME/out
  local d=$1 dir=$work/$2
  rm -rf "$dir" && mkdir -p "$dir/out" && cp -r "$work/runs/knn" "$work/runs/cr" "$dir/"
  cd "$dir"
  train "$d" train_
  set +e  # the last two are errors on purpose (exit statuses 2 and 1)
  "$d" eval knn --episodes 50 --seed 7 --json out/knn_50.json >out/knn_50.out 2>&1; echo "rc $?" >>out/rc
  "$d" eval knn/checkpoint.safetensors --episodes 1 --seed 3 --json out/knn_1.json >out/knn_1.out 2>&1
  echo "rc $?" >>out/rc
  "$d" eval cr --json - >out/cr_default.json 2>out/cr_default.err; echo "rc $?" >>out/rc
  "$d" eval cr/policy.safetensors --episodes 2 --seed 18446744073709551615 >out/cr_wrap.out 2>&1
  echo "rc $?" >>out/rc
  "$d" eval cr --episodes 0 >out/cr_0.out 2>&1; echo "rc $?" >>out/rc
  "$d" eval knn/missing.safetensors >out/missing.out 2>&1; echo "rc $?" >>out/rc
  set -e
  cp cr/eval.json out/cr.eval.json  # the wrapping-seed evaluation's (no --json given)
  cp train_knn/eval.json out/train_knn.eval.json && cp train_cr/eval.json out/train_cr.eval.json
  for r in train_knn train_cr knn cr; do
    cp "$r/snapshot.png" "out/$r.snapshot.png" && cp "$r/trajectory.png" "out/$r.trajectory.png"
  done
  cp train_knn.out train_knn.err train_cr.out train_cr.err out/
  sed -i -E 's/"seconds": [0-9.e+-]+/"seconds": X/' out/*.json
  sed -i -E 's/in [0-9.]+s \([0-9.]+ episodes\/s\)/in Xs/; s/[0-9.]+ ep\/s .*$/X/; s/\([0-9.]+ s\)/(X s)/' \
    out/train_*.out out/train_*.err
  cd - >/dev/null
}

mkdir -p "$work/runs"
(cd "$work/runs" && train "$old" "" && rm -f knn/eval.json cr/eval.json knn/*.png cr/*.png)
side "$old" old
side "$new" new
if diff -r "$work/old/out" "$work/new/out"; then
  echo "compare-eval-output: identical: $(ls "$work/old/out" | wc -l) files in $work/{old,new}/out"
else
  echo "compare-eval-output: the outputs differ (above); they are in $work/{old,new}/out" >&2
  exit 1
fi
