"""bumpsurf against OMPL's BIT* and RRT* on the project's random worlds.

    pip install ".[bench]"
    python benches/compare_ompl.py [--seeds 8] [--ompl-seeds 2] [--out out/compare_ompl]

Every world comes from ``bs.random_scenario(kind, seed)`` for every kind of
``bs.random_kinds()`` and seeds ``0 .. --seeds - 1``. Each is planned by

- bumpsurf's default planner (the extended one) and the paper's (``planner.mode = "paper"``),
  both with their default settings (population 250, 500 generations, 2 threads, seed 0);
- OMPL's BIT* and RRT* on a Dubins state space of turning radius
  ``wheelbase / tan(max_steer)``, the state valid when the robot's rectangle keeps
  ``d_safe`` (plus 0.005, since motions are checked only every 0.01 world units) from
  every obstacle and from the border, path length the objective, budgets of 0.5 s and
  2 s, OMPL seeds ``1 .. --ompl-seeds`` (one thread, the validity check in Python through
  shapely).

Every path is then measured again by the same code here, which does not call bumpsurf's
geometry: bumpsurf's curve rebuilt from its control points with scipy, OMPL's path
interpolated by OMPL's Dubins space, both sampled every 0.005 in arc length; length from
the samples, clearance of the rectangle at every sample with shapely, curvature from the
heading change between samples. A path counts as feasible when it starts and ends at the
scenario's poses, its clearance is at least ``d_safe`` and its curvature at most the
steering's (1e-6 relative slack for rounding). The output is a markdown table (success
rate, length ratio bumpsurf / planner with median, 90th percentile and worst over the
worlds both solve, median wall time) and a figure of the three worlds where bumpsurf's path
is longest against BIT* 2 s's and the three where it is shortest.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.interpolate import BSpline
from shapely.geometry import Polygon, box

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
from continuous_oracle import footprints  # noqa: E402  (the tests' one rectangle)

SPACING = 0.005
"""Arc length between two measured poses (world units)."""
MOTION_STEP = 0.01
"""OMPL checks motions this often (world units)."""
OMPL_MARGIN = 0.005
"""OMPL's validity check keeps ``d_safe`` plus this: its motions are checked every
MOTION_STEP only, and the measure here samples every SPACING."""
BUDGETS = (0.5, 2.0)


@dataclass
class Measured:
    """A path as this script measures it."""

    feasible: bool
    length: float
    clearance: float
    curvature: float
    wall_s: float
    poses: NDArray[np.float64] | None


def bspline_poses(control_points: NDArray[np.float64]) -> NDArray[np.float64]:
    """bumpsurf's clamped uniform quadratic B-spline (docs/method.md §3), rebuilt with
    scipy and sampled at most SPACING apart: ``(x, y, heading)``."""
    k = len(control_points)
    knots = np.concatenate([[0.0, 0.0], np.linspace(0.0, 1.0, k - 1), [1.0, 1.0]])
    curve = BSpline(knots, control_points, 2)
    tangent = curve.derivative()
    top_speed = float(np.linalg.norm(tangent(np.linspace(0.0, 1.0, k - 1)), axis=1).max())
    s = np.linspace(0.0, 1.0, max(2, math.ceil(top_speed / SPACING) + 1))
    d = tangent(s)
    return np.column_stack([curve(s), np.arctan2(d[:, 1], d[:, 0])])


class Judge:
    """The one measure of every path in a scenario: the real obstacles and the border
    (virtual obstacles are bumpsurf's own device and do not count here)."""

    def __init__(self, scenario: bs.Scenario) -> None:
        self.scenario = scenario
        w = scenario.world
        self.world = box(w["xmin"], w["ymin"], w["xmax"], w["ymax"])
        self.obstacles = shapely.union_all(
            [Polygon(o["polygon"]) for o in scenario.static_obstacles]
        )
        robot = scenario.robot
        self.kappa_max = math.tan(robot["max_steer"]) / robot["wheelbase"]
        self.d_safe = float(scenario.planner["d_safe"])

    def clearance(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        shapes = footprints(self.scenario, poses)
        inside = shapely.contains(self.world, shapes)
        border = np.where(inside, shapely.distance(shapes, self.world.exterior), 0.0)
        if self.obstacles.is_empty:
            return border
        return np.minimum(border, shapely.distance(shapes, self.obstacles))

    def measure(self, poses: NDArray[np.float64] | None, wall_s: float) -> Measured:
        if poses is None or len(poses) < 2:
            return Measured(False, math.nan, math.nan, math.nan, wall_s, None)
        chords = np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1)
        turns = np.abs(np.diff(np.unwrap(poses[:, 2])))
        moving = chords > 1e-9
        curvature = float((turns[moving] / chords[moving]).max()) if moving.any() else 0.0
        clearance = float(self.clearance(poses).min())
        s, g = self.scenario.start, self.scenario.goal
        ends = np.allclose(poses[0, :2], [s["x"], s["y"]], atol=1e-6) and np.allclose(
            poses[-1, :2], [g["x"], g["y"]], atol=1e-6
        )
        # The discrete curvature of a sampled arc exceeds the true one by at most
        # (kappa * chord)^2 / 24 relatively.
        allowance = 1 + (self.kappa_max * float(chords.max())) ** 2 / 24 + 1e-6
        feasible = (
            ends
            and clearance >= self.d_safe * (1 - 1e-9)
            and curvature <= self.kappa_max * allowance
        )
        return Measured(feasible, float(chords.sum()), clearance, curvature, wall_s, poses)


def plan_bumpsurf(scenario: bs.Scenario, judge: Judge, mode: str) -> Measured:
    started = time.perf_counter()
    result = bs.plan(scenario.replace({"planner": {"mode": mode}}))
    wall = time.perf_counter() - started
    if result.status != "exact":
        return Measured(False, math.nan, math.nan, math.nan, wall, None)
    return judge.measure(bspline_poses(np.asarray(result.control_points)), wall)


def plan_ompl(
    scenario: bs.Scenario, judge: Judge, planner: str, budget: float, seed: int
) -> Measured:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed)
    robot = scenario.robot
    radius = robot["wheelbase"] / math.tan(robot["max_steer"])
    space = ob.DubinsStateSpace(radius)
    w = scenario.world
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, w["xmin"])
    bounds.setLow(1, w["ymin"])
    bounds.setHigh(0, w["xmax"])
    bounds.setHigh(1, w["ymax"])
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    # Valid: the rectangle inside the world shrunk by d_safe and outside every obstacle
    # grown by d_safe (each plus OMPL_MARGIN).
    keep = judge.d_safe + OMPL_MARGIN
    inner = judge.world.buffer(-keep, join_style="mitre")
    grown = judge.obstacles.buffer(keep, quad_segs=32)
    shapely.prepare(inner)
    shapely.prepare(grown)
    rear, front = -robot["rear_overhang"], robot["length"] - robot["rear_overhang"]
    half = robot["width"] / 2
    corners = np.array([[rear, -half], [front, -half], [front, half], [rear, half]])

    def valid(state: Any) -> bool:
        c, s = math.cos(state.getYaw()), math.sin(state.getYaw())
        x, y = state.getX(), state.getY()
        shape = Polygon([(x + c * px - s * py, y + s * px + c * py) for px, py in corners])
        return bool(shapely.contains(inner, shape)) and not shapely.intersects(grown, shape)

    setup.setStateValidityChecker(valid)
    info = setup.getSpaceInformation()
    info.setStateValidityCheckingResolution(MOTION_STEP / info.getMaximumExtent())
    start, goal = space.allocState(), space.allocState()
    for state, pose in ((start, scenario.start), (goal, scenario.goal)):
        state.setX(pose["x"])
        state.setY(pose["y"])
        state.setYaw(pose["theta"])
    setup.setStartAndGoalStates(start, goal)
    setup.setOptimizationObjective(ob.PathLengthOptimizationObjective(info))
    setup.setPlanner(og.BITstar(info) if planner == "BIT*" else og.RRTstar(info))
    started = time.perf_counter()
    setup.solve(budget)
    wall = time.perf_counter() - started
    if not setup.haveExactSolutionPath():
        return Measured(False, math.nan, math.nan, math.nan, wall, None)
    path = setup.getSolutionPath()
    path.interpolate(max(2, math.ceil(path.length() / SPACING) + 1))
    states = [path.getState(i) for i in range(path.getStateCount())]
    poses = np.array([[s.getX(), s.getY(), s.getYaw()] for s in states])
    return judge.measure(poses, wall)


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else math.nan


