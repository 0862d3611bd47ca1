#!/usr/bin/env bash
# Installs bumpsurf into .venv and runs the main job: the paper-like world as the planner
# sees it and its global path, then the head-on encounter driven with its detour.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
python -m pip install --quiet ".[plot]"
python -m bumpsurf_rs info scenarios/paper_like.json
python -m bumpsurf_rs plan scenarios/paper_like.json -o plan.json
python -m bumpsurf_rs simulate scenarios/head_on.json -o sim.json
echo "wrote plan.json and sim.json"
