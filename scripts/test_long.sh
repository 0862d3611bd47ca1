#!/usr/bin/env bash
# The guarantees checked at full size, after scripts/test.sh has installed the package:
# each benchmark run once as a test, and the Python tests marked `long` (a study's worth
# of trials, the largest inputs, the default planner's replans, the study on Ray), which
# scripts/test.sh leaves out to stay within minutes. CI runs both (docs/testing.md,
# "Running the suite").
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/env.sh"
python -m pip install --quiet -r <(python scripts/requirements.py ray)
cargo test --release --benches --quiet
python -m pytest -q -n 2 --dist loadgroup -m long tests/python
