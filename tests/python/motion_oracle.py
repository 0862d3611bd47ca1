"""Independent checks of a simulated run's motion and event log: nothing here calls
bumpsurf's geometry or reads the simulation's own speed column.

The robot moves only by driving (docs/method.md §4, the executor): between two recorded
poses its reference point covers at most ``max_speed`` times the time between them, and
its heading turns by at most the steering limit's curvature times the way covered.
``conftest.py`` applies :func:`assert_drivable_run` to every run a test simulates.
"""

from __future__ import annotations

import math
import typing
from typing import Any

import numpy as np
from bumpsurf_rs import types

#: Rounding allowed on top of the bounds (world units and radians): the poses are sampled
#: along splines whose arc length is itself computed.
SLACK = 1e-6

#: The heading step allowed where a new route is spliced in (radians): its sampled heading
#: at the junction may differ from the old route's by up to about a sample's turn, seen as
#: a turn on the spot when the robot barely moves (up to 0.016 in the tests' runs, at
#: 9d901dc as now). Not yet removed from the routes; a larger step is a fault.
SPLICE_TURN = 0.03

#: Each event kind's ``TypedDict`` in ``bumpsurf_rs.types``.
EVENT_TYPES: dict[str, Any] = {}
for _cls in typing.get_args(types.EventDict):
    for _kind in typing.get_args(typing.get_type_hints(_cls)["kind"]):
        EVENT_TYPES[_kind] = _cls


def implied_motion(trajectory: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """From successive poses alone: the time between them, the straight distance covered
    and the heading turned (the shorter way round)."""
    t = np.asarray(trajectory["t"], dtype=float)
    x = np.asarray(trajectory["x"], dtype=float)
    y = np.asarray(trajectory["y"], dtype=float)
    theta = np.asarray(trajectory["theta"], dtype=float)
    dt = np.diff(t)
    chord = np.hypot(np.diff(x), np.diff(y))
    turn = np.abs(np.remainder(np.diff(theta) + math.pi, 2 * math.pi) - math.pi)
    return dt, chord, turn


def assert_drivable_motion(robot: dict[str, Any], trajectory: dict[str, Any]) -> None:
    """No recorded step is faster than ``max_speed`` or sharper than the steering limit.

    A chord is never longer than the arc driven, so ``chord <= max_speed * dt`` holds for
    any motion at most that fast. Along an arc of curvature at most ``k`` the heading turns
    by at most ``k * arc``, and an arc of turn ``phi`` is at most ``chord * (phi / 2) /
    sin(phi / 2)`` long: so ``turn <= k * chord * (phi/2) / sin(phi/2)``, checked with the
    turn itself as ``phi``, plus the heading step of a splice (``SPLICE_TURN``)."""
    dt, chord, turn = implied_motion(trajectory)
    assert np.all(dt >= 0.0), "time runs backwards"
    max_speed = float(robot["max_speed"])
    fast = chord > max_speed * dt + SLACK
    assert not fast.any(), (
        f"the robot moved {chord[fast][0]:.4f} in {dt[fast][0]:.4f} s at step "
        f"{int(np.argmax(fast))} (t = {trajectory['t'][int(np.argmax(fast))]:.2f} s): faster "
        f"than max_speed = {max_speed}"
    )
    kappa = math.tan(float(robot["max_steer"])) / float(robot["wheelbase"])
    half = np.maximum(turn / 2.0, 1e-12)
    arc_bound = chord * np.where(turn > 1e-9, half / np.sin(np.minimum(half, 1.5)), 1.0)
    sharp = turn > kappa * arc_bound * (1.0 + 1e-6) + SPLICE_TURN
    assert not sharp.any(), (
        f"the robot turned {turn[sharp][0]:.4f} rad over {chord[sharp][0]:.4f} at step "
        f"{int(np.argmax(sharp))}: sharper than the steering limit (curvature {kappa:.3f})"
    )


def assert_typed_events(events: list[Any]) -> None:
    """Every event has the fields of its kind's ``TypedDict``, and no others."""
    for e in events:
        cls = EVENT_TYPES.get(e["kind"])
        assert cls is not None, f"unknown event kind {e['kind']!r}"
        assert set(e) == set(typing.get_type_hints(cls)), (e["kind"], sorted(e))


def assert_drivable_run(robot: dict[str, Any], run: Any) -> None:
    """The motion oracle and the typed event log, for one run."""
    assert_drivable_motion(robot, run.trajectory)
    assert_typed_events(run.events)
