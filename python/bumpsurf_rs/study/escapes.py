"""Whether a contact could have been escaped, judged by replaying simple motions that
know every mover's future. Independent of the simulation's own escape search: it shares
no code with the core, only the scenario file, the global path's control points and the
run's trajectory (shapely does the geometry).

For a run that ends in a contact with mover ``j``, the replay starts from the robot's
state at the moment it first sensed ``j`` (their reference points within the sensor
range, positions recomputed from the scenario) and tries:

- paths: the rest of the global path, and copies of it shifted sideways by 0.35 to 1.5
  world units to either side, each leaving from the robot's pose at that moment (its
  lateral offset from the path and its heading: a robot turned out of the path's line
  is not turned back in place) on a cubic ramp as short as the curvature bound allows;
- speed profiles on each: stop, wait 1-5 s then go at cruise speed, constant speeds of a
  quarter to all of ``max_speed`` (every change at ``max_accel`` / ``max_decel``).

A motion touches something when the robot's rectangle, grown by ``GAP``, meets a mover's
rectangle at its true position (from the scenario, every mover, sensed or not), a static
obstacle, or leaves the world, at any sample ``DT`` apart until the goal or ``HORIZON``.
The growth covers what the sampling could miss: no separation closes faster than 2.5
world units per second here, so between samples a gap shrinks by at most
``2.5 · DT / 2``. A motion that touches nothing is an escape.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

import bumpsurf_rs as bs
from bumpsurf_rs.study import contacts

__all__ = ["escape_existed", "first_sensed", "flagged_before", "last_news"]

OFFSETS = (0.0, 0.35, -0.35, 0.7, -0.7, 1.0, -1.0, 1.5, -1.5)
WAITS = (1.0, 2.0, 3.0, 5.0)
FRACTIONS_OF_MAX_SPEED = (0.25, 0.5, 0.75, 1.0)
DT = 0.01
GAP = 0.025
HORIZON = 30.0
# Beyond this heading relative to the path (rad), the only motion replayed is braking
# straight on: no offset from the path describes the robot's pose.
TURNED_TOO_FAR = 1.3


def quadratic_bspline_poses(
    control_points: NDArray[np.float64], spacing: float
) -> NDArray[np.float64]:
    """Poses ``(x, y, θ)`` along the clamped uniform quadratic B-spline of the control
    points (docs/method.md §2), at most about ``spacing`` apart: each span
    ``P(u) = ½(1-u)² A + (½ + u - u²) B + ½u² C`` of the knot-midpoint form, with the
    clamped ends' first and last spans starting and ending at the end points."""
    p = np.asarray(control_points, dtype=float)
    k = len(p)
    # the midpoint form with the ends pinned: span j runs from M_j to M_{j+1}, where
    # M_0 = P_0, M_{k-2} = P_{k-1} and M_j = (P_j + P_{j+1}) / 2 in between
    mids = np.vstack([p[:1], (p[1:-2] + p[2:-1]) / 2, p[-1:]]) if k > 3 else p[[0, -1]]
    pieces = []
    for j in range(k - 2):
        a, b, c = mids[j], p[j + 1], mids[j + 1]
        chord = np.linalg.norm(b - a) + np.linalg.norm(c - b)
        u = np.linspace(0.0, 1.0, max(2, math.ceil(chord / spacing) + 1))[:, None]
        pts = (1 - u) ** 2 * a + 2 * u * (1 - u) * b + u**2 * c
        tangent = 2 * (1 - u) * (b - a) + 2 * u * (c - b)
        pose = np.column_stack([pts, np.arctan2(tangent[:, 1], tangent[:, 0])])
        pieces.append(pose if j == 0 else pose[1:])
    return np.vstack(pieces)


def mover_polygons(m: dict[str, Any], robot: dict[str, Any], t: NDArray[np.float64]) -> Any:
    """The mover's rectangle at each time (``None`` before it appears), from the file."""
    t0 = m.get("t0", 0.0)
    d = m["speed"] * np.maximum(t - t0, 0.0)
    poses = np.column_stack(
        [
            m["x"] + d * math.cos(m["theta"]),
            m["y"] + d * math.sin(m["theta"]),
            np.full_like(t, m["theta"]),
        ]
    )
    shape = {
        "length": m.get("length") or robot["length"],
        "width": m.get("width") or robot["width"],
        "rear_overhang": robot["rear_overhang"]
        if m.get("rear_overhang") is None
        else m["rear_overhang"],
    }
    polys = rectangles(poses, shape)
    polys[t < t0] = None
    return polys


