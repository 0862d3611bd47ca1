"""A small Monte-Carlo study of the dynamic phase: random worlds, random encounters.

    python examples/monte_carlo_study.py [--quick] [--out DIR] [--worlds N] [--movers M]

For each of N seeded random static worlds (``bs.random_scenario``) the global path is
planned once. Then M moving obstacles, one per run and cycling through the three kinds,
are placed on a collision course with that path (``bs.place_mover``) and the run is
simulated with the same plan. The table counts, per kind of encounter, the runs that
reached the goal, collided, made a detour, or were reported unavoidable, and the
placements refused: a head-on encounter needs a straight stretch of path with room for
a detour beside it, and ``place_mover`` raises ``bs.ArgumentError`` where there is
none. ``benches/monte_carlo.py`` is the bigger version, with an independent shapely
collision check.

Writes ``runs.csv`` (one row per run) and ``summary.json`` (the table).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from collections import Counter
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Literal

import bumpsurf_rs as bs

ROOT = Path(__file__).resolve().parent.parent

MoverKind = Literal["crossing", "head_on", "overtaking"]
KINDS: tuple[MoverKind, ...] = ("crossing", "head_on", "overtaking")


@dataclass(frozen=True)
class Budget:
    """How many worlds, runs per world, and the GA budget of each world's plan."""

    worlds: int
    movers: int
    population: int
    generations: int


# random_scenario worlds come with the paper's GA budget (250 x 500). Sparse worlds with
# two obstacles need far less; --quick cuts it again, and the number of runs.
FULL = Budget(worlds=12, movers=9, population=100, generations=150)
QUICK = Budget(worlds=5, movers=3, population=60, generations=40)


@dataclass
class Run:
    """One simulated encounter (a row of runs.csv)."""

    world_seed: int
    mover_seed: int
    kind: MoverKind
    outcome: str  # "reached_goal" | "collision" | "timeout" | "no_path"
    collided: bool
    detours: int
    unavoidable: bool
    time_to_goal: float | None
    min_separation: float


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="few small runs (seconds)")
    parser.add_argument(
        "--out",
        type=Path,
        default=ROOT / "examples_out" / "monte_carlo_study",
        help="directory for runs.csv and summary.json (default: %(default)s)",
    )
    parser.add_argument("--worlds", type=int, help="random worlds (default 12, --quick 5)")
    parser.add_argument("--movers", type=int, help="runs per world (default 9, --quick 3)")
    return parser.parse_args(argv)


def study(budget: Budget) -> tuple[list[Run], Counter[str]]:
    """Every run, and the placements refused per kind (plus worlds left unplanned)."""
    planner = {"population": budget.population, "generations": budget.generations}
    runs: list[Run] = []
    refused: Counter[str] = Counter()
    for world_seed in range(budget.worlds):
        # A seeded random world: "sparse" with two obstacles leaves room for encounters.
        # Other kinds: bs.random_kinds(). A longer sensor range gives earlier warnings.
        base = bs.random_scenario("sparse", world_seed, static_count=2).replace(
            {"planner": planner, "robot": {"sensor_range": 7.0}}
        )
        plan = bs.plan(base)
        if not plan.feasible:
            refused["no feasible plan"] += 1
            print(f"world {world_seed}: {plan.status}, skipped ({plan.reason})")
            continue
        before = len(runs)
        for k in range(budget.movers):
            kind = KINDS[k % len(KINDS)]
            mover_seed = 1000 * world_seed + k
            try:
                scenario = bs.place_mover(base, plan, kind, seed=mover_seed)
            except bs.ArgumentError as e:
                if not refused[kind]:  # say why once
                    print(f"world {world_seed}: a {kind} placement refused: {e}")
                refused[kind] += 1
                continue
            r = bs.simulate(scenario, plan)  # the plan is reused: no second GA search
            runs.append(
                Run(
                    world_seed=world_seed,
                    mover_seed=mover_seed,
                    kind=kind,
                    outcome=r.outcome,
                    collided=r.collided,
                    detours=len(r.local_paths),
                    unavoidable=r.unavoidable is not None,
                    time_to_goal=r.time_to_goal,
                    min_separation=r.min_separation,
                )
            )
        mine = runs[before:]
        print(
            f"world {world_seed}: path length {plan.length:.2f}, {len(mine)} runs, "
            f"{sum(r.outcome == 'reached_goal' for r in mine)} reached the goal"
        )
    return runs, refused


def tabulate(runs: list[Run], refused: Counter[str]) -> dict[str, dict[str, int]]:
    """Per kind: runs, reached goal, collisions, runs with a detour, unavoidable, refused."""
    table: dict[str, dict[str, int]] = {}
    for kind in KINDS:
        mine = [r for r in runs if r.kind == kind]
        table[kind] = {
            "runs": len(mine),
            "reached_goal": sum(r.outcome == "reached_goal" for r in mine),
            "collisions": sum(r.collided for r in mine),
            "detours": sum(r.detours > 0 for r in mine),
            "unavoidable": sum(r.unavoidable for r in mine),
            "refused": refused[kind],
        }
    return table


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    budget = QUICK if args.quick else FULL
    if args.worlds is not None:
        budget = replace(budget, worlds=args.worlds)
    if args.movers is not None:
        budget = replace(budget, movers=args.movers)

    runs, refused = study(budget)
    table = tabulate(runs, refused)

    columns = ["runs", "reached_goal", "collisions", "detours", "unavoidable", "refused"]
    print(f"\n{'kind':<12}" + "".join(f"{c:>14}" for c in columns))
    for kind, row in table.items():
        print(f"{kind:<12}" + "".join(f"{row[c]:>14}" for c in columns))
    if refused["no feasible plan"]:
        print(f"{refused['no feasible plan']} world(s) without a feasible plan were skipped")

    with (out / "runs.csv").open("w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=[field.name for field in fields(Run)])
        writer.writeheader()
        writer.writerows(asdict(r) for r in runs)
    summary = {
        "budget": asdict(budget),
        "unplanned_worlds": refused["no feasible plan"],
        "table": table,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(f"{len(runs)} runs written to {out / 'runs.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
