"""Safety study of the dynamic phase: several movers at once, in every open world kind.

    python benches/safety_study.py [--worlds N] [--trials M] [--workers W]

For N random worlds of each open kind (sparse, cluttered, non-convex, non-square) the
global path is planned once; then M trials each place 2 to 4 movers of mixed kinds on it
(crossing, head-on from any stretch, overtaking, from behind up to twice the robot's
speed, slow ahead, stationary from t0 > 0; tests/python/encounters.py, the generator the
tests use) and simulate the run. Contacts are found by shapely on the trajectory, with the
movers' positions recomputed from the scenario, and told apart by the robot's speed then;
for every contact, whether the `unavoidable` flag was raised before it, and whether a
replay of simple motions (bumpsurf_rs.study.escapes) finds an escape, knowing the movers
the robot had sensed by then, or in hindsight, knowing every mover from the first sensing
of the one that hit. Prints one markdown table by world kind and one by mover kind (a run
counts for every kind it holds), with the wall time.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter, defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
import bumpsurf_rs as bs  # noqa: E402
from bumpsurf_rs.study.escapes import escape_existed, flagged_before  # noqa: E402
from encounters import MOVER_KINDS, WORLD_KINDS, add_movers, base_world, judge  # noqa: E402


def world_trials(job: tuple[str, int, int]) -> list[tuple[str, list[str], Counter[str]]]:
    """Every trial of one world: (world kind, mover kinds, counts) per run."""
    kind, world_seed, trials = job
    base, plan = base_world(kind, world_seed)
    if not plan.feasible:
        return []
    rows = []
    for trial in range(trials):
        scenario, kinds = add_movers(base, plan, 1000 * world_seed + trial)
        run = bs.simulate(scenario, plan=plan)
        judged = judge(scenario, run, kinds)
        counts: Counter[str] = Counter(runs=1)
        counts["moving"] += bool(judged.contacts_moving)
        standing = bool(judged.contacts_standing) and not judged.contacts_moving
        counts["standing"] += standing
        contacts = sorted(judged.contacts_moving + judged.contacts_standing)
        if contacts:
            t, j = contacts[0]
            counts["flagged"] += flagged_before(run, t)
            counts["escapable"] += escape_existed(scenario, plan, run, j, since="last_news")
            counts["hindsight"] += escape_existed(scenario, plan, run, j)
        counts["goal"] += judged.reached_goal
        counts["timeout"] += run.outcome == "timeout"
        rows.append((kind, kinds, counts))
    return rows


def table(title: str, groups: dict[str, Counter[str]]) -> str:
    lines = [
        f"| {title} | runs | contact while moving | contact while standing "
        "| flagged unavoidable before | escape existed (known movers) "
        "| escape existed (hindsight) | goal reached | timeout |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, c in groups.items():
        n = max(c["runs"], 1)
        lines.append(
            f"| {name} | {c['runs']} | {c['moving']} | {c['standing']} | {c['flagged']} "
            f"| {c['escapable']} | {c['hindsight']} "
            f"| {c['goal']} ({100 * c['goal'] / n:.1f}%) | {c['timeout']} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--worlds", type=int, default=55, help="worlds per kind")
    parser.add_argument("--trials", type=int, default=10, help="trials per world")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    jobs = [
        (kind, 100 * k + w, args.trials)
        for k, kind in enumerate(WORLD_KINDS)
        for w in range(args.worlds)
    ]
    started = time.perf_counter()
    by_world: dict[str, Counter[str]] = defaultdict(Counter)
    by_mover: dict[str, Counter[str]] = defaultdict(Counter)
    total: Counter[str] = Counter()
    with ProcessPoolExecutor(args.workers) as pool:
        for rows in pool.map(world_trials, jobs):
            for kind, kinds, counts in rows:
                by_world[kind].update(counts)
                total.update(counts)
                for mover in set(kinds):
                    by_mover[mover].update(counts)
    elapsed = time.perf_counter() - started
    by_world["all"] = total
    print(table("world", dict(by_world)))
    print()
    print(table("with a mover", {k: by_mover[k] for k in MOVER_KINDS if k in by_mover}))
    print()
    print(f"{total['runs']} runs in {elapsed:.0f} s with {args.workers} workers")


if __name__ == "__main__":
    main()