def rectangles(poses: NDArray[np.float64], shape: dict[str, Any]) -> Any:
    """Rectangles of ``shape`` (length, width, rear_overhang) at poses, as shapely."""
    size = (shape["length"], shape["width"], shape["rear_overhang"])
    x, y, theta = poses[:, 0], poses[:, 1], poses[:, 2]
    return contacts.rectangles(x, y, np.cos(theta), np.sin(theta), size)


def first_sensed(scenario: bs.Scenario, run: bs.SimResult, j: int) -> int | None:
    """The trajectory index at which the robot first had mover ``j`` in sensor range."""
    tr = run.trajectory
    m: dict[str, Any] = dict(scenario.moving_obstacles[j])
    t = np.asarray(tr["t"])
    d = m["speed"] * (t - m.get("t0", 0.0))
    mx, my = m["x"] + d * math.cos(m["theta"]), m["y"] + d * math.sin(m["theta"])
    near = (np.hypot(mx - tr["x"], my - tr["y"]) <= scenario.robot["sensor_range"]) & (
        t >= m.get("t0", 0.0)
    )
    hits = np.flatnonzero(near)
    return int(hits[0]) if hits.size else None


def shifted_paths(
    plan: bs.PlanResult, start: NDArray[np.float64], k_max: float
) -> list[NDArray[np.float64]]:
    """Dense poses of the rest of the global path from the point nearest ``start`` (x, y,
    heading) and of its shifted copies, each leaving from ``start``: the lateral offset
    ``e`` ramps from the robot's (with the slope of its heading relative to the path's)
    to the copy's by a cubic Hermite curve, the shortest of a few spans that keeps the
    curvature bound."""
    base = quadratic_bspline_poses(np.asarray(plan.control_points), spacing=0.01)
    xy = base[:, :2]
    i0 = int(np.argmin(np.hypot(*(xy - start[:2]).T)))
    rest = base[i0:]
    normal = np.column_stack([-np.sin(rest[:, 2]), np.cos(rest[:, 2])])
    e0 = float(np.dot(start[:2] - rest[0, :2], normal[0]))
    turned = math.remainder(float(start[2]) - float(rest[0, 2]), math.tau)
    if abs(turned) >= TURNED_TOO_FAR:
        # turned too far from the path's line for an offset from it to describe
        return []
    slope0 = math.tan(turned)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(rest[:, :2], axis=0).T))])
    paths = []
    for d in OFFSETS:
        shortest = max(
            math.pi * math.sqrt(abs(d - e0) / (2 * k_max)), 2.0 * abs(turned) / k_max, 1e-3
        )
        for slack in (1.0, 1.3, 1.7, 2.2, 3.0, 4.0):
            span = slack * shortest
            u = np.clip(arc / span, 0.0, 1.0)
            ramp = u * u * (3.0 - 2.0 * u)
            e = e0 + (d - e0) * ramp + span * slope0 * u * (1.0 - u) ** 2
            pts = rest[:, :2] + normal * e[:, None]
            step = np.diff(pts, axis=0)
            heading = np.arctan2(step[:, 1], step[:, 0])
            turn = np.angle(np.exp(1j * np.diff(np.concatenate([[start[2]], heading]))))
            ds = np.hypot(*step.T)
            curvature = np.abs(turn) / np.maximum(ds, 1e-12)
            if curvature.max(initial=0.0) <= k_max * 1.02:
                pts[0] = start[:2]
                theta = np.concatenate([[start[2]], heading])
                paths.append(np.column_stack([pts, theta]))
                break
    return paths


def speed_profiles(v0: float, robot: dict[str, Any], n: int) -> list[NDArray[np.float64]]:
    """Distance travelled at each of ``n`` samples ``DT`` apart, for every profile."""
    acc, dec = robot["max_accel"], robot["max_decel"]

    def drive(targets: NDArray[np.float64]) -> NDArray[np.float64]:
        v, out, s = v0, np.empty(n), 0.0
        for k in range(n):
            out[k] = s
            goal = targets[k]
            dv = np.clip(goal - v, -dec * DT, acc * DT)
            s += (v + 0.5 * dv) * DT
            v += dv
        return out

    t = np.arange(n) * DT
    profiles = [drive(np.zeros(n))]
    profiles += [drive(np.where(t < w, 0.0, robot["speed"])) for w in WAITS]
    profiles += [drive(np.full(n, f * robot["max_speed"])) for f in FRACTIONS_OF_MAX_SPEED]
    return profiles


