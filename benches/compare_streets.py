"""The street-map sample of ``benches/real_data.py`` planned by two builds of the
``bumpsurf`` binary, problem by problem, back to back (``benches/compare_revisions.sh``
runs it against an earlier revision):

    python benches/compare_streets.py OLD_BIN NEW_BIN [--streets 100] [--seed 0]

Each sampled problem of each street map is imported by each binary (``bumpsurf import
movingai``, the standard robot: a scenario file carries its build's fields) and planned by
it with its default settings.
Per map and build: how many plans end ``exact``, and the median and 90th percentile of
the plan time each binary reports; and the ratios old / new. Exit 0 whatever the figures:
they are for reading.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from movingai_sample import DATA, STREETS, problems  # noqa: E402

SECONDS = re.compile(r" in ([0-9.]+) s")


def plan(binary: str, scenario: Path) -> tuple[bool, float]:
    """Whether `binary` plans `scenario` exactly, and the plan time it reports (s)."""
    done = subprocess.run(
        [binary, "plan", str(scenario), "--quiet"], capture_output=True, text=True, check=False
    )
    line = done.stdout.strip().splitlines()[0] if done.stdout.strip() else ""
    found = SECONDS.search(line)
    return line.startswith("exact"), float(found.group(1)) if found else float("nan")


def imported_and_planned(
    build: tuple[str, str], name: str, i: int, work: str
) -> tuple[bool, float] | None:
    """Problem `i` of street map `name` imported and planned by the binary of `build`
    (its path and its label; see `plan`); `None` where its importer refuses it."""
    binary, label = build
    scenario = Path(work) / f"{name}_{i}_{label}.json"
    imported = subprocess.run(
        [
            binary,
            "import",
            "movingai",
            str(DATA / f"{name}.map"),
            "--scen",
            str(DATA / f"{name}.map.scen"),
            "--problem",
            str(i),
            "-o",
            str(scenario),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    return plan(binary, scenario) if imported.returncode == 0 else None


def p90(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(0.9 * len(ordered)))]


def main() -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--streets", type=int, default=100, help="problems per street map")
    parser.add_argument("--seed", type=int, default=0, help="the sample's seed")
    args = parser.parse_args()
    sampled = problems(args.seed, 0, args.streets)
    print(
        "| map | problems | exact old / new | median s old / new | p90 s old / new"
        " | ratio median / p90 |"
    )
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        for name in STREETS:
            runs: dict[str, list[tuple[bool, float]]] = {"old": [], "new": []}
            for i in sampled[name]:
                # each build imports for itself: a scenario file has its build's fields
                planned = [imported_and_planned((getattr(args, b), b), name, i, work) for b in runs]
                if None not in planned:  # else refused: the robot does not fit at an end
                    for build, result in zip(runs, planned, strict=True):
                        assert result is not None
                        runs[build].append(result)
            exact = {b: sum(ok for ok, _ in r) for b, r in runs.items()}
            times = {b: [t for _, t in r] for b, r in runs.items()}
            med = {b: statistics.median(t) for b, t in times.items()}
            top = {b: p90(t) for b, t in times.items()}
            print(
                f"| {name} | {len(runs['new'])} | {exact['old']} / {exact['new']} "
                f"| {med['old']:.3f} / {med['new']:.3f} | {top['old']:.3f} / {top['new']:.3f} "
                f"| {med['old'] / med['new']:.2f}x / {top['old'] / top['new']:.2f}x |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
