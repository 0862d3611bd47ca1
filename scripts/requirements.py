"""Prints the requirements of the package and of the extras named, one per line, from
``pyproject.toml``: what ``pip install ".[EXTRA]"`` would fetch, without building the
package, so that the test scripts can install them while cargo compiles.

    python scripts/requirements.py EXTRA... | python -m pip install -r /dev/stdin
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path


def requirements(extras: list[str]) -> list[str]:
    project = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())["project"]
    optional = project["optional-dependencies"]
    unknown = [e for e in extras if e not in optional]
    if unknown:
        raise SystemExit(f"requirements.py: no extra {unknown[0]!r} (have {', '.join(optional)})")
    return list(project["dependencies"]) + [r for e in extras for r in optional[e]]


if __name__ == "__main__":
    print("\n".join(requirements(sys.argv[1:])))
