#!/usr/bin/env bash
# Installs the package with its test extras, then runs every test: Rust and Python.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
python -m pip install --quiet ".[test]"
# unit, integration and doc tests in one run (--all-targets would leave the doctests out),
# then each benchmark once as a test
cargo test --release
cargo test --release --benches
python -m pytest -q tests/python
