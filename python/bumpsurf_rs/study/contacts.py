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
from numpy.typing import NDArray

import bumpsurf_rs as bs

__all__ = [
    "footprint_polygon",
    "have_shapely",
    "mover_polygon",
    "mover_pose",
    "rectangle",
    "rectangles",
    "reactive_bounds",
    "reactive_limits",
    "reacts",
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
    cos, sin = np.array([math.cos(theta)]), np.array([math.sin(theta)])
    return rectangles(np.array([x]), np.array([y]), cos, sin, (length, width, rear_overhang))[0]


def footprint_polygon(pose: Any, robot: Mapping[str, Any]) -> Any:
    """The rectangle of ``robot`` (a scenario's ``robot`` section) at a pose ``(x, y, θ)``."""
    x, y, th = pose
    return rectangle(x, y, th, robot["length"], robot["width"], robot["rear_overhang"])


def walls(scenario: Mapping[str, Any]) -> Any:
    """The static obstacles of a scenario's or fleet's dict and its world's border, as
    one shapely geometry: a rectangle's distance to it is its clearance."""
    import shapely

    w = scenario["world"]
    border = shapely.box(w["xmin"], w["ymin"], w["xmax"], w["ymax"]).exterior
    obstacles = [shapely.Polygon(o["polygon"]) for o in scenario["static_obstacles"]]
    return shapely.union_all([*obstacles, border])


def mover_pose(m: Mapping[str, Any], t: float) -> tuple[float, float, float] | None:
    """A moving obstacle's pose at time ``t`` from the file's own numbers, independent of
    the core: a constant-velocity mover (Assumption 5) from ``x, y, theta, speed, t0``; a
    recorded one interpolated here with numpy over its trajectory's points (linear in
    position, the heading unwrapped), absent before its first time and after its last."""
    x, y, theta, present = _mover_poses(m, None, np.array([float(t)]))
    return (float(x[0]), float(y[0]), float(theta[0])) if present[0] else None


def mover_polygon(m: Mapping[str, Any], robot: Mapping[str, Any], t: float) -> Any | None:
    """The mover's rectangle at time ``t`` from the file's numbers (its recorded trajectory
    where it has one), or None where it is absent: its own size where the scenario gives
    one, else the robot's."""
    pose = mover_pose(m, t)
    if pose is None:
        return None
    return rectangle(*pose, *_mover_shape(m, robot))


def _mover_shape(m: Mapping[str, Any], robot: Mapping[str, Any]) -> tuple[float, float, float]:
    """A mover's length, width and rear overhang: its own where the file gives them, else
    the robot's (Assumption 4)."""
    overhang = m.get("rear_overhang")
    return (
        m.get("length") or robot["length"],
        m.get("width") or robot["width"],
        robot["rear_overhang"] if overhang is None else overhang,
    )


def reacts(m: Mapping[str, Any]) -> bool:
    """Whether a mover reacts to the road users around it (docs/method.md §4.6): its pose
    then depends on the run, not on the file alone."""
    return bool(m.get("behaviour", "replay") != "replay")


def driven_polygon(
    m: Mapping[str, Any], robot: Mapping[str, Any], track: Mapping[str, Any], t: float
) -> Any | None:
    """A reactive mover's rectangle at time ``t`` from the run's record of it (its pose
    at every step it was present, and at a contact), or None where the record has no
    sample at ``t``: it was absent then."""
    x, y, theta, present = _mover_poses(m, track, np.array([float(t)]))
    if not present[0]:
        return None
    return rectangle(float(x[0]), float(y[0]), float(theta[0]), *_mover_shape(m, robot))


def rectangles(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    cos: NDArray[np.float64],
    sin: NDArray[np.float64],
    shape: tuple[float, float, float],
) -> Any:
    """Vehicles' rectangles of ``shape`` (length, width, rear overhang) at reference points
    ``(x, y)`` heading ``(cos, sin)``, a numpy array of shapely polygons: the rear overhang
    behind the reference point, ``length - rear_overhang`` ahead of it, half the width
    either side (docs/method.md §0), corners counter-clockwise from the rear right."""
    import shapely

    length, width, rear_overhang = shape
    rear, front, half = -rear_overhang, length - rear_overhang, width / 2
    local = np.array([[rear, -half], [front, -half], [front, half], [rear, half]])
    cx = x[:, None] + cos[:, None] * local[:, 0] - sin[:, None] * local[:, 1]
    cy = y[:, None] + sin[:, None] * local[:, 0] + cos[:, None] * local[:, 1]
    return shapely.polygons(np.stack([cx, cy], axis=-1))


def _headings(theta: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Cosines and sines as :func:`rectangle` takes them (``math``'s, one by one)."""
    values = [float(v) for v in np.asarray(theta, dtype=float)]
    return np.array([math.cos(v) for v in values]), np.array([math.sin(v) for v in values])


def _mover_poses(
    m: Mapping[str, Any], track: Mapping[str, Any] | None, times: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """A mover's ``x, y, θ`` at every one of ``times``, and whether it is present then:
    from the file's numbers (``track`` None: a constant-velocity mover from ``x, y, theta,
    speed, t0``, a recorded one interpolated over its points, linear in position, the
    heading unwrapped, absent outside its first and last times), or from the run's record
    ``track`` of a reactive mover (present at the steps it was recorded)."""
    if track is not None:
        recorded = np.asarray(track["t"], dtype=float)
        if len(recorded) == 0:  # never present
            nowhere = np.zeros_like(times)
            return nowhere, nowhere, nowhere, np.zeros(len(times), dtype=bool)
        k = np.searchsorted(recorded, times - 1e-9)
        inside = k < len(recorded)
        k = np.where(inside, k, 0)
        present = inside & (np.abs(recorded[k] - times) <= 1e-9)
        columns = [np.asarray(track[c], dtype=float)[k] for c in ("x", "y", "theta")]
        return columns[0], columns[1], columns[2], present
    points = m.get("trajectory")
    if points is None:
        t0 = m.get("t0", 0.0)
        d = m["speed"] * (times - t0)
        x = m["x"] + d * math.cos(m["theta"])
        y = m["y"] + d * math.sin(m["theta"])
        return x, y, np.full_like(times, m["theta"]), times >= t0
    at = np.array([p["t"] for p in points])
    xs = np.array([p["x"] for p in points])
    ys = np.array([p["y"] for p in points])
    headings = np.unwrap(np.array([p["theta"] for p in points]))
    present = (times >= points[0]["t"]) & (times <= points[-1]["t"])
    return (
        np.interp(times, at, xs),
        np.interp(times, at, ys),
        np.interp(times, at, headings),
        present,
    )


def shapely_collisions(scenario: bs.Scenario, result: bs.SimResult) -> list[tuple[float, int]]:
    """(t, obstacle) of every step where the robot's rectangle (the scenario's robot) meets
    a moving obstacle's or a static obstacle's (index -1). A replayed mover is placed from
    the file's numbers; a reactive one, whose motion depends on the run, from the run's
    record of it (checked against its limits by :func:`reactive_limits`). Every step's
    rectangles are built at once and tested at once (shapely's vectorised ``intersects``),
    the same polygons as :func:`footprint_polygon` and :func:`mover_polygon` build."""
    import shapely

    tr = result.trajectory
    robot: dict[str, Any] = dict(scenario.robot)
    times = np.asarray(tr["t"], dtype=float)
    shape = (float(robot["length"]), float(robot["width"]), float(robot["rear_overhang"]))
    x, y = np.asarray(tr["x"], dtype=float), np.asarray(tr["y"], dtype=float)
    footprints = rectangles(x, y, *_headings(tr["theta"]), shape)
    statics = np.array(
        [shapely.Polygon(o["polygon"]) for o in scenario.static_obstacles], dtype=object
    )
    on_static = (
        shapely.intersects(footprints[:, None], statics[None, :]).any(axis=1)
        if len(statics)
        else np.zeros(len(times), dtype=bool)
    )
    on_mover = []
    for i, m in enumerate(dict(m) for m in scenario.moving_obstacles):
        track = result.obstacles[i] if reacts(m) else None
        mx, my, mth, present = _mover_poses(m, track, times)
        polygons = rectangles(mx, my, *_headings(mth), _mover_shape(m, robot))
        polygons[~present] = None
        on_mover.append(shapely.intersects(footprints, polygons))
    hits = []
    for k, t in enumerate(times):
        if on_static[k]:
            hits.append((float(t), -1))
        hits.extend((float(t), i) for i, hit in enumerate(on_mover) if hit[k])
    return hits


#: the slack of the limit checks: the record's rounding, and the pose at a contact,
#: recorded between two steps
LIMIT_SLACK = 1e-6


def reactive_bounds(scenario: bs.Scenario, i: int) -> tuple[float, float]:
    """The fastest mover ``i`` may go and the hardest it may accelerate (either way), from
    the file and the documented defaults (docs/method.md §4.6): an IDM driver at most its
    desired speed (its constant speed, or its recording's fastest leg) and its
    ``max_accel`` or ``max_decel``, whichever is larger; a social force pedestrian at most
    ``max_speed_factor`` (1.3) times that and its ``max_accel`` (1.5 where the file gives
    none)."""
    m: dict[str, Any] = dict(scenario.moving_obstacles[i])
    robot: dict[str, Any] = dict(scenario.robot)
    sim: dict[str, Any] = dict(scenario.sim)
    traffic: dict[str, Any] = sim.get("traffic") or {}
    kind = m.get("behaviour", "replay")
    fastest = float(m["speed"]) if "trajectory" not in m else _fastest_leg(m["trajectory"])

    def pick(name: str, default: float) -> float:
        own = (m.get(kind) or {}).get(name)
        if own is not None:
            return float(own)
        shared = (traffic.get(kind) or {}).get(name)
        return float(shared) if shared is not None else default

    if kind == "idm":
        accel = max(pick("max_accel", robot["max_accel"]), pick("max_decel", robot["max_decel"]))
        return fastest, accel
    factor = pick("max_speed_factor", 1.3)
    return factor * fastest, float(m.get("max_accel") or 1.5)


def _fastest_leg(points: list[Any]) -> float:
    legs = [
        math.hypot(b["x"] - a["x"], b["y"] - a["y"]) / (b["t"] - a["t"])
        for a, b in zip(points, points[1:], strict=False)
    ]
    return max(legs, default=0.0)


def _path_of(m: Mapping[str, Any], until: float) -> NDArray[np.float64]:
    """The points of the path a driver keeps, from the file: its recording's positions, or
    its line from where it appears, long enough for ``until`` seconds."""
    points = m.get("trajectory")
    if points is not None:
        return np.array([[p["x"], p["y"]] for p in points], dtype=np.float64)
    reach = m["speed"] * max(until - m.get("t0", 0.0), 0.0) + 1.0
    x, y, th = m["x"], m["y"], m["theta"]
    return np.array([[x, y], [x + reach * math.cos(th), y + reach * math.sin(th)]])


def _arcs_along(path: NDArray[np.float64], p: NDArray[np.float64], ahead: float) -> Any:
    """Each of the positions ``p`` projected onto the polyline ``path``, in order: its arc
    length and its distance from the path. Each is projected onto the legs from the last
    one's arc to ``ahead`` beyond it; where a recording folds back on itself, a position
    lies on several legs, and the driver is on the one whose arc is nearest to where its
    last two samples carry it on."""
    a, b = path[:-1], path[1:]
    legs = np.hypot(*(b - a).T)
    starts = np.concatenate([[0.0], np.cumsum(legs)])[:-1]
    arcs, off = np.empty(len(p)), np.empty(len(p))
    tol = 1e-9 * max(float(np.ptp(path)), 1.0)
    last = before = 0.0
    for k, q in enumerate(p):
        window = (starts + legs >= last - tol) & (starts <= last + ahead + tol)
        d = b[window] - a[window]
        n2 = np.maximum((d * d).sum(axis=1), 1e-300)
        f = np.clip(((q - a[window]) * d).sum(axis=1) / n2, 0.0, 1.0)
        foot = a[window] + f[:, None] * d
        dist = np.hypot(*(q - foot).T)
        arc = starts[window] + f * legs[window]
        dist = np.where(arc >= last - tol, dist, np.inf)
        nearest = dist <= dist.min() + tol
        expected = last + (last - before if k >= 2 else 0.0)
        j = int(np.flatnonzero(nearest)[np.argmin(np.abs(arc[nearest] - expected))])
        before, last = last, arc[j]
        arcs[k], off[k] = arc[j], dist[j]
    return arcs, off


def reactive_limits(scenario: bs.Scenario, result: bs.SimResult) -> list[str]:
    """Every place where a reactive mover's record breaks its limits
    (:func:`reactive_bounds`). An IDM driver chooses only its speed along its path: its
    record must stay on the file's path (no jump off it), never go back along it, never
    faster than its bound, and change its speed along it by at most its acceleration
    bound (the turns are the recording's own). A pedestrian moves freely: between two
    samples no faster than its bound, and between two legs no change of velocity beyond
    its acceleration bound. Empty when each stayed within them."""
    problems = []
    for i, m in enumerate(scenario.moving_obstacles):
        md: dict[str, Any] = dict(m)
        if not reacts(md):
            continue
        speed_bound, accel_bound = reactive_bounds(scenario, i)
        track = result.obstacles[i]
        t = np.asarray(track["t"])
        p = np.column_stack([track["x"], track["y"]])
        if len(t) < 2:
            continue
        dt = np.diff(t)
        keep = dt > 1e-9
        mid = 0.5 * (t[1:] + t[:-1])[keep]
        if md.get("behaviour") == "idm":
            step = float(dt.max())
            arcs, off = _arcs_along(_path_of(md, float(t[-1])), p, 2.0 * speed_bound * step)
            scale = max(float(np.ptp(p)), 1.0)
            if off.max() > 1e-6 * scale:
                k = int(np.argmax(off))
                problems.append(f"mover {i} at t = {t[k]:.3f}: {off[k]:.3g} off its path")
            speeds = np.diff(arcs)[keep] / dt[keep]
            if speeds.min() < -1e-6 * scale / step:
                k = int(np.argmin(speeds))
                problems.append(f"mover {i} at t = {mid[k]:.3f}: back along its path")
            accel = np.abs(np.diff(speeds)) / np.diff(mid) if len(speeds) >= 2 else np.zeros(0)
        else:
            v = np.diff(p, axis=0)[keep] / dt[keep, None]
            speeds = np.hypot(v[:, 0], v[:, 1])
            accel = (
                np.hypot(*(np.diff(v, axis=0) / np.diff(mid)[:, None]).T)
                if len(v) >= 2
                else np.zeros(0)
            )
        worst = int(np.argmax(speeds))
        if speeds[worst] > speed_bound * (1 + LIMIT_SLACK) + LIMIT_SLACK:
            problems.append(
                f"mover {i} at t = {mid[worst]:.3f}: speed {speeds[worst]:.4f} "
                f"over {speed_bound:.4f}"
            )
        if len(accel):
            worst = int(np.argmax(accel))
            if accel[worst] > accel_bound * (1 + 1e-3) + LIMIT_SLACK:
                problems.append(
                    f"mover {i} at t = {mid[worst]:.3f}: acceleration {accel[worst]:.4f} "
                    f"over {accel_bound:.4f}"
                )
    return problems


def simulation_contacts(result: bs.SimResult) -> list[tuple[float, int]]:
    """(t, obstacle) of the contact the simulation itself reported (it stops at the first
    one): the fallback when shapely is missing, not an independent check."""
    return [
        (float(e["t"]), int(e["obstacle"]) if e["obstacle"] is not None else -1)
        for e in result.events
        if e["kind"] == "collision"
    ]


def fleet_least_gap(
    fleet: bs.Fleet, result: bs.FleetPlan, dt: float = 0.02
) -> tuple[float, float, tuple[int, int]] | None:
    """The least gap (shapely) between two robots of a planned fleet, over their ways
    sampled every ``dt`` at the same moments (each standing at its start before it
    leaves and at its goal from its arrival), with when and which two; ``None`` for a
    fleet of one or an unsolved plan. Between samples two robots may close by what both
    move in ``dt``."""
    from shapely import STRtree

    if not result.solved or len(fleet) < 2:
        return None
    ways = []
    for i, r in enumerate(result.robots):
        way = r.trajectory(dt)
        assert way is not None
        ways.append((fleet.member(i).robot, way))
    end = max(float(w["t"][-1]) for _, w in ways)
    best: tuple[float, float, tuple[int, int]] = (math.inf, 0.0, (0, 0))
    for tt in np.arange(0.0, end + dt, dt):
        shapes = []
        for robot, w in ways:
            k = min(int(np.searchsorted(w["t"], tt)), len(w["t"]) - 1)
            shapes.append(footprint_polygon((w["x"][k], w["y"][k], w["theta"][k]), robot))
        tree = STRtree(shapes)
        reach = 1.0 + best[0] if math.isfinite(best[0]) else 5.0
        for a, shape in enumerate(shapes):
            for b in tree.query(shape.buffer(reach)):
                if b > a:
                    gap = shape.distance(shapes[b])
                    if gap < best[0]:
                        best = (gap, float(tt), (a, int(b)))
    return best
