"""``python -m bumpsurf_rs study SPEC --out DIR``: run a study from the command line."""

from __future__ import annotations

import sys
from pathlib import Path

import bumpsurf_rs as bs
from bumpsurf_rs._usage import OneLineParser

__all__ = ["HELP", "main"]

HELP = (
    "Run a study (a TOML or JSON spec of random encounters × a parameter grid) into a "
    "folder: trials.parquet and summary.md, resumable"
)


def main(argv: list[str], prog: str = "python -m bumpsurf_rs") -> int:
    """Runs ``study ARGS...``; returns the exit code (0 done, 2 bad input)."""
    parser = OneLineParser(prog=f"{prog} study", description=HELP)
    parser.add_argument("spec", type=Path, help="The study spec (TOML, or JSON by its suffix).")
    parser.add_argument("--out", type=Path, required=True, help="The study's folder.")
    parser.add_argument("--limit", type=int, help="Run only the first N trials.")
    parser.add_argument("--ray", action="store_true", help="Run on Ray, started here.")
    parser.add_argument("--address", help="Run on the Ray cluster at ADDR (implies --ray).")
    parser.add_argument(
        "--workers", type=int, help="Worker processes (Ray CPUs); default: every core."
    )
    parser.add_argument(
        "--chunk-size", type=int, help="Trials per task; default: one world's trials."
    )
    parser.add_argument("--quiet", action="store_true", help="No progress bar, no summary.")
    args = parser.parse_args(argv)
    try:
        import pyarrow  # noqa: F401

        from bumpsurf_rs.study.run import run_study
    except ImportError:
        print(f"{prog}: a study needs pyarrow (pip install 'bumpsurf_rs[study]')", file=sys.stderr)
        return 2
    try:
        result = run_study(
            args.spec,
            args.out,
            limit=args.limit,
            backend="ray" if args.ray or args.address else "local",
            workers=args.workers,
            address=args.address,
            chunk_size=args.chunk_size,
            progress=not args.quiet,
        )
    except bs.BumpsurfError as e:
        print(f"{prog}: {e}".replace("\n", " "), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; run the same command again to resume", file=sys.stderr)
        return 130
    if not args.quiet:
        print(result.text, end="")
        print(f"wrote {args.out / 'trials.parquet'} and {args.out / 'summary.md'}")
    return 0
