#!/usr/bin/env bash
# Fuzz the Python API and the command line for MINUTES (default 10): hypothesis's random
# inputs against the installed bumpsurf_rs (build it first: pip install ".[test]").
# Prints the inputs run per face and every failure with its input; exits 1 on a failure.
#   bash scripts/fuzz.sh [MINUTES]
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
python tests/fuzz/fuzz_faces.py "${1:-10}"
