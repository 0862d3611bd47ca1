"""The continuous-path check of a planned path, independent of bumpsurf's geometry.

The curve is rebuilt from its control points with scipy as the clamped uniform quadratic
B-spline the planner uses (knots ``[0, 0, 0, 1/m, 2/m, ..., (m-1)/m, 1, 1, 1]`` for ``m = K - 2``
spans, docs/method.md §3), and the robot's rectangle (read from the scenario) is placed
along it, heading on the tangent, at most ``SPACING`` apart in arc length. shapely measures
every footprint's distance to every obstacle (real and the world's virtual ones) and to
the world's border: none may be closer than ``d_safe``. ``mover_pose`` places a moving
obstacle from the scenario file, recorded trajectories included.
"""

from __future__ import annotations

import math

import bumpsurf_rs as bs
import numpy as np
import shapely
from bumpsurf_rs.study.contacts import mover_pose  # noqa: F401  (the tests take it from here)
from numpy.typing import NDArray
from scipy.interpolate import BSpline
from shapely.geometry import Polygon, box

SPACING = 0.005
"""Largest arc length between two checked poses (world units)."""

RELATIVE_TOLERANCE = 1e-9


def clamped_quadratic(control_points: NDArray[np.float64]) -> BSpline:
    """The planner's path as a scipy B-spline on [0, 1]."""
    k = len(control_points)
    spans = k - 2
    knots = np.concatenate([[0.0, 0.0], np.linspace(0.0, 1.0, spans + 1), [1.0, 1.0]])
    return BSpline(knots, np.asarray(control_points, dtype=float), 2)


def dense_poses(
    control_points: NDArray[np.float64], spacing: float = SPACING
) -> NDArray[np.float64]:
    """Poses ``(x, y, theta)`` along the curve, consecutive ones at most ``spacing`` apart
    along the curve: the speed ``|C'|`` of a quadratic B-spline is largest at a knot or an
    end, so a parameter step of ``spacing / max|C'|`` is enough."""
    curve = clamped_quadratic(control_points)
    tangent = curve.derivative()
    spans = len(control_points) - 2
    knots = np.linspace(0.0, 1.0, spans + 1)
    top_speed = float(np.linalg.norm(tangent(knots), axis=1).max())
    n = max(2, math.ceil(top_speed / spacing) + 1)
    s = np.linspace(0.0, 1.0, n)
    points = curve(s)
    d = tangent(s)
    return np.column_stack([points, np.arctan2(d[:, 1], d[:, 0])])


def footprints(scenario: bs.Scenario, poses: NDArray[np.float64]) -> NDArray[np.object_]:
    """The robot's rectangle at every pose, as shapely polygons."""
    robot = scenario.robot
    rear, front = -robot["rear_overhang"], robot["length"] - robot["rear_overhang"]
    half = robot["width"] / 2
    local = np.array([[rear, -half], [front, -half], [front, half], [rear, half]])
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    x = poses[:, 0, None] + c[:, None] * local[:, 0] - s[:, None] * local[:, 1]
    y = poses[:, 1, None] + s[:, None] * local[:, 0] + c[:, None] * local[:, 1]
    return shapely.polygons(np.stack([x, y], axis=-1))


def min_continuous_clearance(
    scenario: bs.Scenario, control_points: NDArray[np.float64], spacing: float = SPACING
) -> float:
    """The smallest clearance of the footprint along the whole curve, to the obstacles the
    planner avoids (real and virtual) and to the border, sampled every ``spacing``."""
    poses = dense_poses(np.asarray(control_points, dtype=float), spacing)
    shapes = footprints(scenario, poses)
    w = scenario.world
    world = box(w["xmin"], w["ymin"], w["xmax"], w["ymax"])
    planning = [Polygon(o["polygon"]) for o in scenario.static_obstacles]
    planning += [Polygon(v) for v in bs.World(scenario).virtual_obstacles]
    clearance = np.full(len(poses), np.inf)
    if planning:
        clearance = shapely.distance(shapes, shapely.union_all(planning))
    inside = shapely.contains(world, shapes)
    border = np.where(inside, shapely.distance(shapes, world.exterior), 0.0)
    return float(np.minimum(clearance, border).min())


def assert_feasible_everywhere(scenario: bs.Scenario, control_points: NDArray[np.float64]) -> float:
    """A path called feasible keeps d_safe at every checked pose of the continuous curve;
    returns the smallest clearance found."""
    d_safe = scenario.planner["d_safe"]
    found = min_continuous_clearance(scenario, control_points)
    assert found >= d_safe * (1 - RELATIVE_TOLERANCE), (found, d_safe)
    return found
