"""``python -m bumpsurf_rs``: the ``bumpsurf`` command line (:mod:`bumpsurf_rs.cli`), the
same subcommands and text under this program name.

    python -m bumpsurf_rs --help
    python -m bumpsurf_rs demo [--out demo] [--seed N]
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

import bumpsurf_rs as bs
from bumpsurf_rs import cli

PROG = "python -m bumpsurf_rs"

__all__ = ["PROG", "demo", "main"]


def demo(out: Path, seed: int = bs.DEMO_SEED) -> int:
    """``demo --out OUT --seed SEED``: the paper's experiment, its report, files and
    pictures; returns the exit code."""
    return main(["demo", "--out", str(out), "--seed", str(seed)])


def main(argv: list[str] | None = None) -> int:
    """Runs ``python -m bumpsurf_rs ARGS...``; returns the exit code (130, with one line
    on stderr, when Ctrl-C stopped it)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        return cli.run(argv, prog=PROG)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    sys.exit(main())
