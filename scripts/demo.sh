#!/usr/bin/env bash
# The main job: installs the Debian packages, builds dener (Release), and runs a short
# simulated demo on the paper's 2 m x 2 m kNN-DeNeR setting, printing its summary.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default -j "$(nproc 2>/dev/null || echo 2)"

dener=build/default/frontends/cli/dener
"$dener" version
"$dener" sim examples/configs/paper_2m_knn.toml --episodes 5 --seed 1