def table(results: dict[str, list[Measured]], reference: str, solved_by_reference: int) -> str:
    ours = results["bumpsurf (extended)"]
    header = "length ratio bumpsurf / planner: median (p90, worst)"
    lines = [
        f"| planner | feasible | {header} | wall time, median |",
        "|---|---|---|---|",
    ]
    for name, runs in results.items():
        feasible = sum(r.feasible for r in runs)
        ratios = [
            o.length / r.length
            for o, r in zip(ours, runs, strict=True)
            if o.feasible and r.feasible
        ]
        ratio = "—"
        if name != "bumpsurf (extended)" and ratios:
            median, p90 = statistics.median(ratios), percentile(ratios, 90)
            ratio = f"{median:.3f} ({p90:.3f}, {max(ratios):.3f}) over {len(ratios)}"
        wall = statistics.median(r.wall_s for r in runs)
        lines.append(f"| {name} | {feasible} / {len(runs)} | {ratio} | {wall:.2f} s |")
    ref = results[reference]
    both = sum(o.feasible and r.feasible for o, r in zip(ours, ref, strict=True))
    lines.append("")
    lines.append(
        f"bumpsurf (extended) is feasible on {both} of the {solved_by_reference} runs "
        f"{reference} solves. A run is a (world, OMPL seed) pair; bumpsurf's one seeded "
        "run per world is counted once per OMPL seed."
    )
    return "\n".join(lines)


