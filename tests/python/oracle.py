"""Independent checks of planner output with shapely: nothing here calls bumpsurf's geometry."""

from __future__ import annotations

import math

import bumpsurf_rs as bs
import numpy as np
from conftest import footprint_polygon
from continuous_oracle import assert_feasible_everywhere
from shapely.geometry import Polygon, box


def assert_drivable_and_safe(scenario: bs.Scenario, result: bs.PathEvaluation) -> None:
    """The path starts and ends at the scenario's poses, turns no tighter than the steering
    allows, and every footprint (the scenario's own robot's rectangle) keeps d_safe from
    every obstacle and from the border."""
    poses = result.poses
    start, goal = scenario.start, scenario.goal
    np.testing.assert_allclose(poses[0], [start["x"], start["y"], start["theta"]], atol=1e-9)
    end = poses[-1]
    np.testing.assert_allclose(end[:2], [goal["x"], goal["y"]], atol=1e-9)
    assert abs(math.remainder(end[2] - goal["theta"], 2 * math.pi)) < 1e-9

    robot = scenario.robot
    kappa_max = math.tan(robot["max_steer"]) / robot["wheelbase"]
    chords = np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1)
    turns = np.abs(np.diff(np.unwrap(poses[:, 2])))
    # heading change over a chord is at most kappa_max times the arc, and the arc exceeds
    # the chord by at most a factor 1 + (kappa_max * chord)^2 / 24 (+ rounding)
    allowance = 1 + (kappa_max * chords.max()) ** 2 / 24 + 1e-9
    assert np.all(turns <= kappa_max * chords * allowance), (turns / chords).max()

    d_safe = scenario.planner["d_safe"]
    w = scenario.world
    world = box(w["xmin"], w["ymin"], w["xmax"], w["ymax"])
    obstacles = [Polygon(o["polygon"]) for o in scenario.static_obstacles]
    for pose in poses:
        fp = footprint_polygon(pose, robot)
        assert world.contains(fp) and world.exterior.distance(fp) >= d_safe - 1e-9, pose
        for obstacle in obstacles:
            assert fp.distance(obstacle) >= d_safe - 1e-9, (pose, obstacle)

    # Between the samples too: the continuous curve, every 5 mm, and the reported minimum
    # is a lower bound of what is found there.
    if result.feasible:
        found = assert_feasible_everywhere(scenario, result.control_points)
        assert result.min_clearance <= found * (1 + 1e-9), (result.min_clearance, found)
