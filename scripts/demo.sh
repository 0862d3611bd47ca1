#!/usr/bin/env bash
# Installs bumpsurf into .venv and runs the main job on the paper-like scenario: the
# world as the planner sees it, then the global path.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
python -m pip install --quiet ".[plot]"
python -m bumpsurf_rs info scenarios/paper_like.json
python -m bumpsurf_rs plan scenarios/paper_like.json -o plan.json
echo "wrote plan.json"
