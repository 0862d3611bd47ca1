"""The ``bumpsurf`` command that ``pip install`` puts on PATH: the Rust command line.

It is the same program as the standalone binary (``cargo build --release`` gives
``target/release/bumpsurf``): the same subcommands, the same text, the same exit codes
(0 success, 1 a run that did not succeed, 2 bad input with one line on stderr). One
subcommand the binary cannot run is run here: ``import commonroad``, whose reader
(commonroad-io) is a Python package.
``python -m bumpsurf_rs`` is this command plus the subcommands that draw pictures.
"""

from __future__ import annotations

import signal
import sys

from bumpsurf_rs._bumpsurf_rs import cli_main

__all__ = ["main", "run"]


def run(argv: list[str], prog: str = "bumpsurf") -> int:
    """Runs the command line ``argv`` (without the program name) in this process and
    returns its exit code; Ctrl-C stops it within milliseconds (a plan between scored
    pieces, a simulation between steps) and raises ``KeyboardInterrupt``."""
    if argv[:2] == ["import", "commonroad"]:
        from bumpsurf_rs.__main__ import import_commonroad

        return import_commonroad(argv[2:], prog=prog)
    sys.stdout.flush()  # the core writes to the same stdout, unbuffered by Python
    return cli_main(argv, prog=prog)


def main() -> int:
    """The console script: ``bumpsurf ARGS...``. Ctrl-C ends it at once, as it ends the
    binary."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    return run(sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
