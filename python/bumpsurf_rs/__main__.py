"""``python -m bumpsurf_rs``: a look at a scenario's world, and planning its path.

    python -m bumpsurf_rs info scenarios/paper_like.json
    python -m bumpsurf_rs plan scenarios/paper_like.json [--seed N] [-o plan.json]
    python -m bumpsurf_rs simulate scenarios/head_on.json [-o sim.json]

Every figure comes from the compiled core; this file only formats it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import bumpsurf_rs as bs


def info(scenario: bs.Scenario) -> None:
    world = bs.World(scenario)
    xmin, ymin, xmax, ymax = world.bounds
    bump = world.bump_surface()
    grid = bump.grid()
    d_safe = scenario.planner["d_safe"]
    print(f"scenario        {scenario.name or '(unnamed)'}")
    print(f"world           [{xmin:g}, {xmax:g}] x [{ymin:g}, {ymax:g}]")
    print(f"obstacles       {len(world.obstacles)} static, {len(scenario.moving_obstacles)} moving")
    sources = world.virtual_obstacle_sources
    two_w = 2 * scenario.robot["width"]
    print(f"virtual         {len(sources)} (passages narrower than 2w = {two_w:g})")
    for first, second, gap in sources:
        print(f"                  between {first} and {second}, gap {gap:.3f}")
    raised = float((grid[:, :, 2] > 0).mean())
    print(f"bump-surface    {bump.ng} x {bump.ng} net, cell {bump.cell:.3f}, {raised:.1%} raised")
    ends = np.array([[p["x"], p["y"], p["theta"]] for p in (scenario.start, scenario.goal)])
    start_c, goal_c = world.clearance(ends)
    print(f"clearance       start {start_c:.3f}, goal {goal_c:.3f} (d_safe {d_safe:g})")
    xs, ys = np.meshgrid(np.linspace(xmin, xmax, 60), np.linspace(ymin, ymax, 60))
    for heading in (0.0, np.pi / 2):
        poses = np.c_[xs.ravel(), ys.ravel(), np.full(xs.size, heading)]
        c = world.clearance(poses)
        print(
            f"                heading {heading:.2f}: {np.mean(c >= d_safe):.1%} of 3600 grid poses "
            f"keep d_safe, median clearance {np.median(c):.3f}"
        )


def plan(scenario: bs.Scenario, output: Path | None) -> int:
    result = bs.plan(scenario)
    print(
        f"{result.status}: length {result.length:.3f} "
        f"({result.surface_length:.3f} on the surface), "
        f"max curvature {result.max_curvature:.3f} of {result.curvature_limit:.3f}, "
        f"min clearance {result.min_clearance:.3f} (d_safe {result.d_safe:g}), "
        f"{result.generations} generations in {result.elapsed_s:.2f} s"
    )
    if result.reason:
        print(result.reason)
    if output is not None:
        output.write_text(result.to_json())
    return 0 if result.feasible else 1


def simulate(scenario: bs.Scenario, output: Path | None) -> int:
    result = bs.simulate(scenario)
    for e in result.events:
        who = "robot" if e["obstacle"] is None else f"obstacle {e['obstacle']}"
        ttc = "" if e["ttc"] is None else f" ttc {e['ttc']:.2f} s"
        p = "" if e["probability"] is None else f" P {e['probability']:.2f}"
        print(f"t {e['t']:6.2f}  {who:<11} {e['kind']:<16}{ttc}{p}  {e['detail']}")
    arrival = "-" if result.time_to_goal is None else f"{result.time_to_goal:.2f} s"
    print(
        f"{result.outcome}: collided {result.collided}, time to goal {arrival}, "
        f"min separation {result.min_separation:.3f}, {len(result.local_paths)} detour(s)"
    )
    if result.unavoidable:
        print(f"unavoidable: {result.unavoidable}")
    if output is not None:
        output.write_text(result.to_json())
    return 0 if result.reached_goal and not result.collided else 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m bumpsurf_rs", description=__doc__.splitlines()[0]
    )
    sub = parser.add_subparsers(dest="command", required=True)
    info_p = sub.add_parser("info", help="the static world as the planner sees it")
    info_p.add_argument("file", type=Path)
    plan_p = sub.add_parser("plan", help="plan the global path")
    plan_p.add_argument("file", type=Path)
    plan_p.add_argument("--seed", type=int)
    plan_p.add_argument("-o", "--output", type=Path)
    sim_p = sub.add_parser("simulate", help="drive the path among the moving obstacles")
    sim_p.add_argument("file", type=Path)
    sim_p.add_argument("-o", "--output", type=Path)
    args = parser.parse_args(argv)
    try:
        scenario = bs.Scenario.load(args.file)
        if args.command == "info":
            info(scenario)
            return 0
        if args.command == "simulate":
            return simulate(scenario, args.output)
        if args.seed is not None:
            scenario = scenario.replace({"planner": {"seed": args.seed}})
        return plan(scenario, args.output)
    except bs.BumpsurfError as e:
        print(f"bumpsurf: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
