#!/usr/bin/env bash
# Installs bumpsurf (with the plot extra) into .venv and runs the paper's experiment: plan,
# a crossing mover the robot accelerates past, a head-on mover it detours around; prints
# the report (also into DIR/report.txt) and writes the JSON files and every picture into
# DIR (default: demo/).
#   bash scripts/demo.sh [DIR] [--seed N]
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
python -m pip install --quiet ".[plot]"
out="${1:-demo}"
mkdir -p "$out"
python -m bumpsurf_rs demo --out "$out" "${@:2}" | tee "$out/report.txt"
exit "${PIPESTATUS[0]}"
