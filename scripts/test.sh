#!/usr/bin/env bash
# Installs the package with its test extras, then runs every test: Rust and Python.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
python -m pip install --quiet ".[test]"
cargo test --release --all-targets
cargo test --release --doc
python -m pytest -q tests/python
