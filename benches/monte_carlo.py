"""Monte-Carlo study of the dynamic phase: random encounters on planned paths.

    python benches/monte_carlo.py [--worlds N] [--per-world M]

For each of N random sparse worlds the global path is planned once; then M moving
obstacles, one per run, are placed to conflict with it (crossing at random angles and
arrival offsets, head-on, overtaking) and the run is simulated. Collisions are counted by
an independent shapely check of the output trajectory against obstacle positions
recomputed from the scenario (tests/python/test_sim.py), and by the simulator itself.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import bumpsurf_rs as bs

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
from test_sim import shapely_collisions  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--worlds", type=int, default=16)
    parser.add_argument("--per-world", type=int, default=21)
    args = parser.parse_args()
    outcomes: Counter[str] = Counter()
    collisions: Counter[str] = Counter()
    runs: Counter[str] = Counter()
    refused: Counter[str] = Counter()
    for world_seed in range(args.worlds):
        # the default (extended) planner, as in the test (tests/python/test_sim.py)
        base = bs.random_scenario("sparse", world_seed, static_count=2).replace(
            {
                "planner": {"population": 80, "generations": 60},
                "robot": {"sensor_range": 7.0},
            }
        )
        plan = bs.plan(base)
        if not plan.feasible:
            continue
        for k in range(args.per_world):
            kind = ("crossing", "head_on", "overtaking")[k % 3]
            try:
                s = bs.place_mover(base, plan, kind, seed=1000 * world_seed + k)
            except bs.ArgumentError:
                refused[kind] += 1  # no room for an avoidable head-on encounter
                continue
            r = bs.simulate(s, plan=plan)
            runs[kind] += 1
            outcomes[r.outcome] += 1
            if shapely_collisions(s, r) or r.collided:
                collisions[kind] += 1
    total = sum(runs.values())
    print(f"{total} runs: {dict(outcomes)}")
    for kind, n in runs.items():
        print(
            f"  {kind:<10} {n:4d} runs, {collisions[kind]:3d} with a collision (shapely), "
            f"{refused[kind]} placements refused"
        )


if __name__ == "__main__":
    main()
