"""Encounters outside the safety study's mix: larger robots, more and faster movers.

    python benches/trap_study.py [--runs N] [--workers W] [--out FILE]

Each run is a random world of an open kind (``sparse``, ``cluttered``, ``nonconvex``,
``nonsquare``, in turn), with the study's GA and sensor range (``studies/safety.toml``), a
robot 1.0 or 1.3 times the standard size (every other world), its global path, and 4 to 7
movers placed on it by the study's generator (``bumpsurf_rs.study.encounters``), each
crossing, head-on, overtaking or from-behind mover then sped up by a factor drawn from 1
to 2 (up to twice the study's speeds). The movers go where the placement put them, only
faster: many of these encounters have no escape (a standing obstacle ahead, a faster
mover behind), which is what they are for. Every contact is found by shapely
(``bumpsurf_rs.study.contacts``) and told apart by the robot's speed then, as in the
study; the last line counts the runs, the contacts while moving (which the trap rule,
docs/method.md §4.4, is there to keep at none; those of runs in which braking from the
very first step is already hit while moving, a mover placed too close once sped up, are
counted apart) and the runs whose motion the trajectory oracle of the tests
(``tests/python/motion_oracle.py``) refuses. Fully determined by
``--runs``: the same rows with any number of workers.
"""

from __future__ import annotations

import argparse
import json
import random
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import shapely
from bumpsurf_rs.study.encounters import STUDY_SETTINGS, add_movers, judge, random_world
from bumpsurf_rs.study.escapes import mover_polygons, quadratic_bspline_poses, rectangles

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
from motion_oracle import assert_drivable_run  # noqa: E402

KINDS = ("sparse", "cluttered", "nonconvex", "nonsquare")
MOVER_KINDS = ("crossing", "head_on", "overtaking", "from_behind", "slow_ahead", "stationary")
SPED_UP = {"crossing", "head_on", "overtaking", "from_behind"}
#: the standard robot's size (the random worlds' robot), scaled for the larger one
SIZE_FIELDS = ("length", "width", "wheelbase", "rear_overhang")
TRIALS_PER_WORLD = 10


def scaled(robot: dict[str, Any], factor: float) -> dict[str, float]:
    return {k: float(robot[k]) * factor for k in SIZE_FIELDS}


#: the sampling of the braking replay (s); the last instant before rest is sampled too
BRAKE_DT = 0.001


def hit_braking_at_once(scenario: bs.Scenario, plan: bs.PlanResult) -> bool:
    """Whether the robot, braking at ``max_decel`` from its very first step along its
    global path, is touched by a mover before it comes to rest: replayed with shapely from
    the scenario file and the path's control points, sharing no code with the core. Such
    a trial leaves no way to be at rest when touched (the most the trap rule can do), so
    it is counted apart. Sampled every millisecond and at the instant before rest: a
    mover from behind may reach a robot that brakes from 1 m/s a few milliseconds before
    it stands."""
    robot = dict(scenario.robot)
    v0, decel = float(robot["speed"]), float(robot["max_decel"])
    rest = v0 / decel
    # every sample with the robot moving, up to the instant before it comes to rest
    times = np.append(np.arange(0.0, rest, BRAKE_DT), rest * (1.0 - 1e-9))
    travelled = v0 * times - 0.5 * decel * times**2
    path = quadratic_bspline_poses(np.asarray(plan.control_points), spacing=0.005)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path[:, :2], axis=0).T))])
    poses = np.column_stack(
        [np.interp(travelled, arc, path[:, c]) for c in range(2)]
        + [np.interp(travelled, arc, np.unwrap(path[:, 2]))]
    )
    braking = rectangles(poses, robot)
    for m in scenario.moving_obstacles:
        movers = mover_polygons(dict(m), robot, times)
        present = np.array([p is not None for p in movers])
        if shapely.intersects(braking[present], movers[present]).any():
            return True
    return False


