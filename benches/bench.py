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
  its simulation, and every picture.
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


if __name__ == "__main__":
    main()
