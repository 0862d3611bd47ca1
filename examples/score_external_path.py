"""Score paths that did not come from the genetic algorithm with ``bs.evaluate_path``.

    python examples/score_external_path.py [--quick] [--out DIR]

A path is a control polygon: an (N, 2) array of [x, y] points, N >= 3, the first at the
start and the last at the goal, turned into the same quadratic B-spline the planner uses.
``evaluate_path`` samples it exactly as the planner does and reports

* ``feasible``: curvature within ``curvature_limit`` (tan(max_steer) / wheelbase) *and*
  the robot's rectangle at least ``d_safe`` from every obstacle at every sample;
* ``violations``: a tuple (curvature excess, clearance shortfall, clearance samples):
  how far the curvature bound is exceeded, relative (max(0, kappa / limit - 1)); the
  largest shortfall of clearance below ``d_safe``; how many samples are too close.

A polygon that does not solve the scenario's problem (its first point is not the start,
its last not the goal, or its first or last leg not along their headings) is refused with
a ``bs.ArgumentError`` naming the control point.

Writes ``scores.json`` (one entry per path) and, with matplotlib, one ``path_<name>.png``
per path.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import numpy.typing as npt

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "paper_like.json"

QUICK_PLANNER = {"population": 100, "generations": 100}

# What scores.json keeps of each PathEvaluation.to_dict().
REPORTED = (
    "feasible",
    "length",
    "max_curvature",
    "curvature_limit",
    "min_clearance",
    "d_safe",
    "violations",
    "control_points",
)

# Control polygons drawn by hand over the world of scenarios/paper_like.json (0.7, 0.7) ->
# (9.3, 9.3), both headings 45 degrees. A quadratic B-spline leaves its first point along
# the first leg and arrives along the last one, so the second point and the one before
# last sit on the diagonal to match those headings.
# around the obstacles, every corner wide enough to steer through: feasible
AROUND = [
    [0.7, 0.7],
    [1.4, 1.4],
    [1.6, 2.9],
    [3.2, 3.2],
    [3.8, 5.8],
    [5.8, 6.0],
    [6.0, 8.6],
    [8.6, 8.6],
    [9.3, 9.3],
]
HAND_DRAWN: dict[str, list[list[float]]] = {
    "hand_drawn": AROUND,
    # the same with a kink at (3.6, 3.0): clear of obstacles, but too sharp a turn
    "sharp_kink": [*AROUND[:4], [3.6, 3.0], *AROUND[4:]],
    # drivable and clear, but it stops short of the goal, facing the wrong way: refused
    "stops_short": [*AROUND[:7], [8.0, 8.6], [8.6, 8.0]],
}


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a small GA budget (seconds)")
    parser.add_argument(
        "--out",
        type=Path,
        default=ROOT / "examples_out" / "score_external_path",
        help="directory for scores.json and the pictures (default: %(default)s)",
    )
    return parser.parse_args(argv)


def candidates(scenario: bs.Scenario, planned: bs.PlanResult) -> dict[str, npt.NDArray[Any]]:
    """The paths to score: a straight line, the hand-drawn ones, and the planner's own."""
    start = np.array([scenario.start["x"], scenario.start["y"]])
    goal = np.array([scenario.goal["x"], scenario.goal["y"]])
    paths: dict[str, npt.NDArray[Any]] = {
        # start to goal as the crow flies, 8 collinear points: zero curvature, but it
        # drives through three obstacles
        "straight_line": np.linspace(start, goal, 8),
    }
    paths.update({name: np.array(points) for name, points in HAND_DRAWN.items()})
    # A planner's result scores the same through evaluate_path: the GA uses this scorer.
    paths["planned"] = planned.control_points
    return paths


def describe(name: str, e: bs.PathEvaluation) -> None:
    curvature_excess, shortfall, too_close = e.violations
    verdict = "FEASIBLE" if e.feasible else "INFEASIBLE"
    print(f"{name:<14} {verdict:<10} length {e.length:6.2f}")
    print(
        f"{'':<14} curvature max {e.max_curvature:7.3f} (limit {e.curvature_limit:.3f}, "
        f"excess {curvature_excess:.2f})"
    )
    print(
        f"{'':<14} clearance min {e.min_clearance:7.4f} (d_safe {e.d_safe}, shortfall "
        f"{shortfall:.3f}, {too_close} of {len(e.poses)} samples too close)"
    )


def save_pictures(
    scenario: bs.Scenario, scored: dict[str, bs.PathEvaluation], out: Path
) -> list[Path]:
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        from bumpsurf_rs import plot
    except ImportError:
        print("matplotlib is not installed: no pictures")
        return []
    written = []
    for name, evaluation in scored.items():
        # plot.world draws any PathEvaluation (or a PlanResult, or their to_dict()).
        fig = plot.world(scenario, evaluation)
        fig.axes[0].set_title(f"{name}: {'feasible' if evaluation.feasible else 'infeasible'}")
        written.append(plot.save(fig, out / f"path_{name}.png"))
    return written


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    scenario = bs.Scenario.load(SCENARIO)
    if args.quick:
        scenario = scenario.replace({"planner": QUICK_PLANNER})
    planned = bs.plan(scenario)

    scored: dict[str, bs.PathEvaluation] = {}
    report: list[dict[str, Any]] = []
    for name, points in candidates(scenario, planned).items():
        try:
            evaluation = bs.evaluate_path(scenario, points)
        except bs.ArgumentError as e:  # not a path from the start pose to the goal pose
            print(f"{name:<14} {'REFUSED':<10} {e}")
            report.append({"name": name, "refused": str(e)})
            continue
        describe(name, evaluation)
        scored[name] = evaluation
        # to_dict() also holds the per-sample arrays (poses, curvature, clearance): keep
        # the scalars, the control polygon, and the violations, which to_dict() names.
        d = evaluation.to_dict()
        report.append({"name": name, **{k: d[k] for k in REPORTED}})

    # evaluate_path is strict about its input: fewer than 3 points is an ArgumentError
    # (a ValueError too), whose message starts with the argument's name.
    try:
        bs.evaluate_path(scenario, [[0.7, 0.7], [9.3, 9.3]])
    except bs.ArgumentError as e:
        print(f"two points are refused: {e}")

    (out / "scores.json").write_text(json.dumps(report, indent=1))
    save_pictures(scenario, scored, out)
    usable = [r["name"] for r in report if r.get("feasible")]
    print(f"usable paths: {', '.join(usable) or 'none'}; scores in {out / 'scores.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
