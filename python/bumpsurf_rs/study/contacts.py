"""Contacts of a run, found independently of the simulation's own check.

The robot's rectangle at every step of the trajectory is built by shapely from the
scenario's robot (docs/method.md §0: ``rear_overhang`` behind the reference point,
``length - rear_overhang`` ahead of it), and each mover's rectangle from the scenario
file's numbers (constant velocity from its ``t0``, its own size where given, else the
robot's: Assumption 5 of doi:10.1080/01969722.2021.1909844). Nothing here reads the
simulation's geometry, only its trajectory, so the check shares no code with the core.

Without shapely, :func:`simulation_contacts` reads the contact the simulation reported.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

import bumpsurf_rs as bs

__all__ = [
    "footprint_polygon",
    "have_shapely",
    "mover_polygon",
    "mover_pose",
    "rectangle",
    "shapely_collisions",
    "simulation_contacts",
]


def have_shapely() -> bool:
    """Whether the independent check can run (shapely is installed)."""
    try:
        import shapely  # noqa: F401
    except ImportError:
        return False
    return True


def rectangle(
    x: float, y: float, theta: float, length: float, width: float, rear_overhang: float
) -> Any:
    """A vehicle's rectangle at a pose, a shapely ``Polygon`` (docs/method.md §0)."""
    from shapely.geometry import Polygon

    t = np.array([math.cos(theta), math.sin(theta)])
    n = np.array([-t[1], t[0]])
    p = np.array([x, y])
    rear, front, half = -rear_overhang, length - rear_overhang, width / 2
    corners = [
        p + t * rear - n * half,
        p + t * front - n * half,
        p + t * front + n * half,
        p + t * rear + n * half,
    ]
    return Polygon([tuple(c) for c in corners])


def footprint_polygon(pose: Any, robot: Mapping[str, Any]) -> Any:
    """The rectangle of ``robot`` (a scenario's ``robot`` section) at a pose ``(x, y, θ)``."""
    x, y, th = pose
    return rectangle(x, y, th, robot["length"], robot["width"], robot["rear_overhang"])


def mover_pose(m: Mapping[str, Any], t: float) -> tuple[float, float, float] | None:
    """A moving obstacle's pose at time ``t`` from the file's own numbers, independent of
    the core: a constant-velocity mover (Assumption 5) from ``x, y, theta, speed, t0``; a
    recorded one interpolated here with numpy over its trajectory's points (linear in
    position, the heading unwrapped), absent before its first time and after its last."""
    points = m.get("trajectory")
    if points is None:
        t0 = m.get("t0", 0.0)
        if t < t0:
            return None
        d = m["speed"] * (t - t0)
        return (m["x"] + d * math.cos(m["theta"]), m["y"] + d * math.sin(m["theta"]), m["theta"])
    if t < points[0]["t"] or t > points[-1]["t"]:
        return None
    times = np.array([p["t"] for p in points])
    xs = np.array([p["x"] for p in points])
    ys = np.array([p["y"] for p in points])
    headings = np.unwrap(np.array([p["theta"] for p in points]))
    return (
        float(np.interp(t, times, xs)),
        float(np.interp(t, times, ys)),
        float(np.interp(t, times, headings)),
    )


def mover_polygon(m: Mapping[str, Any], robot: Mapping[str, Any], t: float) -> Any | None:
    """The mover's rectangle at time ``t`` from the file's numbers (its recorded trajectory
    where it has one), or None where it is absent: its own size where the scenario gives
    one, else the robot's."""
    pose = mover_pose(m, t)
    if pose is None:
        return None
    x, y, th = pose
    length = m.get("length") or robot["length"]
    width = m.get("width") or robot["width"]
    overhang = m.get("rear_overhang")
    overhang = robot["rear_overhang"] if overhang is None else overhang
    return rectangle(x, y, th, length, width, overhang)


def shapely_collisions(scenario: bs.Scenario, result: bs.SimResult) -> list[tuple[float, int]]:
    """(t, obstacle) of every step where the robot's rectangle (the scenario's robot) meets
    a moving obstacle's or a static obstacle's (index -1)."""
    from shapely.geometry import Polygon

    tr = result.trajectory
    robot = dict(scenario.robot)
    statics = [Polygon(o["polygon"]) for o in scenario.static_obstacles]
    movers = [dict(m) for m in scenario.moving_obstacles]
    hits = []
    for t, x, y, th in zip(tr["t"], tr["x"], tr["y"], tr["theta"], strict=True):
        fp = footprint_polygon(np.array([x, y, th]), robot)
        if any(fp.intersects(s) for s in statics):
            hits.append((float(t), -1))
        for i, m in enumerate(movers):
            poly = mover_polygon(m, robot, float(t))
            if poly is not None and fp.intersects(poly):
                hits.append((float(t), i))
    return hits


def simulation_contacts(result: bs.SimResult) -> list[tuple[float, int]]:
    """(t, obstacle) of the contact the simulation itself reported (it stops at the first
    one): the fallback when shapely is missing, not an independent check."""
    return [
        (float(e["t"]), int(e["obstacle"]) if e["obstacle"] is not None else -1)
        for e in result.events
        if e["kind"] == "collision"
    ]
