#!/usr/bin/env bash
# Installs the package with its test extras, then runs the suite: Rust and Python, in
# minutes. The same guarantees at full size, and the benchmarks run once as tests, are
# scripts/test_long.sh, which CI runs too (docs/testing.md, "Running the suite").
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
# The Python packages the tests use install while the Rust tests compile; then pip builds
# the extension, whose crate (src/python) finds the library and its dependencies compiled.
python -m pip install --quiet -r <(python scripts/requirements.py test) &
installing=$!
trap 'kill "$installing" 2>/dev/null || true' EXIT
cargo test --release --no-run --quiet
wait "$installing"
python -m pip install --quiet --no-deps .
# unit, integration and doc tests
cargo test --release --quiet
# the Python tests on two processes; a module's expensive shared fixture stays on one
python -m pytest -q -n 2 --dist loadgroup -m "not long" tests/python
