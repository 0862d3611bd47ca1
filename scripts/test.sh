#!/usr/bin/env bash
# Installs the package with its test extras, then runs the suite: Rust and Python, in
# minutes. The same guarantees at full size, and the benchmarks run once as tests, are
# scripts/test_long.sh, which CI runs too (docs/testing.md, "Running the suite").
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
# The Python packages the tests use install while cargo compiles.
python -m pip install --quiet -r <(python scripts/requirements.py test) &
installing=$!
trap 'kill "$installing" 2>/dev/null || true' EXIT
# One cargo run compiles the library, its tests and the extension's crate (src/python),
# whose pyo3 and numpy fill the second core while the library compiles. pyo3 reads the
# interpreter configuration maturin writes for an abi3 build; written here first, it lets
# maturin find the extension compiled (were it to differ, maturin would compile pyo3 and
# the bindings once more, nothing else).
target="${CARGO_TARGET_DIR:-target}"
pyo3_config="$PWD/$target/maturin/pyo3-config-$(rustc -vV | sed -n 's/^host: //p')-3.11-abi3.txt"
mkdir -p "$(dirname "$pyo3_config")"
[ -f "$pyo3_config" ] || printf '%s\n%s\n%s\n%s\n%s\n%s' implementation=CPython version=3.11 \
  target_abi=CPython-abi3-3.11 shared=true build_flags= \
  suppress_build_script_link_lines=false >"$pyo3_config"
PYO3_CONFIG_FILE="$pyo3_config" cargo build --release --quiet --lib --bins --tests \
  -p bumpsurf -p bumpsurf-python --features bumpsurf-python/extension-module
wait "$installing"
python -m pip install --quiet --no-deps .
# unit, integration and doc tests
cargo test --release --quiet
# the Python tests on two processes; a module's expensive shared fixture stays on one
python -m pytest -q -n 2 --dist loadgroup -m "not long" tests/python
