"""Traffic that reacts (docs/method.md §4.6): an IDM driver behind a robot that stands
stops at its standstill gap where a replayed one drives into it, judged by shapely on the
record of the run; every reactive mover stays within its limits; a study sweeps the
behaviour beside `replay`; bad fields are refused by name."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import pytest
from bumpsurf_rs import study
from bumpsurf_rs.study.contacts import (
    footprint_polygon,
    reactive_bounds,
    reactive_limits,
    shapely_collisions,
)

shapely = pytest.importorskip("shapely")

SMALL = Path(__file__).parent / "studies" / "small.toml"


def corridor(behaviour: str, robot_scale: float = 1.0) -> dict[str, Any]:
    """A corridor 1.2 robot lengths wide (too narrow to pass anything), a car parked at
    x = 10 ahead of the robot, and a mover from behind at 2 per second: the robot stands
    behind the car, the mover comes up behind it."""
    k = robot_scale
    half = 0.3 * k  # wide enough not to be filled (twice the robot's width), too narrow to pass
    mover: dict[str, Any] = {"x": -2.0, "y": 6.0, "theta": 0.0, "speed": 2.0}
    if behaviour != "replay":
        mover["behaviour"] = behaviour
    return {
        "world": {"xmin": 0, "ymin": 0, "xmax": 60, "ymax": 12},
        "robot": {
            "length": 0.5 * k,
            "width": 0.25 * k,
            "wheelbase": 0.35 * k,
            "rear_overhang": 0.075 * k,
            "max_steer": 0.5,
            "speed": 1.0,
            "max_speed": 2.0,
            "max_accel": 1.0,
            "max_decel": 2.0,
            "sensor_range": 7.0,
        },
        "start": {"x": 2, "y": 6, "theta": 0},
        "goal": {"x": 40, "y": 6, "theta": 0},
        "planner": {"population": 40, "generations": 40, "seed": 3, "d_safe": 0.02},
        "sim": {"t_max": 12.0},
        "static_obstacles": [
            {"polygon": [[0, 0], [60, 0], [60, 6 - half], [0, 6 - half]]},
            {"polygon": [[0, 6 + half], [60, 6 + half], [60, 12], [0, 12]]},
        ],
        "moving_obstacles": [{"x": 10.0, "y": 6.0, "theta": 0.0, "speed": 0.0}, mover],
    }


@pytest.mark.parametrize("scale", [1.0, 1.3])
def test_an_idm_driver_stops_behind_a_robot_that_stands_where_a_replayed_one_drives_in(
    scale: float,
) -> None:
    replayed = bs.Scenario.from_dict(corridor("replay", scale))
    run = bs.simulate(replayed)
    assert [i for _, i in shapely_collisions(replayed, run)][:1] == [1]

    reactive = bs.Scenario.from_dict(corridor("idm", scale))
    run = bs.simulate(reactive)
    assert shapely_collisions(reactive, run) == []
    assert run.outcome == "timeout"  # the corridor is closed: the robot cannot get past
    assert reactive_limits(reactive, run) == []
    # the driver slows down behind the robot (which, not counting on the reaction, creeps
    # on towards the parked car as it comes) and keeps at least half its standstill gap
    # (0.4 of its length, the robot's) from it, by shapely
    robot = dict(reactive.robot)
    tr, track = run.trajectory, run.obstacles[1]
    assert list(track["t"]) == list(tr["t"])  # recorded at every step
    driver = np.hypot(np.diff(track["x"]), np.diff(track["y"])) / np.diff(track["t"])
    assert 1.9 < driver.max() <= 2.0 + 1e-9 and driver[len(driver) // 3 :].max() < 0.5
    gaps = [
        footprint_polygon((tr["x"][k], tr["y"][k], tr["theta"][k]), robot).distance(
            footprint_polygon((track["x"][k], track["y"][k], track["theta"][k]), robot)
        )
        for k in range(len(tr["t"]))
    ]
    assert min(gaps) > 0.5 * 0.4 * robot["length"]


def test_the_limits_a_reactive_mover_is_held_to_come_from_the_file_and_its_defaults() -> None:
    d = corridor("idm")
    d["moving_obstacles"][1]["idm"] = {"max_decel": 3.0}
    s = bs.Scenario.from_dict(d)
    assert reactive_bounds(s, 1) == (2.0, 3.0)
    d["moving_obstacles"][1] = {
        "behaviour": "social_force",
        "trajectory": [{"t": 0, "x": 1, "y": 1, "theta": 0}, {"t": 2, "x": 3, "y": 1, "theta": 0}],
    }
    s = bs.Scenario.from_dict(d)
    assert reactive_bounds(s, 1) == (pytest.approx(1.3), 1.5)


def test_a_study_puts_replay_and_idm_side_by_side(tmp_path: Path) -> None:
    spec = study.load_spec(SMALL).to_dict()
    spec["worlds"]["kinds"] = ["sparse"]
    spec["worlds"]["count"] = 1
    spec["trials_per_world"] = 3
    spec["grid"] = {"movers.behaviour": ["replay", "idm"]}
    del spec["movers"]["behaviour"]  # set in one place: the grid
    done = study.run_study(study.StudySpec.from_dict(spec), tmp_path, workers=1, progress=False)
    rows = done.table.to_pylist()
    by = {b: [r for r in rows if r["mover_behaviour"] == b] for b in ("replay", "idm")}
    assert [len(v) for v in by.values()] == [3, 3]
    assert all(r["movers.behaviour"] == r["mover_behaviour"] for r in rows)
    # the same worlds and placements: the movers differ only in how they move
    assert [r["mover_kinds"] for r in by["replay"]] == [r["mover_kinds"] for r in by["idm"]]
    assert all(r["mover_limits_broken"] is None for r in by["replay"])
    assert all(r["mover_limits_broken"] == 0 for r in by["idm"] if r["outcome"] != "no_path")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"movers": {"behaviour": "reactive"}}, "movers.behaviour: must be one of"),
        (
            {"grid": {"movers.behaviour": ["idm", "walk"]}, "movers": {"count": [1, 2]}},
            "grid.movers.behaviour[1]: must be",
        ),
        (
            {"grid": {"movers.behaviour": ["idm"]}, "movers": {"behaviour": "idm"}},
            "grid.movers.behaviour: is also set in [movers]",
        ),
    ],
)
def test_a_bad_behaviour_in_a_study_spec_is_named(change: dict[str, Any], message: str) -> None:
    spec = study.load_spec(SMALL).to_dict()
    spec.update(change)
    with pytest.raises(study.SpecError, match=re.escape(message)):
        study.StudySpec.from_dict(spec)