def figure(worlds: list[tuple[str, int, bs.Scenario, dict[str, Measured]]], path: Path) -> None:
    """The three worlds where bumpsurf's path is longest against BIT* 2 s's (where it
    loses) above the three where it is shortest, both paths drawn."""
    from matplotlib.figure import Figure

    def ratio(paths: dict[str, Measured]) -> float:
        ours, theirs = paths["bumpsurf (extended)"], paths["BIT* 2 s"]
        if not (ours.feasible and theirs.feasible):
            return math.inf  # a miss first
        return ours.length / theirs.length

    ranked = sorted(worlds, key=lambda w: ratio(w[3]))
    shown = ranked[::-1][:3] + ranked[:3]
    fig = Figure(figsize=(13.5, 8.0))
    for i, (kind, seed, scenario, paths) in enumerate(shown):
        ax = fig.add_subplot(2, 3, i + 1)
        for o in scenario.static_obstacles:
            ax.fill(*np.array(o["polygon"]).T, color="0.6")
        for name, style in (("bumpsurf (extended)", "C0-"), ("BIT* 2 s", "C3--")):
            m = paths.get(name)
            if m is not None and m.poses is not None:
                label = f"{name}: {m.length:.2f}" + ("" if m.feasible else " (infeasible)")
                ax.plot(m.poses[:, 0], m.poses[:, 1], style, lw=1.5, label=label)
        w = scenario.world
        ax.set_xlim(w["xmin"], w["xmax"])
        ax.set_ylim(w["ymin"], w["ymax"])
        ax.set_aspect("equal")
        ax.set_title(f"{kind}, seed {seed}: ratio {ratio(paths):.3f}", fontsize=9)
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=8, help="worlds per kind")
    parser.add_argument("--ompl-seeds", type=int, default=2, help="OMPL runs per world and budget")
    parser.add_argument("--out", type=Path, default=Path("out/compare_ompl"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    names = ["bumpsurf (extended)", "bumpsurf (paper)"] + [
        f"{p} {b:g} s" for p in ("BIT*", "RRT*") for b in BUDGETS
    ]
    # bumpsurf is deterministic: its one run per world is repeated for each OMPL seed, so
    # every column has one entry per (world, OMPL seed).
    results: dict[str, list[Measured]] = {n: [] for n in names}
    worlds = []
    lines = []
    for seed in range(args.seeds):
        for kind in bs.random_kinds():
            scenario = bs.random_scenario(kind, seed)
            judge = Judge(scenario)
            ours = plan_bumpsurf(scenario, judge, "extended")
            paper = plan_bumpsurf(scenario, judge, "paper")
            shown: dict[str, Measured] = {"bumpsurf (extended)": ours}
            for ompl_seed in range(1, args.ompl_seeds + 1):
                results["bumpsurf (extended)"].append(ours)
                results["bumpsurf (paper)"].append(paper)
                for planner in ("BIT*", "RRT*"):
                    for budget in BUDGETS:
                        name = f"{planner} {budget:g} s"
                        m = plan_ompl(scenario, judge, planner, budget, ompl_seed)
                        results[name].append(m)
                        if ompl_seed == 1:
                            shown[name] = m
            line = f"{kind:<10} seed {seed}: " + ", ".join(
                f"{n} {'ok' if m.feasible else '--'} {m.length:.2f}" for n, m in shown.items()
            )
            print(line, flush=True)
            lines.append(line)
            worlds.append((kind, seed, scenario, shown))

    reference = "BIT* 2 s"
    solved = sum(r.feasible for r in results[reference])
    text = table(results, reference, solved)
    print()
    print(text)
    (args.out / "table.md").write_text(text + "\n")
    (args.out / "worlds.txt").write_text("\n".join(lines) + "\n")
    figure(worlds, args.out / "paths.png")
    print(f"\nwritten: {args.out / 'table.md'}, {args.out / 'paths.png'}")


if __name__ == "__main__":
    main()
