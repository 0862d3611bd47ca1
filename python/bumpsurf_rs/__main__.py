"""``python -m bumpsurf_rs``: the paper's experiment, a scenario's world, its path, its run.

    python -m bumpsurf_rs demo [--out demo] [--seed N]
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
    print(result.summary())
    if output is not None:
        output.write_text(result.to_json())
    return 0 if result.feasible else 1


def simulate(scenario: bs.Scenario, output: Path | None) -> int:
    result = bs.simulate(scenario)
    print(result.report())
    if output is not None:
        output.write_text(result.to_json())
    return 0 if result.reached_goal and not result.collided else 1


def _moments(sim: bs.SimResult) -> list[float]:
    """Snapshot times: each change of speed, each obstacle cleared, two moments of each
    detour, and the end; six at most."""
    kinds = ("accelerate", "decelerate", "replan", "emergency_brake", "cleared")
    times = [e["t"] for e in sim.events if e["kind"] in kinds]
    times += [lp["t"] + dt for lp in sim.local_paths for dt in (1.0, 2.0)]
    end = float(sim.trajectory["t"][-1])
    picked = sorted({round(t, 2) for t in times if t < end})
    return [*picked[:5], end]


def demo(out: Path, seed: int) -> int:
    """The paper's experiment: plan, place the two movers, simulate, report, draw."""
    print(f"bumpsurf demo: the paper's experiment (Xidias 2021, Figures 10-14), seed {seed}")
    scenario, global_plan = bs.paper_experiment(seed)
    sim = bs.simulate(scenario, global_plan)
    print(sim.report())
    out.mkdir(parents=True, exist_ok=True)
    (out / "scenario.json").write_text(scenario.to_json())
    (out / "plan.json").write_text(global_plan.to_json())
    (out / "sim.json").write_text(sim.to_json())
    written = ["scenario.json", "plan.json", "sim.json"]
    try:
        from bumpsurf_rs import plot
    except ImportError:
        print("matplotlib is missing: no pictures (pip install 'bumpsurf_rs[plot]')")
    else:
        figures = {
            "world.png": plot.world(scenario, global_plan),
            "bump_surface.png": plot.bump_surface(scenario, global_plan),
            "convergence.png": plot.convergence(global_plan),
            "speed_profile.png": plot.speed_profile(sim),
            "ttc_profile.png": plot.ttc_profile(sim, scenario),
            "snapshots.png": plot.snapshots(sim, scenario, _moments(sim)),
        }
        for name, fig in figures.items():
            plot.save(fig, out / name)
            written.append(name)
        plot.animate(sim, scenario, out / "animation.gif")
        written.append("animation.gif")
    print(f"wrote {', '.join(written)} to {out}")
    return 0 if sim.reached_goal and not sim.collided else 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m bumpsurf_rs", description=__doc__.splitlines()[0]
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo_p = sub.add_parser("demo", help="the paper's experiment, with its pictures")
    demo_p.add_argument("--out", type=Path, default=Path("demo"), help="folder for the files")
    demo_p.add_argument("--seed", type=int, default=bs.DEMO_SEED, help="the planner's seed")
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
        if args.command == "demo":
            return demo(args.out, args.seed)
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
