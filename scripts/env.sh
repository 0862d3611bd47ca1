# Sourced by the other scripts: enter the project's virtual environment, creating it
# (with pip up to date) on first use. An already active environment is used as it is.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${VIRTUAL_ENV:-}" ]; then
  if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --upgrade pip
  fi
  # shellcheck disable=SC1091
  . .venv/bin/activate
fi
