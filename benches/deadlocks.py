"""Which runs of a study that timed out had a way on: OMPL's BIT* as the oracle.

    pip install ".[bench,study]"
    python benches/deadlocks.py STUDY_DIR [--spec studies/safety.toml] [--budget 2] [--seeds 2]

Every run of the study (``trials.parquet`` in ``STUDY_DIR``) that ended at ``t_max`` is
simulated again from its spec and seeds. From the robot's last pose, with every mover that
stands by then made a static obstacle (its rectangle from the scenario file), OMPL's BIT*
on a Dubins space (forward only, as the robot drives; ``benches/compare_ompl.py`` for the
validity check and the measure) looks for a path to the goal, with ``--budget`` seconds
and OMPL seeds ``1 .. --seeds``. The movers that still move are left out: the question is
whether the static world, with what stands in it, left a way to the goal.

It looks first in the method's map of that world: the virtual obstacles that fill every
passage narrower than twice the robot's width (docs/method.md §2) count as obstacles
there, as they do for the planner. A timeout with such a path is a run the robot could
have finished. Where there is none, it looks again without them: a path found then goes
through a passage the map closes (the paper's rule, not a miss of the robot's search).
A timeout with neither is a run whose goal the standing movers cut off (a trap of the
world, not of the robot's decisions), or one in which the robot stands too close to
something for any path to start (within ``d_safe``).
"""

from __future__ import annotations

import argparse
import collections
import sys
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import pyarrow.parquet as pq
from bumpsurf_rs.study.contacts import mover_polygon, mover_pose
from bumpsurf_rs.study.encounters import add_movers, random_world
from bumpsurf_rs.study.spec import load_spec

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_ompl import Judge, plan_ompl  # noqa: E402  (one OMPL set-up and measure)


def stuck_scenario(scenario: bs.Scenario, run: bs.SimResult) -> bs.Scenario:
    """``scenario`` from the robot's last pose, the movers standing by then static."""
    tr = run.trajectory
    t = float(tr["t"][-1])
    d: dict[str, Any] = scenario.to_dict()
    robot = d["robot"]
    standing = []
    for m in d["moving_obstacles"]:
        pose = mover_pose(m, t)
        if pose is not None and m.get("trajectory") is None and m["speed"] == 0.0:
            standing.append(
                {"polygon": [list(p) for p in mover_polygon(m, robot, t).exterior.coords[:-1]]}
            )
    d["static_obstacles"] = d["static_obstacles"] + standing
    d["moving_obstacles"] = []
    d["start"] = {"x": float(tr["x"][-1]), "y": float(tr["y"][-1]), "theta": float(tr["theta"][-1])}
    return bs.Scenario.from_dict(d)


def mapped(scenario: bs.Scenario) -> bs.Scenario | None:
    """``scenario`` with its virtual obstacles (narrow passages filled) made static ones,
    or ``None`` where they cover the start (the robot stands in a filled passage)."""
    d: dict[str, Any] = scenario.to_dict()
    virtual = [{"polygon": v.tolist()} for v in bs.World(scenario).virtual_obstacles]
    d["static_obstacles"] = d["static_obstacles"] + virtual
    try:
        return bs.Scenario.from_dict(d)
    except bs.ScenarioError as e:
        if not str(e).startswith("start:"):
            raise
        return None


def way_on(scenario: bs.Scenario, budget: float, seeds: int) -> bool:
    """Whether BIT* finds a path of ``scenario`` with any of OMPL seeds ``1 .. seeds``."""
    judge = Judge(scenario)
    return any(
        plan_ompl(scenario, judge, "BIT*", budget, seed).feasible for seed in range(1, seeds + 1)
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path, help="a study's output directory")
    parser.add_argument("--spec", type=Path, default=Path("studies/safety.toml"))
    parser.add_argument("--budget", type=float, default=2.0, help="BIT* seconds per run")
    parser.add_argument("--seeds", type=int, default=2, help="OMPL seeds per run")
    args = parser.parse_args()
    spec = load_spec(args.spec)
    rows = pq.read_table(args.study / "trials.parquet").to_pylist()
    timeouts = [r for r in rows if r["outcome"] == "timeout"]
    tally: collections.Counter[str] = collections.Counter()
    plans: dict[tuple[str, int, int], tuple[bs.Scenario, bs.PlanResult]] = {}
    for r in timeouts:
        trial = spec.trial(r["trial_id"])
        key = (trial.world_kind, trial.world_seed, trial.grid_index)
        if key not in plans:
            base = random_world(
                trial.world_kind,
                trial.world_seed,
                spec.worlds.static_count,
                spec.changes(trial.grid_index),
            )
            plans = {key: (base, bs.plan(base))}
        base, plan = plans[key]
        scenario, _ = add_movers(base, plan, trial.trial_seed, spec.movers.count, spec.movers.kinds)
        run = bs.simulate(scenario, plan=plan)
        if run.outcome != "timeout":
            verdict = f"not a timeout now ({run.outcome})"
        else:
            try:
                stuck = stuck_scenario(scenario, run)
            except bs.ScenarioError as e:
                if not str(e).startswith("start:"):
                    raise
                stuck = None
            if stuck is None:
                verdict = "stands within d_safe of an obstacle"
            elif (in_map := mapped(stuck)) is not None and way_on(in_map, args.budget, args.seeds):
                verdict = "a way on (OMPL finds a path)"
            elif way_on(stuck, args.budget, args.seeds):
                verdict = "a way on only through a passage narrower than twice the robot's width"
            else:
                verdict = "no way on found"
        tally[verdict] += 1
        print(r["trial_id"], r["world_kind"], verdict, flush=True)
    print()
    print(
        f"{len(timeouts)} timeouts of {len(rows)} runs, "
        f"BIT* {args.budget:g} s × {args.seeds} seeds:"
    )
    for verdict, n in tally.most_common():
        print(f"- {verdict}: {n}")


if __name__ == "__main__":
    main()
