#!/usr/bin/env bash
# The main job: installs the Debian packages, builds dener (Release), trains a short kNN-DeNeR
# run on the defaults (about a minute on 2 cores), evaluates it, prints the Table II-style
# summary and draws it. The run folder runs/quick_knn-<UTC time>/ then holds snapshot.png and
# trajectory.png (evaluation episode 0) and learning_curves.png / distance_vs_arena.png.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default -j "$(nproc 2>/dev/null || echo 2)"

dener=build/default/frontends/cli/dener
"$dener" version
run="runs/quick_knn-$(date -u +%Y%m%dT%H%M%SZ)"
"$dener" train examples/configs/quick_knn.toml --out "$run"
# The charts need matplotlib: Debian's, which /usr/bin/python3 has (install-deps.sh).
/usr/bin/python3 examples/plots/plot_runs.py "$run" --out "$run"
echo "pictures: $run/snapshot.png $run/trajectory.png $run/learning_curves.png $run/distance_vs_arena.png"
