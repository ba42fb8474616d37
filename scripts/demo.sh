#!/usr/bin/env bash
# The main job: installs the Debian packages, builds dener (Release), trains a short kNN-DeNeR
# run on the defaults (about a minute on 2 cores), evaluates it and prints the Table II-style
# summary. The run folder is runs/quick_knn-<UTC time>/.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default -j "$(nproc 2>/dev/null || echo 2)"

dener=build/default/frontends/cli/dener
"$dener" version
"$dener" train examples/configs/quick_knn.toml
