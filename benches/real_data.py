"""bumpsurf on real maps and real traffic (the files under data/, docs/real_data.md).

    pip install ".[bench,commonroad]"
    python benches/real_data.py [--den 290] [--streets 100] [--ompl 100] [--ompl-budget 10]
                                [--seed 0] [--traffic replay [reactive]] [--out out/real_data]

1. **MovingAI grids.** On ``den312d`` the first ``--den`` problems in a seeded shuffle (all
   290 by default) and on each street map a seeded sample of ``--streets`` problems
   (100 by default) drawn evenly across its buckets, imported at 1 world unit a cell with
   the project's standard car-like robot (0.5 x 0.25, wheelbase 0.35, steering 0.5 rad:
   turning radius 0.64 cells). Each is planned by the default (extended) planner with its
   default settings; a feasible path is measured again with the tests' shapely oracle
   (``compare_ompl.Judge``). Reported: feasible rate, length over the ``.scen``'s optimal
   8-connected grid length, plan time. ``--ompl`` of the sampled problems of each map
   (every k-th, so across the buckets; all by default) are also given to OMPL's BIT* on a
   Dubins space of
   the same turning radius, the same rectangle, ``--ompl-budget`` seconds
   (``compare_ompl.plan_ompl``), and compared on the problems BIT* solves.
2. **Recorded traffic and pedestrians.** Every CommonRoad file and, on both ETH/UCY files,
   both robot routes (with the walkers' flow and across it) from every 25 s of the
   recording, simulated in both decision modes, with the movers replayed and reacting
   (``--traffic``: the cars as IDM drivers along their recorded paths, the walkers by the
   social force model, docs/method.md §4.6); every contact found again by the shapely
   oracle from the recorded trajectories and told apart by the robot's speed (moving /
   stopped / at t = 0); goal rate and what the decision algorithm did (events by kind).

Writes ``grids.csv``, ``runs.csv`` and ``report.md`` (the tables docs/real_data.md quotes)
to ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests" / "python"))
from compare_ompl import Judge, bspline_poses, plan_ompl  # noqa: E402
from movingai_sample import DATA, STREETS, problems  # noqa: E402
from real_runs import (  # noqa: E402
    COMMONROAD,
    ETHUCY,
    ETHUCY_ROUTES,
    Run,
    ethucy_scenario,
    simulate_checked,
)

ETHUCY_OFFSETS = tuple(float(t) for t in range(0, 326, 25))


def grid_study(args: argparse.Namespace) -> list[dict[str, Any]]:
    rows = []
    sampled = problems(args.seed, args.den, args.streets)
    for name, picked in sampled.items():
        batch = bs.io.from_movingai_batch(DATA / f"{name}.map", DATA / f"{name}.map.scen")
        for n, i in enumerate(picked):
            bucket, optimal, scenario, why = batch[i]
            row: dict[str, Any] = {"map": name, "problem": i, "bucket": bucket, "optimal": optimal}
            if scenario is None:
                row.update(feasible=False, length=math.nan, plan_s=0.0, refused=why)
                rows.append(row)
                continue
            judge = Judge(scenario)
            started = time.perf_counter()
            result = bs.plan(scenario)
            wall = time.perf_counter() - started
            ok = result.status == "exact"
            measured = judge.measure(bspline_poses(np.asarray(result.control_points)), wall)
            row.update(
                feasible=ok and measured.feasible,
                reported=ok,
                length=measured.length if ok else math.nan,
                plan_s=wall,
                control_points=len(result.control_points),
            )
            every = max(1, math.ceil(len(picked) / max(args.ompl, 1)))
            if args.ompl > 0 and n % every == 0:
                bit = plan_ompl(scenario, judge, "BIT*", args.ompl_budget, 1)
                row.update(bit_feasible=bit.feasible, bit_length=bit.length, bit_s=bit.wall_s)
            rows.append(row)
            verdict = "feasible" if row["feasible"] else "no path"
            print(
                f"{name:13s} {i:5d} bucket {bucket:3d} {verdict:8s} "
                f"length/optimal {row['length'] / optimal if optimal else math.nan:.3f} "
                f"{wall:6.2f} s K {row.get('control_points')}"
                + (
                    f"  BIT* {'ok' if row['bit_feasible'] else 'no'}"
                    if "bit_feasible" in row
                    else ""
                ),
                flush=True,
            )
    return rows


#: the reactive behaviour of each source's movers (docs/method.md §4.6)
REACTIVE = {"commonroad": "idm", "ethucy": "social_force"}


def run_study(traffic: list[str]) -> list[Run]:
    """Every run, for each of ``traffic`` (``replay``, ``reactive``: the recorded cars as
    IDM drivers along their recorded paths, the walkers by the social force model)."""
    runs = []
    for kind in traffic:
        cars = "replay" if kind == "replay" else REACTIVE["commonroad"]
        walkers = "replay" if kind == "replay" else REACTIVE["ethucy"]
        for path in COMMONROAD:
            scenario = bs.io.from_commonroad(path)
            for mode in ("paper", "path_aware"):
                runs.append(simulate_checked(scenario, path.stem, mode, cars))
                print(summary(runs[-1]), flush=True)
        for name in ETHUCY:
            for route in ETHUCY_ROUTES[name]:
                for offset in ETHUCY_OFFSETS:
                    scenario = ethucy_scenario(name, route, offset)
                    label = f"{name} {route} {offset:.0f}s"
                    for mode in ("paper", "path_aware"):
                        runs.append(simulate_checked(scenario, label, mode, walkers))
                        print(summary(runs[-1]), flush=True)
    return runs


def summary(r: Run) -> str:
    return (
        f"{r.label:32s} {r.mode:10s} {r.behaviour:12s} {r.outcome:13s} moving {r.contacts_moving} "
        f"(appeared too late {len(r.appeared_too_late)}) "
        f"stopped {len(r.contacts_stopped)} (appeared too late {len(r.stopped_appeared_too_late)}) "
        f"at-start {len(r.contacts_at_start)} "
        f"unavoidable {'yes' if r.unavoidable else 'no'}"
    )


def median(values: list[float]) -> float:
    return statistics.median(values) if values else math.nan


def grid_table(rows: list[dict[str, Any]]) -> str:
    out = [
        "| map | problems | feasible | length / optimal grid length: median (p10, p90) "
        "| plan time: median (p90) | BIT* solved | bumpsurf feasible where BIT* solved "
        "| length bumpsurf / BIT* (median) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in ["den312d", *STREETS]:
        mine = [r for r in rows if r["map"] == name]
        if not mine:
            continue
        ratios = [r["length"] / r["optimal"] for r in mine if r["feasible"] and r["optimal"] > 0]
        times = [r["plan_s"] for r in mine if "reported" in r]
        with_bit = [r for r in mine if "bit_feasible" in r]
        solved = [r for r in with_bit if r["bit_feasible"]]
        both = [r for r in solved if r["feasible"]]
        vs = [r["length"] / r["bit_length"] for r in both]
        q = lambda v, p: float(np.percentile(v, p)) if v else math.nan  # noqa: E731
        out.append(
            f"| {name} | {len(mine)} | {sum(r['feasible'] for r in mine)} "
            f"({100 * sum(r['feasible'] for r in mine) / len(mine):.0f}%) | "
            f"{median(ratios):.3f} ({q(ratios, 10):.3f}, {q(ratios, 90):.3f}) | "
            f"{median(times):.2f} s ({q(times, 90):.2f} s) | {len(solved)} of {len(with_bit)} | "
            f"{len(both)} of {len(solved)} | {median(vs):.3f} |"
        )
    return "\n".join(out)


def run_table(runs: list[Run]) -> str:
    out = [
        "| runs | mode | movers | simulated to the end | goal reached | contact while moving "
        "| of which the mover appeared too late to stop | while stopped "
        "| of which a reacting mover appeared too late to stop itself | at t = 0 "
        "| flagged unavoidable | events (most frequent) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    groups: dict[tuple[str, str, str], list[Run]] = {}
    for r in runs:
        key = r.label.split()[0]
        groups.setdefault((key, r.mode, r.behaviour), []).append(r)
    for (key, mode, behaviour), rs in groups.items():
        events: Counter[str] = Counter()
        for r in rs:
            events.update(r.events)
        top = ", ".join(f"{k} {v}" for k, v in events.most_common(5))
        ended = sum(r.outcome in ("reached_goal", "collision", "timeout") for r in rs)
        counts = [
            ended,
            sum(r.reached_goal for r in rs),
            sum(bool(r.contacts_moving) for r in rs),
            sum(bool(r.appeared_too_late) for r in rs),
            sum(bool(r.contacts_stopped) for r in rs),
            sum(bool(r.stopped_appeared_too_late) for r in rs),
            sum(bool(r.contacts_at_start) for r in rs),
            sum(r.unavoidable is not None for r in rs),
        ]
        cells = " | ".join(str(c) for c in counts)
        out.append(f"| {key} ({len(rs)}) | {mode} | {behaviour} | {cells} | {top} |")
    return "\n".join(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--den", type=int, default=290, help="den312d problems")
    parser.add_argument("--streets", type=int, default=100, help="problems per street map")
    parser.add_argument("--ompl", type=int, default=290, help="problems per map also for BIT*")
    parser.add_argument("--ompl-budget", type=float, default=10.0, help="BIT* seconds")
    parser.add_argument("--seed", type=int, default=0, help="the sample's seed")
    parser.add_argument("--skip-grids", action="store_true", help="only the simulated runs")
    parser.add_argument("--skip-runs", action="store_true", help="only the grid problems")
    parser.add_argument(
        "--traffic",
        nargs="+",
        choices=("replay", "reactive"),
        default=["replay"],
        help="the movers replayed (the default), reacting (IDM cars, social force walkers), "
        "or both",
    )
    parser.add_argument("--out", type=Path, default=Path("out/real_data"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    report = []
    if not args.skip_grids:
        rows = grid_study(args)
        with open(args.out / "grids.csv", "w", newline="") as f:
            keys = sorted({k for r in rows for k in r})
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
        report += ["## MovingAI grids", "", grid_table(rows), ""]
    if not args.skip_runs:
        runs = run_study(args.traffic)
        with open(args.out / "runs.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(
                [
                    "label",
                    "mode",
                    "movers",
                    "outcome",
                    "moving",
                    "stopped",
                    "at_start",
                    "unavoidable",
                ]
            )
            for r in runs:
                w.writerow(
                    [
                        r.label,
                        r.mode,
                        r.behaviour,
                        r.outcome,
                        r.contacts_moving,
                        r.contacts_stopped,
                        r.contacts_at_start,
                        r.unavoidable or "",
                    ]
                )
        moving = [summary(r) for r in runs if r.contacts_moving]
        report += ["## Recorded traffic and pedestrians", "", run_table(runs), ""]
        report += ["Runs with a contact while moving:", ""] + [f"- {m}" for m in moving] + [""]
    text = "\n".join(report)
    (args.out / "report.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
