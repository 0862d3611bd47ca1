"""Python-side benchmarks: medians and ratios measured in one run.

    python benches/bench.py [--quick]

- the paper's configuration on paper_like.json (population 250, 500 generations), random
  (paper) and seeded start, 1 and 2 threads, over 5 seeds: median time, speed-up,
  evaluations per second, feasible count;
- the random batch of the tests (50 worlds, population 100, 150 generations): feasible
  rate and median planning time;
- World.clearance on 10^5 poses from Python: time per pose;
- assess from Python, one obstacle and a batch of 100;
- simulate of the example encounters, planning included;
- the demo: building the paper's experiment (planning, placing and trying the movers),
  its simulation, and every picture;
- scaling: plan time (paper configuration) against the number of static obstacles (10,
  100, 1,000 convex octagons, the world grown to keep 0.1 obstacles per unit area, start
  and goal the same 11.3 apart) and against their vertex count (10 polygons of 100 and
  10,000 vertices), the world's build and the search apart, as a markdown table.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import bumpsurf_rs as bs
import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def paper_configuration(seeds: list[int]) -> None:
    base = bs.Scenario.load(ROOT / "scenarios" / "paper_like.json")
    print("plan, paper_like.json, population 250, 500 generations")
    for init in ("random", "seeded"):
        medians = {}
        for threads in (1, 2):
            times, evals, feasible = [], [], 0
            for seed in seeds:
                s = base.replace({"planner": {"init": init, "threads": threads, "seed": seed}})
                r = bs.plan(s)
                times.append(r.elapsed_s)
                evals.append(r.evaluations / r.elapsed_s)
                feasible += r.feasible
            medians[threads] = statistics.median(times)
            print(
                f"  init={init:<6} threads={threads}: median {medians[threads]:.3f} s, "
                f"{statistics.median(evals):,.0f} evaluations/s, feasible {feasible}/{len(seeds)}"
            )
        print(f"  init={init:<6} speed-up 1 -> 2 threads: {medians[1] / medians[2]:.2f}x")


def random_batch(count: int) -> None:
    kinds = bs.random_kinds()
    times, feasible = [], 0
    for seed in range(count):
        s = bs.random_scenario(kinds[seed % len(kinds)], seed)
        r = bs.plan(s.replace({"planner": {"population": 100, "generations": 150}}))
        times.append(r.elapsed_s)
        feasible += r.feasible
    print(
        f"random batch ({count} worlds, population 100, 150 generations): "
        f"feasible {feasible}/{count}, median {statistics.median(times):.3f} s"
    )


def clearance_from_python() -> None:
    world = bs.World(bs.Scenario.load(ROOT / "scenarios" / "paper_like.json"))
    rng = np.random.default_rng(0)
    poses = np.c_[rng.uniform(0, 10, size=(100_000, 2)), rng.uniform(-np.pi, np.pi, 100_000)]
    runs = []
    for _ in range(5):
        t = time.perf_counter()
        world.clearance(poses)
        runs.append(time.perf_counter() - t)
    print(
        f"World.clearance from Python: {statistics.median(runs) / len(poses) * 1e9:.0f} ns per pose"
    )


def decision_from_python() -> None:
    s = bs.Scenario.load(ROOT / "scenarios" / "crossing.json")
    robot = (0.0, 0.0, 0.0, 1.0)
    obstacle = (6.0, -10.0, 1.5707963, 1.4)
    rng = np.random.default_rng(1)
    many = np.c_[
        rng.uniform(-8, 8, (100, 2)), rng.uniform(-np.pi, np.pi, 100), rng.uniform(0, 2, 100)
    ]
    single, batch = [], []
    for _ in range(7):
        t = time.perf_counter()
        for _ in range(10_000):
            bs.assess(s, robot, obstacle)
        single.append((time.perf_counter() - t) / 10_000)
        t = time.perf_counter()
        for _ in range(1_000):
            bs.assess_many(s, robot, many)
        batch.append((time.perf_counter() - t) / 1_000)
    print(f"assess from Python: {statistics.median(single) * 1e6:.2f} us per call")
    print(f"assess_many, 100 obstacles: {statistics.median(batch) * 1e6:.1f} us per call")


def simulations() -> None:
    for name in ("crossing", "head_on", "paper_like"):
        s = bs.Scenario.load(ROOT / "scenarios" / f"{name}.json")
        runs = [bs.simulate(s).elapsed_s for _ in range(3)]
        print(f"simulate {name}: median {statistics.median(runs):.3f} s (planning included)")


def demo() -> None:
    import contextlib
    import io
    import tempfile

    from bumpsurf_rs.__main__ import demo as run_demo

    build, whole = [], []
    for _ in range(3):
        started = time.perf_counter()
        bs.paper_experiment()
        build.append(time.perf_counter() - started)
        with tempfile.TemporaryDirectory() as out, contextlib.redirect_stdout(io.StringIO()):
            started = time.perf_counter()
            run_demo(Path(out), bs.DEMO_SEED)
            whole.append(time.perf_counter() - started)
    print(
        f"paper_experiment (plan, place, try the movers): median {statistics.median(build):.2f} s"
    )
    print(f"demo, every file and picture: median {statistics.median(whole):.2f} s")


def scaling_world(count: int, vertices: int, seed: int = 0) -> bs.Scenario:
    """``count`` convex polygons of ``vertices`` vertices (radius 0.45) on a jittered grid
    at 0.1 per unit area, none near the start or the goal, which sit 8 apart in x and y
    around the centre whatever the world's size."""
    side = 10.0 * (count / 10) ** 0.5
    cells = round(count**0.5)
    cell = side / cells
    centre = side / 2
    start, goal = np.array([centre - 4, centre - 4]), np.array([centre + 4, centre + 4])
    rng = np.random.default_rng(seed)
    angles = np.linspace(0.0, 2 * np.pi, vertices, endpoint=False)
    obstacles = []
    for i in range(cells):
        for j in range(cells):
            c = (np.array([i, j]) + 0.5 + rng.uniform(-0.25, 0.25, 2)) * cell
            if min(np.linalg.norm(c - start), np.linalg.norm(c - goal)) < 1.2:
                continue
            turn = rng.uniform(0, 2 * np.pi)
            ring = np.c_[np.cos(angles + turn), np.sin(angles + turn)] * 0.45 + c
            obstacles.append({"polygon": ring.tolist()})
    base = bs.Scenario.load(ROOT / "scenarios" / "paper_like.json")
    return base.replace(
        {
            "world": {"xmin": 0.0, "ymin": 0.0, "xmax": side, "ymax": side},
            "start": {"x": start[0], "y": start[1], "theta": np.pi / 4},
            "goal": {"x": goal[0], "y": goal[1], "theta": np.pi / 4},
            "static_obstacles": obstacles,
            "moving_obstacles": [],
        }
    )


def scaling(runs: int) -> None:
    print("| obstacles | vertices each | world build (s) | search (s) | plan (s) | feasible |")
    print("|---|---|---|---|---|---|")
    for count, vertices in [(10, 8), (100, 8), (1000, 8), (10, 100), (10, 10_000)]:
        s = scaling_world(count, vertices)
        builds, searches, totals, feasible = [], [], [], 0
        for _ in range(runs):
            started = time.perf_counter()
            bs.World(s)
            builds.append(time.perf_counter() - started)
            r = bs.plan(s)
            totals.append(r.elapsed_s)
            searches.append(r.elapsed_s - builds[-1])
            feasible += r.feasible
        print(
            f"| {len(s.static_obstacles)} | {vertices} | {statistics.median(builds):.3f} | "
            f"{statistics.median(searches):.3f} | {statistics.median(totals):.3f} | "
            f"{feasible}/{runs} |"
        )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="fewer seeds and worlds")
    args = parser.parse_args()
    paper_configuration([1, 2] if args.quick else [1, 2, 3, 4, 5])
    random_batch(12 if args.quick else 50)
    clearance_from_python()
    decision_from_python()
    simulations()
    demo()
    scaling(1 if args.quick else 3)


if __name__ == "__main__":
    main()
