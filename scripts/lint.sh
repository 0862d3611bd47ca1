#!/usr/bin/env bash
# Formatting, lints and type checks (run by CI after the tests). Needs the package installed
# (pip install . or scripts/test.sh) with ruff and mypy; the optional extras (plot, study,
# commonroad, ray) may be absent: what their absence leaves unchecked is said, not failed.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cargo fmt --all --check
python scripts/check_sim_layout.py
cargo clippy --workspace --all-targets -- -D warnings
ruff check python tests benches examples scripts
ruff format --check python tests benches examples

# Which optional readers and writers are here. mypy types an absent one as Any (the
# overrides in pyproject.toml); stubtest cannot import a module that needs one, so that
# module is left out of the stub check.
allowlist="$(mktemp)"
trap 'rm -f "$allowlist"' EXIT
cp stubtest-allowlist.txt "$allowlist"
missing() { ! python -c "import $1" 2>/dev/null; }
for extra in "commonroad:commonroad-io:bumpsurf_rs.io's CommonRoad reader" \
  "shapely:shapely:the study's contact judge and the CommonRoad reader" \
  "pyarrow:pyarrow:the study's Parquet store" \
  "tqdm:tqdm:the study's progress bar" \
  "ray:ray:the study's Ray backend" \
  "matplotlib:matplotlib:bumpsurf_rs.plot"; do
  IFS=: read -r module package what <<<"$extra"
  if missing "$module"; then
    echo "lint: $package is not installed: mypy checks $what with its types as Any"
    if [ "$module" = matplotlib ]; then
      echo "lint: and stubtest leaves out bumpsurf_rs.plot, which cannot be imported"
      echo "bumpsurf_rs.plot" >>"$allowlist"
    fi
  fi
done

python -m mypy --strict python/bumpsurf_rs
python -m mypy --strict examples
python -m mypy.stubtest bumpsurf_rs --allowlist "$allowlist" --mypy-config-file pyproject.toml
