"""Runs among recorded traffic (CommonRoad) and pedestrians (ETH/UCY), each checked by
the shapely oracle with the movers placed from the scenario file's own trajectories, every
contact told apart by the robot's speed then (and one at t = 0, where the run begins in
contact, on its own). Shared by ``test_real_runs.py`` and
``benches/real_data.py``."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import bumpsurf_rs as bs
import numpy as np
from bumpsurf_rs.study.contacts import reactive_bounds, reactive_limits, reacts
from bumpsurf_rs.study.encounters import Behaviour, with_behaviour
from test_sim import shapely_collisions

DATA = Path(__file__).resolve().parents[2] / "data"
COMMONROAD = sorted((DATA / "commonroad").glob("*.xml"))
ETHUCY = ("biwi_eth", "crowds_zara01")

#: Robot routes through each pedestrian scene, ``(start, goal)`` as ``(x, y, theta)`` in
#: metres: one with the main flow of walkers (along x, at the median height of the
#: tracks) and one across it.
ETHUCY_ROUTES: dict[
    str, dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]]
] = {
    "biwi_eth": {
        "along": ((-5.0, 5.4, 0.0), (12.0, 5.4, 0.0)),
        "across": ((3.0, 0.0, math.pi / 2), (3.0, 10.5, math.pi / 2)),
    },
    "crowds_zara01": {
        "along": ((1.0, 4.8, 0.0), (14.0, 4.8, 0.0)),
        "across": ((7.0, 1.0, math.pi / 2), (7.0, 9.5, math.pi / 2)),
    },
}


@dataclass
class Run:
    """One simulated run and what the oracle found."""

    label: str
    mode: str
    outcome: str
    #: how the movers moved: ``replay`` or the reactive behaviour (docs/method.md §4.6)
    behaviour: str
    reached_goal: bool
    reported_collision: bool
    contacts_moving: list[tuple[float, int]] = field(default_factory=list)
    contacts_stopped: list[tuple[float, int]] = field(default_factory=list)
    #: contacts at t = 0: a pedestrian on the start pose as the run begins (the caller's
    #: start and offset put it there), which no decision can avoid
    contacts_at_start: list[tuple[float, int]] = field(default_factory=list)
    #: contacts while moving with a mover that appeared (its first recorded point) less
    #: than the robot's stopping time then (its speed then / max_decel, plus a step)
    #: before: braking at once when it entered the recording would not have brought the
    #: robot to rest before it, and no sensing sees it earlier
    appeared_too_late: list[tuple[float, int]] = field(default_factory=list)
    #: contacts while the robot stands with a reacting mover that appeared less than its
    #: own stopping time (its first recorded speed / its max_accel) before: it entered
    #: the recording too fast and too near to stop short of the robot by its bound
    stopped_appeared_too_late: list[tuple[float, int]] = field(default_factory=list)
    unavoidable: str | None = None
    events: dict[str, int] = field(default_factory=dict)
    movers: int = 0
    elapsed_s: float = 0.0


def ethucy_scenario(name: str, route: str, time_offset: float) -> bs.Scenario:
    start, goal = ETHUCY_ROUTES[name][route]
    return bs.io.from_ethucy(DATA / "ethucy" / f"{name}.txt", start, goal, time_offset=time_offset)


def simulate_checked(
    scenario: bs.Scenario, label: str, mode: str, behaviour: Behaviour = "replay"
) -> Run:
    """Simulates ``scenario`` in decision mode ``mode``, its movers moving by
    ``behaviour``, and checks it with the oracle (a reactive mover on its record, within
    its limits)."""
    s = with_behaviour(scenario, behaviour).replace({"decision": {"mode": mode}})
    r = bs.simulate(s)
    tr = r.trajectory
    broken = reactive_limits(s, r)
    assert not broken, f"{label} {mode}: {broken[:3]}"
    run = Run(
        label=label,
        mode=mode,
        behaviour=behaviour,
        outcome=r.outcome,
        reached_goal=r.reached_goal,
        reported_collision=r.collided,
        unavoidable=r.unavoidable["detail"] if r.unavoidable else None,
        movers=len(s.moving_obstacles),
        elapsed_s=r.elapsed_s,
    )
    for t, i in shapely_collisions(s, r):
        k = int(np.argmin(np.abs(tr["t"] - t)))
        if t == 0.0:
            run.contacts_at_start.append((t, i))
        elif tr["v"][k] > 1e-9:
            run.contacts_moving.append((t, i))
            # braking at once from the moment the mover entered the data (at the speed
            # the robot had then) would not have brought the robot to rest before it
            points = s.moving_obstacles[i].get("trajectory")
            if points is not None:
                appeared = points[0]["t"]
                at = int(np.argmin(np.abs(tr["t"] - appeared)))
                stopping = tr["v"][at] / s.robot["max_decel"] + s.sim["dt"]
                if t - appeared < stopping:
                    run.appeared_too_late.append((t, i))
        else:
            run.contacts_stopped.append((t, i))
            m = s.moving_obstacles[i]
            points = m.get("trajectory")
            if reacts(dict(m)) and points is not None and len(points) > 1:
                first, second = points[0], points[1]
                speed = math.hypot(second["x"] - first["x"], second["y"] - first["y"]) / (
                    second["t"] - first["t"]
                )
                if t - first["t"] < speed / reactive_bounds(s, i)[1]:
                    run.stopped_appeared_too_late.append((t, i))
    for e in r.events:
        run.events[e["kind"]] = run.events.get(e["kind"], 0) + 1
    return run
