"""The escape judge (``bumpsurf_rs.study.escapes``) replays motions from the robot's own
state: a robot turned out of its path's line leaves on its heading, and is never turned
back in place to make an escape."""

from __future__ import annotations

import math

import bumpsurf_rs as bs
import numpy as np
from bumpsurf_rs.study.escapes import TURNED_TOO_FAR, braking_line, shifted_paths
from conftest import scenario_dict


def _plan() -> bs.PlanResult:
    scenario = bs.Scenario.from_dict(
        scenario_dict([], start=(0.5, 0.5, 0.0), goal=(9.5, 0.5, 0.0), planner={"seed": 3})
    )
    plan = bs.plan(scenario)
    assert plan.feasible
    return plan


def _curvature(path: np.ndarray) -> np.ndarray:
    """|dθ/ds| between consecutive poses, the first against the start heading."""
    ds = np.hypot(*np.diff(path[:, :2], axis=0).T)
    turn = np.angle(np.exp(1j * np.diff(path[:, 2])))
    return np.abs(turn) / np.maximum(ds, 1e-12)


def test_every_replayed_path_leaves_from_the_robots_pose_and_heading() -> None:
    plan = _plan()
    k_max = plan.curvature_limit
    start = np.array([3.0, 0.62, 0.45])  # beside the path, turned 0.45 rad out of its line
    paths = shifted_paths(plan, start, k_max)
    assert len(paths) >= 5
    for path in paths:
        np.testing.assert_allclose(path[0], start, atol=1e-9)
        # the heading changes no faster than the curvature bound from the first sample on
        assert _curvature(path).max() <= 1.03 * k_max
        # the robot keeps its heading for the first centimetre: no turning in place
        assert abs(math.remainder(path[1, 2] - start[2], math.tau)) <= 0.02


def test_a_robot_turned_too_far_is_replayed_braking_straight_on() -> None:
    plan = _plan()
    start = np.array([3.0, 0.8, TURNED_TOO_FAR + 0.2])
    assert shifted_paths(plan, start, plan.curvature_limit) == []
    robot = {"max_decel": 2.0}
    line = braking_line(start, 1.0, robot)
    np.testing.assert_allclose(line[0], start)
    length = float(np.hypot(*(line[-1, :2] - line[0, :2])))
    assert length > 1.0**2 / (2 * 2.0)
    np.testing.assert_allclose(line[:, 2], start[2])
