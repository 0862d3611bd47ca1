#!/usr/bin/env bash
# Installs the package with its test extras, then runs the suite: Rust and Python, in
# minutes. The same guarantees at full size are scripts/test_long.sh, which CI runs too
# (docs/testing.md, "Running the suite").
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
# The Rust tests and benchmarks compile while pip fetches the Python packages; the
# extension's build then finds the dependencies it shares with them compiled (Cargo.toml
# asks for the same features in both builds).
cargo test --release --no-run --all-targets --quiet &
compiling=$!
trap 'kill "$compiling" 2>/dev/null || true' EXIT
python -m pip install --quiet ".[test]"
wait "$compiling"
# unit, integration and doc tests in one run (--all-targets would leave the doctests out),
# then each benchmark once as a test
cargo test --release --quiet
cargo test --release --benches --quiet
# the Python tests on two processes; a module's expensive shared fixture stays on one
python -m pytest -q -n 2 --dist loadgroup -m "not long" tests/python
