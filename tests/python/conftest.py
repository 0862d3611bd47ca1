"""Shared helpers: scenario builders and random polygons for the cross-checks.

``footprint_polygon``, the robot's rectangle at a pose (shapely, from docs/method.md §0), is
the one the studies judge contacts with (``bumpsurf_rs.study.contacts``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import pytest
from bumpsurf_rs.study.contacts import footprint_polygon  # noqa: F401  (the tests take it from here)

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"

#: The robot of the scenarios built here (the example files' robot). The oracles never use
#: it: they read each scenario's own robot.
ROBOT: dict[str, float] = {
    "length": 0.5,
    "width": 0.25,
    "wheelbase": 0.35,
    "rear_overhang": 0.075,
    "max_steer": 0.5,
}


def scenario_dict(
    obstacles: list[list[list[float]]],
    world: tuple[float, float, float, float] = (0.0, 0.0, 10.0, 10.0),
    start: tuple[float, float, float] = (0.5, 0.5, 0.0),
    goal: tuple[float, float, float] = (9.0, 9.5, 0.0),
    **sections: Any,
) -> dict[str, Any]:
    """A scenario as a dict: the test robot, the given obstacles, defaults elsewhere."""
    d: dict[str, Any] = {
        "world": dict(zip(("xmin", "ymin", "xmax", "ymax"), world, strict=True)),
        "robot": dict(ROBOT),
        "start": dict(zip(("x", "y", "theta"), start, strict=True)),
        "goal": dict(zip(("x", "y", "theta"), goal, strict=True)),
        "static_obstacles": [{"polygon": p} for p in obstacles],
    }
    d.update(sections)
    return d


#: A robot of another size and shape than ``ROBOT``: longer, wider, a longer rear overhang.
OTHER_ROBOT: dict[str, float] = {
    "length": 0.9,
    "width": 0.4,
    "wheelbase": 0.6,
    "rear_overhang": 0.2,
    "max_steer": 0.5,
}


def other_robot_scenario() -> bs.Scenario:
    """``OTHER_ROBOT`` in a world of three blocks (no gap narrower than its 2w = 0.8)."""
    blocks = [
        [[2.5, 3.0], [4.5, 2.5], [5.0, 4.5], [3.0, 5.0]],
        [[6.0, 5.5], [8.0, 5.0], [8.5, 7.0], [6.5, 7.5]],
        [[1.0, 6.5], [3.0, 6.5], [2.0, 8.5]],
    ]
    return make_scenario(
        blocks,
        start=(1.0, 1.0, math.pi / 4),
        goal=(9.0, 9.0, math.pi / 4),
        robot=dict(OTHER_ROBOT),
        planner={"population": 80, "generations": 80, "seed": 1},
    )


def make_scenario(obstacles: list[list[list[float]]], **kw: Any) -> bs.Scenario:
    return bs.Scenario.from_dict(scenario_dict(obstacles, **kw))


def random_convex(rng: np.random.Generator, center: np.ndarray, radius: float) -> list[list[float]]:
    """The convex hull of random points in a disc, counter-clockwise."""
    from shapely.geometry import MultiPoint

    pts = center + rng.uniform(-radius, radius, size=(12, 2))
    hull = MultiPoint([tuple(p) for p in pts]).convex_hull
    coords = list(hull.exterior.coords)[:-1]
    return [[float(x), float(y)] for x, y in coords]


def random_star(rng: np.random.Generator, center: np.ndarray, radius: float) -> list[list[float]]:
    """A star-shaped, usually non-convex, simple polygon."""
    n = int(rng.integers(5, 11))
    # evenly spread angles with a little jitter keep the vertices apart
    angles = np.linspace(0, 2 * math.pi, n, endpoint=False) + rng.uniform(0, 0.5 / n, size=n)
    radii = radius * rng.uniform(0.35, 1.0, size=n)
    pts = center + np.c_[radii * np.cos(angles), radii * np.sin(angles)]
    return [[float(x), float(y)] for x, y in pts]


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20211909844)


@pytest.fixture(autouse=True)
def every_run_is_driven(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every run a test simulates in this process, through ``bs.simulate`` or
    ``bs.simulate_many`` (studies with one worker included), is checked by the motion
    oracle (no step faster than ``max_speed`` or sharper than the steering limit, from the
    poses alone) and its events against their kinds' ``TypedDict``s
    (``motion_oracle.py``)."""
    from motion_oracle import assert_drivable_run

    simulate, simulate_many = bs.simulate, bs.simulate_many

    def checked_simulate(scenario: bs.Scenario, *args: Any, **kwargs: Any) -> bs.SimResult:
        run = simulate(scenario, *args, **kwargs)
        assert_drivable_run(dict(scenario.robot), run)
        return run

    def checked_many(scenarios: Any, *args: Any, **kwargs: Any) -> list[bs.SimResult]:
        scenarios = list(scenarios)
        runs = simulate_many(scenarios, *args, **kwargs)
        for scenario, run in zip(scenarios, runs, strict=True):
            assert_drivable_run(dict(scenario.robot), run)
        return runs

    monkeypatch.setattr(bs, "simulate", checked_simulate)
    monkeypatch.setattr(bs, "simulate_many", checked_many)