def world_runs(world: int) -> list[dict[str, Any]]:
    """The runs of world `world`: its kind, robot size and plan, then its trials."""
    kind = KINDS[world % len(KINDS)]
    seed = 50_000 + world
    scale = 1.3 if world % 2 else 1.0
    base = random_world(kind, seed, None, (STUDY_SETTINGS,))
    base = base.replace({"robot": scaled(dict(base.robot), scale)})
    plan = bs.plan(base)
    rows = []
    for trial in range(TRIALS_PER_WORLD):
        trial_seed = 1000 * seed + trial
        row: dict[str, Any] = {"world": world, "kind": kind, "scale": scale, "trial": trial}
        if not plan.feasible:
            rows.append({**row, "outcome": "no_path"})
            continue
        placed, kinds = add_movers(base, plan, trial_seed, (4, 7), MOVER_KINDS)
        rng = random.Random(trial_seed)
        d = placed.to_dict()
        for m, mover_kind in zip(d["moving_obstacles"], kinds, strict=True):
            if mover_kind in SPED_UP:
                m["speed"] = float(m["speed"]) * rng.uniform(1.0, 2.0)
        scenario = bs.Scenario.from_dict(d)
        run = bs.simulate(scenario, plan=plan)
        try:
            assert_drivable_run(dict(scenario.robot), run)
            motion = None
        except AssertionError as e:
            motion = str(e)
        judged = judge(scenario, run, kinds)
        rows.append(
            {
                **row,
                "movers": kinds,
                "outcome": run.outcome,
                "contacts_moving": len(judged.contacts_moving),
                "contacts_standing": len(judged.contacts_standing),
                "unavoidable": run.unavoidable is not None,
                "hit_at_start": hit_braking_at_once(scenario, plan),
                # the core's own view of it, for comparison
                "flagged_at_start": any(
                    e["kind"] == "unavoidable"
                    and e["t"] == 0.0
                    and e["cause"] == "braking_hit_while_moving"
                    for e in run.events
                ),
                "motion_oracle": motion,
            }
        )
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    worlds = range(-(-args.runs // TRIALS_PER_WORLD))
    rows: list[dict[str, Any]] = []
    with ProcessPoolExecutor(args.workers) as pool:
        for rs in pool.map(world_runs, worlds):
            rows += rs
            moving = [r for r in rows if r.get("contacts_moving")]
            late = sum(1 for r in moving if not r["hit_at_start"])
            print(
                f"{len(rows)} runs, {len(moving)} with a contact while moving, {late} of them "
                "not already hit braking from the first step",
                file=sys.stderr,
            )
    rows = rows[: args.runs]
    if args.out:
        args.out.write_text("".join(json.dumps(r, sort_keys=True) + "\n" for r in rows))
    simulated = [r for r in rows if r["outcome"] != "no_path"]
    # a mover placed (then sped up) so close that braking from the first step is hit while
    # moving (hit_braking_at_once) gives no chance: counted apart
    at_start = [r for r in simulated if r["contacts_moving"] and r["hit_at_start"]]
    moving = [r for r in simulated if r["contacts_moving"] and not r["hit_at_start"]]
    standing = [r for r in simulated if r["contacts_standing"] and not r["contacts_moving"]]
    for r in moving:
        print("contact while moving:", json.dumps(r, sort_keys=True))
    undrivable = [r for r in simulated if r["motion_oracle"]]
    for r in undrivable:
        print("motion oracle:", json.dumps(r, sort_keys=True))
    print(
        f"{len(rows)} runs, {len(simulated)} simulated: {len(moving)} with a contact while "
        f"moving (and {len(at_start)} hit braking from the very first step), "
        f"{len(standing)} only standing, "
        f"{sum(r['outcome'] == 'reached_goal' for r in simulated)} reached the goal, "
        f"{sum(r['unavoidable'] for r in simulated)} flagged unavoidable, "
        f"{len(undrivable)} refused by the motion oracle"
    )
    return 1 if moving or undrivable else 0


if __name__ == "__main__":
    sys.exit(main())
