#!/usr/bin/env bash
# Formatting, lints and type checks (run by CI after the tests).
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cargo fmt --check
python scripts/check_sim_layout.py
cargo clippy --all-targets -- -D warnings
cargo clippy --all-targets --features python -- -D warnings
ruff check python tests benches examples scripts
ruff format --check python tests benches examples
python -m mypy --strict python/bumpsurf_rs
python -m mypy --strict examples
python -m mypy.stubtest bumpsurf_rs --allowlist stubtest-allowlist.txt --mypy-config-file pyproject.toml
