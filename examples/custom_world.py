"""A world built in Python: a scenario from a plain dict, planned, checked, then crossed.

    python examples/custom_world.py [--quick] [--out DIR]

No scenario file: the dict below has the same keys as the JSON format
(``bs.scenario_schema()`` describes every one, with its default). Only ``world``,
``robot``, ``start`` and ``goal`` are required; every other section, and most robot
fields, fall back to the paper's values. The script then

* plans the global path and shows, with ``bs.World.clearance``, how close the robot's
  rectangle comes to the obstacles along it, and where;
* puts one moving obstacle on a collision course with ``bs.place_mover`` and simulates.

Writes ``scenario.json`` (loadable by ``bs.Scenario.load`` and the ``bumpsurf`` CLI),
``plan.json``, ``sim.json`` and, with matplotlib, ``world.png``.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np

ROOT = Path(__file__).resolve().parent.parent

QUICK_PLANNER = {"population": 60, "generations": 80}


def warehouse() -> dict[str, Any]:
    """A 12 x 8 hall: two staggered shelves to weave between, a triangle and an L-shaped
    (non-convex) bay in front of the goal. Polygons are lists of [x, y] vertices, in
    either orientation; the world's border is an obstacle too."""
    return {
        "name": "warehouse",
        "description": "Built in Python by examples/custom_world.py.",
        "world": {"xmin": 0.0, "ymin": 0.0, "xmax": 12.0, "ymax": 8.0},
        # The robot's rectangle and steering: the rest (cruise speed 1, sensor range 6,
        # accelerations) keeps its defaults. Curvature limit = tan(max_steer) / wheelbase.
        "robot": {
            "length": 0.5,
            "width": 0.25,
            "wheelbase": 0.35,
            "rear_overhang": 0.075,
            "max_steer": 0.5,
        },
        # Poses are the middle of the rear axle and the heading in radians.
        "start": {"x": 0.8, "y": 1.0, "theta": 0.0},
        "goal": {"x": 11.0, "y": 7.0, "theta": 0.0},
        "static_obstacles": [
            {"polygon": [[2.5, 0.0], [3.2, 0.0], [3.2, 4.2], [2.5, 4.2]]},
            {"polygon": [[5.5, 3.8], [6.2, 3.8], [6.2, 8.0], [5.5, 8.0]]},
            {"polygon": [[8.0, 1.0], [10.0, 1.4], [9.0, 3.2]]},
            {
                "polygon": [
                    [8.6, 4.4],
                    [10.6, 4.4],
                    [10.6, 5.8],
                    [9.3, 5.8],
                    [9.3, 5.1],
                    [8.6, 5.1],
                ]
            },
        ],
        # d_safe: the clearance every point of the path must keep (world units).
        "planner": {"d_safe": 0.05, "seed": 7},
    }


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a small GA budget (seconds)")
    parser.add_argument(
        "--out",
        type=Path,
        default=ROOT / "examples_out" / "custom_world",
        help="directory for the results (default: %(default)s)",
    )
    return parser.parse_args(argv)


def show_clearance(scenario: bs.Scenario, result: bs.PlanResult) -> float:
    """How close the path comes to the obstacles, recomputed from the world model: the
    distance from the robot's rectangle at each sampled pose to the nearest obstacle (or
    border, or virtual obstacle closing a gap too narrow for the robot)."""
    world = bs.World(scenario)
    clearance = world.clearance(result.poses)  # (N,) for an (N, 3) array of [x, y, theta]
    tightest = int(np.argmin(clearance))
    x, y, theta = result.poses[tightest]
    print(
        f"clearance along the path: min {clearance.min():.4f} at sample {tightest} "
        f"of {len(clearance)} (x {x:.2f}, y {y:.2f}, heading {np.degrees(theta):.0f} deg), "
        f"median {np.median(clearance):.3f}"
    )
    kept = bool(clearance.min() >= result.d_safe)
    print(f"  d_safe {result.d_safe}: kept at every sample: {kept}")
    # The planner reports the same per-sample figures as result.clearance.
    print(f"  same as the planner's result.clearance: {np.allclose(clearance, result.clearance)}")
    if world.virtual_obstacles:
        print(f"  {len(world.virtual_obstacles)} virtual obstacle(s) close narrow gaps:")
        for a, b, width in world.virtual_obstacle_sources:
            print(f"    between {a} and {b}, {width:.2f} wide")
    return float(clearance.min())


def save_picture(scenario: bs.Scenario, result: bs.PlanResult, out: Path) -> list[Path]:
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        from bumpsurf_rs import plot
    except ImportError:
        print("matplotlib is not installed: no picture")
        return []
    return [plot.save(plot.world(scenario, result), out / "world.png")]


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)

    data = warehouse()
    if args.quick:
        data["planner"].update(QUICK_PLANNER)
    # from_dict validates like Scenario.load: a wrong value raises bs.ScenarioError.
    scenario = bs.Scenario.from_dict(data)
    try:
        scenario.replace({"robot": {"width": -1.0}})
    except bs.ScenarioError as e:
        print(f"validation at work: {e}")
    # The defaults filled in are visible through the getters (and in to_dict()).
    robot = scenario.robot
    print(
        f"robot: speed {robot['speed']}, sensor range {robot['sensor_range']}; planner: "
        f"{scenario.planner['population']} x {scenario.planner['generations']} generations"
    )
    (out / "scenario.json").write_text(scenario.to_json())

    result = bs.plan(scenario)
    print(
        f"plan: {result.status}, length {result.length:.2f}, "
        f"max curvature {result.max_curvature:.3f} (limit {result.curvature_limit:.3f})"
    )
    (out / "plan.json").write_text(result.to_json())
    if not result.feasible:
        print(f"no feasible path: {result.reason}")
        return 1
    show_clearance(scenario, result)

    # One mover on a collision course: place_mover returns a new scenario with an obstacle
    # added that would meet the robot on this path if nobody reacted ("crossing" at a
    # random angle; "overtaking" from behind; "head_on" needs a straight stretch and is
    # refused with bs.ArgumentError on paths that have none).
    crossed = bs.place_mover(scenario, result, "crossing", seed=3)
    m = crossed.moving_obstacles[-1]
    print(
        f"mover: from ({m['x']:.2f}, {m['y']:.2f}) heading "
        f"{np.degrees(m['theta']):.0f} deg at speed {m['speed']:.2f}"
    )
    sim = bs.simulate(crossed, result)
    actions = [e["kind"] for e in sim.events if e["kind"] not in ("assessed", "detected")]
    print(f"robot's reactions: {', '.join(actions)}")
    print(
        f"simulation: {sim.outcome}, collided {sim.collided}, "
        f"min separation {sim.min_separation:.3f}, detours {len(sim.local_paths)}"
    )
    (out / "sim.json").write_text(sim.to_json())
    save_picture(scenario, result, out)
    print(f"results in {out}")
    return 0 if sim.reached_goal and not sim.collided else 1


if __name__ == "__main__":
    sys.exit(main())
