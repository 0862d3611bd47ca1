"""Fleets planned together (docs/fleet.md), judged by independent libraries.

shapely measures every pair of robots' rectangles along their ways in time, and every
robot's rectangle against the obstacle discs; scipy's B-spline checks that a robot drives
the path its plan reports. The plan's own certificate is not consulted.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import pytest
from bumpsurf_rs.study.contacts import fleet_least_gap, footprint_polygon, walls
from bumpsurf_rs.study.fleets import random_fleet
from scipy.interpolate import BSpline
from shapely.geometry import Polygon
from shapely.ops import unary_union

ROOT = Path(__file__).resolve().parents[2]
CLCBS = ROOT / "data" / "clcbs"

#: The judge's sampling of a way in time (s).
DT = 0.02


def instance(path: str) -> Path:
    return CLCBS / path


def judge(fleet: bs.Fleet, result: bs.FleetPlan) -> None:
    """Every robot from its start to its goal on its path within its limits, no two
    closer than d_safe at any sampled moment (less what both can move in half a sample),
    every one clear of the obstacles."""
    d = fleet.to_dict()
    d_safe = d["planner"]["d_safe"]
    obstacles = unary_union([Polygon(o["polygon"]) for o in d["static_obstacles"]])
    for i, r in enumerate(result.robots):
        member = fleet.member(i)
        robot = member.robot
        way = r.trajectory(DT)
        assert way is not None
        t, x, y, th, v = (way[k] for k in ("t", "x", "y", "theta", "v"))
        # from its start to its goal
        s, g = member.start, member.goal
        assert math.hypot(x[0] - s["x"], y[0] - s["y"]) < 1e-9
        assert math.hypot(x[-1] - g["x"], y[-1] - g["y"]) < 1e-6
        assert abs(math.remainder(th[-1] - g["theta"], math.tau)) < 1e-3
        # within its limits: its speed, and the speed the positions imply
        assert np.abs(v).max() <= robot["speed"] + 1e-9
        step = np.hypot(np.diff(x), np.diff(y)) / np.diff(t).clip(1e-12)
        assert step.max() <= robot["speed"] * (1 + 1e-6) + 1e-9
        # its forward leg on the B-spline of its plan's control points (scipy)
        cps = np.asarray(r.plan.control_points)
        knots = np.concatenate([[0, 0], np.linspace(0, 1, len(cps) - 1), [1, 1]])
        curve = BSpline(knots, cps, 2)(np.linspace(0, 1, 4000))
        # the path's leg comes after the moves out of the start
        forward = r.to_dict()["timed"]["legs"][len(r.to_dict()["leave"])]
        assert not forward["reverse"]
        on = (t >= forward["depart"]) & (t <= forward["arrival"])
        off = [
            np.hypot(curve[:, 0] - px, curve[:, 1] - py).min()
            for px, py in zip(x[on], y[on], strict=True)
        ]
        assert max(off) < 0.05, max(off)
        # clear of every obstacle
        if not obstacles.is_empty:
            for j in range(0, len(t), 5):
                assert (
                    footprint_polygon((x[j], y[j], th[j]), robot).distance(obstacles)
                    >= d_safe - 0.02
                )
    # no two robots closer than d_safe at any moment: the plan certifies every moment, so
    # every sampled one must keep it
    least = fleet_least_gap(fleet, result, DT)
    if least is not None:
        gap, at, pair = least
        assert gap >= d_safe - 1e-9, (gap, at, pair)


#: The first three instances of each kind of the 50 x 50 set with 5 agents: every one is
#: planned, every solved one judged.
FIRST_FIVES = [
    f"map50by50/agents5/{kind}/map_50by50_obst{n}_agents5_ex{i}.yaml"
    for kind, n in (("empty", 0), ("obstacle", 25))
    for i in range(3)
]


def test_every_clcbs_fleet_solved_keeps_d_safe_between_every_two_robots() -> None:
    solved = 0
    for path in FIRST_FIVES:
        fleet = bs.io.from_clcbs(instance(path))
        result = bs.plan_fleet(fleet)
        if not result.solved:
            # an honest failure names the robot and why
            assert result.reason and result.reason.startswith("agent"), result.reason
            continue
        solved += 1
        arrivals = [r.arrival for r in result.robots if r.arrival is not None]
        assert result.makespan == max(arrivals) and result.flowtime == pytest.approx(sum(arrivals))
        judge(fleet, result)
    # all 6 solve (docs/fleet.md, "Measured"); the planner may not lose more than one
    assert solved >= 5, solved


#: Random fleets of 2 to 8 robots, one in each random world kind with the study's robot
#: and one with it 1.6 times larger.
RANDOM_FLEETS = [
    (kind, 100 + i, 2 + i % 7, 1.0 if i < len(bs.random_kinds()) else 1.6)
    for i, kind in enumerate(bs.random_kinds() * 2)
]


def test_random_fleets_in_every_world_kind_keep_d_safe_where_solved() -> None:
    solved = 0
    for kind, seed, n, scale in RANDOM_FLEETS:
        fleet = random_fleet(kind, seed, n, scale)
        result = bs.plan_fleet(fleet)
        if not result.solved:
            assert result.reason and result.reason.startswith("robot "), result.reason
            continue
        solved += 1
        judge(fleet, result)
    # prioritised planning is incomplete: 7 of the 12 solve (docs/fleet.md, "Measured")
    assert solved >= 6, solved


def fleet_dict(robots: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "world": {"xmin": 0, "ymin": 0, "xmax": 30, "ymax": 30},
        "robot": {"length": 3, "width": 2, "wheelbase": 2, "rear_overhang": 1, "max_steer": 0.588},
        "robots": robots,
    }


def pose(x: float, y: float, theta: float) -> dict[str, float]:
    return {"x": x, "y": y, "theta": theta}


def test_two_robots_crossing_at_once_are_scheduled_one_after_the_other() -> None:
    # one west to east, one south to north, crossing in the middle at the same moment
    # if both left at once; planned together, the second waits
    fleet = bs.Fleet.from_dict(
        fleet_dict(
            [
                {"start": pose(3, 15, 0), "goal": pose(26, 15, 0)},
                {"start": pose(15, 4, math.pi / 2), "goal": pose(15, 26, math.pi / 2)},
            ]
        )
    )
    result = bs.plan_fleet(fleet)
    assert result.solved, result.reason
    first, second = result.robots
    assert first.depart == 0.0 and second.depart is not None and second.depart > 0.0
    judge(fleet, result)


def test_a_known_mover_crossing_the_way_is_waited_for() -> None:
    # a mover northwards along x = 15 at 2 per second reaches the robot's line when the
    # robot, leaving at once, would be there; planned together, the robot waits for it
    d = fleet_dict([{"start": pose(3, 15, 0), "goal": pose(26, 15, 0)}])
    d["moving_obstacles"] = [{"x": 15, "y": -10, "theta": math.pi / 2, "speed": 2, "t0": 0}]
    fleet = bs.Fleet.from_dict(d)
    result = bs.plan_fleet(fleet)
    assert result.solved, result.reason
    (robot,) = result.robots
    assert robot.depart is not None and robot.depart > 0.0
    way = robot.trajectory(DT)
    assert way is not None
    member = fleet.member(0)
    # the mover's rectangle by its constant velocity, the robot's size (shapely)
    least = min(
        footprint_polygon((x, y, th), member.robot).distance(
            footprint_polygon((15.0, -10.0 + 2.0 * t, math.pi / 2), member.robot)
        )
        for t, x, y, th in zip(way["t"], way["x"], way["y"], way["theta"], strict=True)
    )
    assert least >= fleet.to_dict()["planner"]["d_safe"] - 1e-9, least
    # leaving at once would have met it
    alone = bs.plan_fleet(bs.Fleet.from_dict(fleet_dict(d["robots"])))
    assert alone.solved and alone.robots[0].depart == 0.0


def test_a_reacting_mover_is_refused_for_a_fleet_planned_together() -> None:
    d = fleet_dict([{"start": pose(3, 15, 0), "goal": pose(26, 15, 0)}])
    d["moving_obstacles"] = [
        {"x": 15, "y": -10, "theta": math.pi / 2, "speed": 2, "t0": 0, "behaviour": "idm"}
    ]
    with pytest.raises(bs.ScenarioError, match=r"moving_obstacles\[0\]\.behaviour: .* got \"idm\""):
        bs.plan_fleet(bs.Fleet.from_dict(d))


def test_robots_too_close_at_their_starts_are_refused_naming_both() -> None:
    d = fleet_dict(
        [
            {"start": pose(3, 15, 0), "goal": pose(26, 15, 0)},
            {"start": pose(4, 16, 0), "goal": pose(26, 5, 0)},
        ]
    )
    with pytest.raises(
        bs.ScenarioError, match=r"robots\[1\]\.start: .* overlaps robots\[0\]\.start"
    ):
        bs.Fleet.from_dict(d)


@pytest.mark.parametrize("name", ["narrow_gap", "head_on"])
def test_a_fleet_of_one_plans_as_the_robot_alone(name: str) -> None:
    s = bs.Scenario.load(ROOT / "scenarios" / f"{name}.json")
    alone = bs.plan(s)
    result = bs.plan_fleet(bs.Fleet.of_one(s))
    ours = result.robots[0].plan
    assert np.array_equal(np.asarray(ours.control_points), np.asarray(alone.control_points))
    timeless = [{k: v for k, v in p.to_dict().items() if k != "elapsed_s"} for p in (ours, alone)]
    assert timeless[0] == timeless[1]
    if name == "narrow_gap":
        # nothing else moves: it leaves at once
        assert result.solved and result.robots[0].depart == 0.0
    else:
        # the mover drives down the robot's path: no departure keeps clear of it, and
        # timing is all a fleet planned together changes (the dynamic phase detours)
        assert not result.solved
        assert result.reason is not None and "mover" in result.reason


def test_a_start_facing_the_border_is_left_reversing_and_the_way_backs_straight() -> None:
    # the car 3 below the top border, facing it: it cannot turn forward (docs/fleet.md)
    d = fleet_dict([{"start": pose(20, 27, math.pi / 2), "goal": pose(6, 6, -math.pi / 2)}])
    fleet = bs.Fleet.from_dict(d)
    result = bs.plan_fleet(fleet)
    assert result.solved, result.reason
    r = result.robots[0]
    (out,) = r.to_dict()["leave"]
    assert out["reverse"] and out["curvature"] == 0.0 and out["to"][1] < 27
    way = r.trajectory(DT)
    assert way is not None
    # backing: y falls while the heading stays north, then the forward leg
    backing = way["t"] <= r.to_dict()["timed"]["legs"][0]["arrival"]
    assert np.all(np.abs(np.asarray(way["theta"])[backing] % math.tau - math.pi / 2) < 1e-9)
    assert np.all(np.diff(np.asarray(way["y"])[backing]) <= 1e-12)
    # its speed negative while it backs, as a run's trajectory gives it
    v = np.asarray(way["v"])
    assert v[backing].min() < 0.0 and np.all(v[backing] <= 0.0) and np.all(v[~backing] >= 0.0)
    judge(fleet, result)


def test_a_start_boxed_in_at_both_ends_is_left_by_a_turn() -> None:
    # CL-CBS's instance: agent8 starts 1 from the right border facing it, a disc 1.8
    # behind its back; no straight leg frees it (docs/fleet.md, "turning in several moves")
    path = "map50by50/agents10/obstacle/map_50by50_obst25_agents10_ex4.yaml"
    fleet = bs.io.from_clcbs(instance(path))
    result = bs.plan_fleet(fleet)
    assert result.solved, result.reason
    r = result.robots[8]
    moves = r.to_dict()["leave"]
    assert moves and any(m["curvature"] != 0.0 for m in moves)
    assert [m["reverse"] for m in moves[1:]] == [not m["reverse"] for m in moves[:-1]]
    way = r.trajectory(DT)
    assert way is not None
    t, x, y, th, v = (np.asarray(way[k]) for k in ("t", "x", "y", "theta", "v"))
    legs = r.to_dict()["timed"]["legs"]
    # each move driven the way it says, backing with a negative speed
    for move, leg in zip(moves, legs, strict=False):
        on = (t > leg["depart"]) & (t < leg["arrival"])
        assert leg["reverse"] == move["reverse"]
        assert np.all(v[on] < 0.0) if move["reverse"] else np.all(v[on] > 0.0)
    turning = t <= legs[len(moves) - 1]["arrival"]
    # its heading turns on the way out
    assert np.ptp(np.unwrap(th[turning])) > 0.3
    # every sampled rectangle of the turn keeps d_safe from the discs and the border
    d = fleet.to_dict()
    d_safe = d["planner"]["d_safe"]
    clear_of = walls(d)
    robot = fleet.member(8).robot
    for j in np.flatnonzero(turning):
        gap = footprint_polygon((x[j], y[j], th[j]), robot).distance(clear_of)
        assert gap >= d_safe - 1e-4, (t[j], gap)
    judge(fleet, result)


def test_the_cli_imports_a_clcbs_instance_and_plans_it(tmp_path: Path) -> None:
    out = tmp_path / "fleet.json"
    src = instance("map50by50/agents5/empty/map_50by50_obst0_agents5_ex2.yaml")
    cmd = [sys.executable, "-m", "bumpsurf_rs"]
    done = subprocess.run(
        [*cmd, "import", "clcbs", str(src), "-o", str(out)], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(out.read_text())["robots"][0]["name"] == "agent0"
    plan = tmp_path / "plan.json"
    done = subprocess.run([*cmd, "plan", str(out), "-o", str(plan)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("solved: 5 robots")
    assert json.loads(plan.read_text())["solved"] is True
    bad = subprocess.run(
        [*cmd, "import", "clcbs", str(tmp_path / "none.yaml"), "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