def last_news(scenario: bs.Scenario, run: bs.SimResult, before: float) -> int | None:
    """The trajectory index at which the robot last sensed a mover for the first time
    before time ``before``: from then on it knew every mover it would meet by then."""
    firsts = [first_sensed(scenario, run, j) for j in range(len(scenario.moving_obstacles))]
    t = run.trajectory["t"]
    known = [k for k in firsts if k is not None and t[k] <= before]
    return max(known) if known else None


def escape_existed(
    scenario: bs.Scenario,
    plan: bs.PlanResult,
    run: bs.SimResult,
    j: int,
    since: str = "first_sensed",
) -> bool:
    """Whether some replayed motion touches nothing (needs shapely), replayed from the
    robot's state when it first sensed mover ``j`` (``since="first_sensed"``, the strict
    judge: it knows movers the robot had not sensed yet) or, if later, when it last
    sensed a new mover before the contact with ``j`` (``since="last_news"``: from then
    on the robot knew all it would meet)."""
    import shapely
    from shapely.geometry import Polygon, box

    k = first_sensed(scenario, run, j)
    if since == "last_news" and k is not None:
        t = run.trajectory["t"]
        contact = float(t[-1])
        news = last_news(scenario, run, contact)
        k = max(k, news) if news is not None else k
    if k is None:
        return False
    tr = run.trajectory
    robot: dict[str, Any] = dict(scenario.robot)
    t_start = float(tr["t"][k])
    start = np.array([tr["x"][k], tr["y"][k], tr["theta"][k]])
    n = int(HORIZON / DT)
    times: NDArray[np.float64] = t_start + np.arange(n, dtype=np.float64) * DT
    movers: list[dict[str, Any]] = [dict(m) for m in scenario.moving_obstacles]
    mover_polys = [mover_polygons(m, robot, times) for m in movers]
    world = scenario.to_dict()["world"]
    inside = box(world["xmin"], world["ymin"], world["xmax"], world["ymax"])
    statics = shapely.union_all([Polygon(o["polygon"]) for o in scenario.static_obstacles])
    shapely.prepare(inside)
    shapely.prepare(statics)
    profiles = speed_profiles(float(tr["v"][k]), robot, n)
    motions = [(path, profiles) for path in shifted_paths(plan, start, plan.curvature_limit)]
    if not motions:
        motions = [(braking_line(start, float(tr["v"][k]), robot), profiles[:1])]
    for path, travels in motions:
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path[:, :2], axis=0).T))])
        for travelled in travels:
            # the run ends at the goal: what comes after cannot touch
            m = int(np.searchsorted(travelled, arc[-1]))
            s = travelled[:m]
            poses = np.column_stack(
                [np.interp(s, arc, path[:, c]) for c in range(2)]
                + [np.interp(s, arc, np.unwrap(path[:, 2]))]
            )
            grown = shapely.buffer(rectangles(poses, robot), GAP)
            if not shapely.contains(inside, grown).all():
                continue
            if shapely.intersects(statics, grown).any():
                continue
            if any(shapely.intersects(grown, polys[:m]).any() for polys in mover_polys):
                continue
            return True
    return False


def braking_line(
    start: NDArray[np.float64], v0: float, robot: dict[str, Any]
) -> NDArray[np.float64]:
    """Poses straight on from ``start``, further than braking from ``v0`` takes the robot
    (the stop profile never reaches its end)."""
    length = v0 * v0 / (2.0 * robot["max_decel"]) + 1.0
    d = np.linspace(0.0, length, max(2, math.ceil(length / 0.01) + 1))
    c, s = math.cos(start[2]), math.sin(start[2])
    return np.column_stack([start[0] + d * c, start[1] + d * s, np.full_like(d, start[2])])


def flagged_before(run: bs.SimResult, t_contact: float) -> bool:
    """Whether the run's ``unavoidable`` flag stands and was raised before the contact."""
    raised = [e["t"] for e in run.events if e["kind"] == "unavoidable"]
    return run.unavoidable is not None and bool(raised) and max(raised) <= t_contact
