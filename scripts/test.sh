#!/usr/bin/env bash
# Installs the package with its test extras, then runs every test: Rust and Python.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
python -m pip install --quiet ".[test]"
# unit, integration and doc tests in one run (--all-targets would leave the doctests out),
# then each benchmark once as a test
cargo test --release
cargo test --release --benches
# the Python tests on two processes; a module's expensive shared fixture stays on one
# (docs/testing.md, "Running the suite")
python -m pytest -q -n 2 --dist loadgroup tests/python
