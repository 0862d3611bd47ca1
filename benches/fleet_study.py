"""The fleet study: random fleets of 2-8 robots in the random world kinds, each robot
deciding alone, beside the same fleet planned together (docs/fleet.md).

    python benches/fleet_study.py [--trials 2000] [--workers 2] [--out out/fleet_study]
    python benches/fleet_study.py --first 1000 --trials 1000 --out out/fleet_study_b
    python benches/fleet_study.py --only 27 104 --out out/fleet_study_again
    python benches/fleet_study.py --report out/fleet_study [out/fleet_study_b ...]

Trial ``k`` is the fleet ``bumpsurf_rs.study.fleets.random_fleet(kind, 5000 + k, n,
scale, movers)`` with ``kind`` the ``k % 6``-th random world kind, ``n = 2 + k % 7``
robots, the study's robot (``scale`` 1) or one 1.6 times larger (every other block of 6
trials) and 0, 1 or 2 movers placed as the random scenarios place them (by blocks of 12).
A trial where no ``n`` robots fit (``random_fleet`` refuses) is skipped, by that rule.

Each trial runs ``bumpsurf_rs.simulate_fleet`` (every robot deciding alone; a standoff
is broken by planning the robots in it together from where they stand, and a deadlock
named where that finds no schedule, with why); the same fleet is planned together
(``bumpsurf_rs.plan_fleet``) from its starts where the run ended in a deadlock (would
planning together from the start have solved it?) and in every tenth trial (to compare the two
modes' makespans); shapely judges the run
(``bumpsurf_rs.study.fleets.judge_fleet_run``): contacts between two robots while one
moves or while both stand, other contacts, and those of them not flagged ``unavoidable``
before they happened. Writes ``trials.csv`` (one row per trial, as they finish) and
``report.md`` (the table docs/fleet.md quotes) to ``--out``; ``--first`` starts at
another trial, so that several runs share the trials, ``--only`` runs the trials named,
and ``--report`` tables the ``trials.csv`` of every directory given (a trial found in
several counts once, as the last directory has it: a trial run again replaces its row).
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
from bumpsurf_rs.study.fleet_trials import run_metrics
from bumpsurf_rs.study.fleets import random_fleet

FIELDS = [
    "trial",
    "kind",
    "seed",
    "robots",
    "scale",
    "movers",
    "at_goal",
    "no_path",
    "collided",
    "robot_contacts_moving",
    "robot_contacts_standing",
    "other_contacts",
    "unflagged",
    "deadlock",
    "deadlock_why",
    "standoffs",
    "alone_makespan",
    "alone_flowtime",
    "alone_s",
    "together_solved",
    "together_makespan",
    "together_flowtime",
    "together_s",
]


def trial_fleet(k: int) -> tuple[dict[str, Any], bs.Fleet] | None:
    """Trial `k`'s settings and fleet (see the module's note); `None` where it is skipped."""
    kinds = bs.random_kinds()
    kind = kinds[k % len(kinds)]
    n = 2 + k % 7
    scale = 1.0 if (k // len(kinds)) % 2 == 0 else 1.6
    movers = (k // (2 * len(kinds))) % 3
    seed = 5000 + k
    settings = {"trial": k, "kind": kind, "seed": seed, "robots": n, "scale": scale}
    try:
        fleet = random_fleet(kind, seed, n, scale, movers)
    except ValueError:
        return None
    return {**settings, "movers": movers}, fleet


def run_trial(k: int) -> dict[str, Any] | None:
    made = trial_fleet(k)
    if made is None:
        return None
    row, fleet = made
    started = time.perf_counter()
    run = bs.simulate_fleet(fleet)
    alone_s = time.perf_counter() - started
    metrics = run_metrics(fleet, run)
    together: bs.FleetPlan | None = None
    together_s = None
    if run.deadlock is not None or k % 10 == 0:
        started = time.perf_counter()
        together = bs.plan_fleet(fleet)
        together_s = round(time.perf_counter() - started, 3)
    return {
        **row,
        **{f: metrics[f] for f in FIELDS if f in metrics and f not in ("makespan", "flowtime")},
        "alone_makespan": run.makespan,
        "alone_flowtime": run.flowtime,
        "alone_s": round(alone_s, 3),
        "together_solved": together.solved if together else None,
        "together_makespan": together.makespan if together else None,
        "together_flowtime": together.flowtime if together else None,
        "together_s": together_s,
    }


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def report(rows: list[dict[str, str]]) -> str:
    """The study's table: per fleet size, trials, robots at their goals, the contacts and
    deadlocks, and how the two modes compare where both get every robot there."""
    yes = {"True", "true", "1"}

    def num(r: dict[str, str], k: str) -> float:
        return float(r[k]) if r[k] not in ("", "None") else float("nan")

    def med(values: list[float]) -> str:
        values = [v for v in values if v == v]
        return f"{statistics.median(values):.1f}" if values else "-"

    lines = [
        f"{len(rows)} trials (`python benches/fleet_study.py`).",
        "",
        "| robots | trials | robots at goal | no path | robot-robot contacts (moving / standing)"
        " | other contacts (unflagged) | runs with a standoff broken | deadlocks"
        " | deadlocks where planned together solves"
        " | planned together solves (of those planned) | makespan alone / together"
        " (median, both solved)"
        " | run alone s (median) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for n in sorted({int(r["robots"]) for r in rows}) + [0]:
        group = [r for r in rows if n == 0 or int(r["robots"]) == n]
        robots = sum(int(r["robots"]) for r in group)
        at_goal = sum(int(r["at_goal"]) for r in group)
        both = [
            r
            for r in group
            if r["together_solved"] in yes and int(r["at_goal"]) == int(r["robots"])
        ]
        dead = [r for r in group if r["deadlock"] in yes]
        lines.append(
            f"| {n if n else 'all'} | {len(group)} | {at_goal}/{robots} "
            f"({100.0 * at_goal / max(robots, 1):.0f}%) "
            f"| {sum(int(r['no_path']) for r in group)} "
            f"| {sum(int(r['robot_contacts_moving']) for r in group)} / "
            f"{sum(int(r['robot_contacts_standing']) for r in group)} "
            f"| {sum(int(r['other_contacts']) for r in group)} "
            f"({sum(int(r['unflagged']) for r in group)}) "
            f"| {sum(int(r.get('standoffs') or 0) > 0 for r in group)} "
            f"| {len(dead)} | {sum(r['together_solved'] in yes for r in dead)} "
            f"| {sum(r['together_solved'] in yes for r in group)} "
            f"({sum(r['together_solved'] not in ('', 'None') for r in group)}) "
            f"| {med([num(r, 'alone_makespan') for r in both])} / "
            f"{med([num(r, 'together_makespan') for r in both])} "
            f"| {med([num(r, 'alone_s') for r in group])} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--trials", type=int, default=2000, help="how many trials")
    parser.add_argument("--first", type=int, default=0, help="the first trial's id")
    parser.add_argument("--only", type=int, nargs="+", help="run these trials instead")
    parser.add_argument("--workers", type=int, default=2, help="trials at once")
    parser.add_argument("--out", type=Path, default=Path("out/fleet_study"))
    parser.add_argument(
        "--report", type=Path, nargs="+", help="write report.md from DIR/trials.csv (each DIR)"
    )
    args = parser.parse_args(argv)
    if args.report is not None:
        latest = {row["trial"]: row for d in args.report for row in read_rows(d / "trials.csv")}
        text = report(sorted(latest.values(), key=lambda row: int(row["trial"])))
        (args.report[0] / "report.md").write_text(text)
        print(text)
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    csv_path = args.out / "trials.csv"
    with csv_path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS)
        writer.writeheader()
        with mp.get_context("spawn").Pool(args.workers) as pool:
            trials = args.only or range(args.first, args.first + args.trials)
            for row in pool.imap_unordered(run_trial, trials):
                if row is not None:
                    writer.writerow(row)
                    f.flush()
    text = report(read_rows(csv_path))
    (args.out / "report.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
