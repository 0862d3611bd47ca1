"""Fleets whose robots each decide alone (docs/fleet.md), judged by shapely.

Every robot's rectangle is rebuilt from the fleet file and the runs' trajectories at every
recorded moment (:func:`bumpsurf_rs.study.fleets.judge_fleet_run`); the simulation's own
contact check is not consulted.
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
from bumpsurf_rs.study.contacts import footprint_polygon, walls
from bumpsurf_rs.study.fleets import judge_fleet_run, random_fleet

ROOT = Path(__file__).resolve().parents[2]
CLCBS = ROOT / "data" / "clcbs"


def pose(x: float, y: float, theta: float) -> dict[str, float]:
    return {"x": x, "y": y, "theta": theta}


def fleet_of(robots: list[dict[str, Any]], **extra: Any) -> bs.Fleet:
    return bs.Fleet.from_dict(
        {
            "world": {"xmin": 0, "ymin": 0, "xmax": 20, "ymax": 20},
            "robot": {
                "length": 1.0,
                "width": 0.5,
                "wheelbase": 0.7,
                "rear_overhang": 0.15,
                "max_steer": 0.6,
            },
            "robots": robots,
            "planner": {"generations": 40},
            **extra,
        }
    )


CROSSING = [
    {"start": pose(2, 10, 0), "goal": pose(18, 10, 0)},
    {"start": pose(10, 2, math.pi / 2), "goal": pose(10, 18, math.pi / 2)},
]


def assert_clear(fleet: bs.Fleet, run: bs.FleetRun) -> None:
    verdict = judge_fleet_run(fleet, run)
    assert verdict.robots_moving == [], verdict.robots_moving
    assert verdict.robots_standing == [], verdict.robots_standing
    assert verdict.others == [], verdict.others
    assert run.first_contact is None, run.first_contact


def kinds_of(run: bs.SimResult) -> list[str]:
    return [str(e["kind"]) for e in run.events]


def test_two_robots_meeting_at_a_crossing_at_once_one_gives_way() -> None:
    # both reach the middle at the same moment: the tie goes to the first robot, which
    # drives on; the second slows down for it (the reciprocal rules, docs/fleet.md)
    fleet = fleet_of(CROSSING)
    run = bs.simulate_fleet(fleet)
    assert run.all_at_goal, run.outcome_line()
    assert_clear(fleet, run)
    first, second = run.robots
    assert first.time_to_goal is not None and second.time_to_goal is not None
    assert first.time_to_goal < second.time_to_goal
    gave_way = {"emergency_brake", "decelerate"}
    assert gave_way & set(kinds_of(second)), kinds_of(second)
    assert not gave_way & set(kinds_of(first)), kinds_of(first)
    assert run.makespan == max(first.time_to_goal, second.time_to_goal)
    assert run.flowtime == pytest.approx(first.time_to_goal + second.time_to_goal)


def test_two_robots_swapping_ends_head_on_pass_each_other() -> None:
    fleet = fleet_of(
        [
            {"start": pose(2, 10, 0), "goal": pose(18, 10, 0)},
            {"start": pose(18, 10.2, math.pi), "goal": pose(2, 10.2, math.pi)},
        ]
    )
    run = bs.simulate_fleet(fleet)
    assert run.all_at_goal, run.outcome_line()
    assert_clear(fleet, run)
    # they passed: each ended on the other's side
    for r, end_x in zip(run.robots, (18, 2), strict=True):
        assert abs(float(r.trajectory["x"][-1]) - end_x) < 1e-6


@pytest.mark.parametrize("name", ["crossing", "head_on", "narrow_gap"])
def test_a_fleet_of_one_runs_as_the_robot_alone(name: str) -> None:
    scenario = bs.Scenario.load(ROOT / "scenarios" / f"{name}.json").replace(
        {"planner": {"generations": 40}}
    )
    alone = bs.simulate(scenario)
    run = bs.simulate_fleet(bs.Fleet.of_one(scenario))

    def timeless(d: Any) -> Any:
        if isinstance(d, dict):
            return {
                k: timeless(v)
                for k, v in d.items()
                if k not in ("elapsed_s", "planning_ms", "detail", "summary")
            }
        if isinstance(d, list):
            return [timeless(x) for x in d]
        return d

    assert timeless(run.robots[0].to_dict()) == timeless(alone.to_dict())
    assert run.deadlock is None and run.movers == len(scenario.moving_obstacles)


def test_a_reacting_mover_sees_every_robot_of_the_fleet() -> None:
    # a driver along the first robot's line, 5 behind it (room to brake for a robot
    # that starts at rest): it follows the robots, never touching one (the stop check of
    # every driver sees every robot)
    mover = {
        "x": -3.0,
        "y": 10,
        "theta": 0.0,
        "speed": 1.5,
        "t0": 0.0,
        "behaviour": "idm",
    }
    fleet = fleet_of(CROSSING, moving_obstacles=[mover])
    run = bs.simulate_fleet(fleet)
    assert_clear(fleet, run)
    assert run.movers == 1
    # the robots are movers 1 and 2 in each other's runs, never in their own
    assert len(run.robots[0].obstacles) == 3
    assert len(run.robots[0].obstacles[1]["t"]) == 0
    assert len(run.robots[0].obstacles[2]["t"]) > 0


#: Random fleets of 2 to 8 robots in every random world kind, at the study's robot size
#: and 1.6 times it, with two movers each in the second half.
RANDOM_FLEETS = [
    (kind, 200 + i, 2 + i % 7, 1.0 if i < len(bs.random_kinds()) else 1.6, 0 if i % 2 else 2)
    for i, kind in enumerate(bs.random_kinds() * 2)
]


def test_a_robot_boxed_in_at_both_ends_backs_out_and_in_among_crossing_robots() -> None:
    # robot 0 faces the west border at its start and has its back to the east one at its
    # goal: no forward path leaves or reaches them; the other two cross its legs
    robots = [
        {"start": pose(1.2, 10, math.pi), "goal": pose(18.8, 6, math.pi)},
        {"start": pose(3, 2, math.pi / 2), "goal": pose(3, 18, math.pi / 2)},
        {"start": pose(16, 18, -math.pi / 2), "goal": pose(16, 2, -math.pi / 2)},
    ]
    fleet = fleet_of(robots)
    run = bs.simulate_fleet(fleet)
    assert run.all_at_goal, run.outcome_line()
    assert_clear(fleet, run)
    boxed = run.robots[0]
    legs = [e for e in boxed.events if e["kind"] == "leg"]
    assert [e["reversing"] for e in legs] == [True, False, True]
    tr = boxed.trajectory
    backing = tr["v"] < 0.0
    first_motion = tr["v"][np.flatnonzero(tr["v"])[0]]
    assert first_motion < 0.0 and backing.sum() > 10
    # while it backs it moves against its heading, which stays the start's or the goal's
    step = np.stack([np.diff(tr["x"]), np.diff(tr["y"])], axis=1)
    heading = np.stack([np.cos(tr["theta"][:-1]), np.sin(tr["theta"][:-1])], axis=1)
    along = (step * heading).sum(axis=1)
    moving_back = backing[:-1] & (np.abs(tr["v"][1:]) > 1e-6)
    assert (along[moving_back] < 0.0).all()
    assert np.cos(tr["theta"][backing]).max() < -0.999
    # it ends at its goal pose, at rest
    end = (tr["x"][-1], tr["y"][-1])
    assert math.dist(end, (18.8, 6)) < 1e-6 and tr["v"][-1] == 0.0
    # the legs begin at rest where the one before ended
    for e in legs[1:]:
        k = int(np.searchsorted(tr["t"], e["t"] - 1e-9))
        assert tr["v"][k] == 0.0


def test_a_robot_boxed_in_at_both_ends_deciding_alone_turns_out_backing_on_an_arc() -> None:
    # CL-CBS's instance: agent8 starts 1 from the right border facing it, a disc 1.8
    # behind its back; no straight leg frees it, a backing arc does (docs/fleet.md,
    # "turning in several moves")
    path = CLCBS / "map50by50/agents10/obstacle/map_50by50_obst25_agents10_ex4.yaml"
    fleet = bs.io.from_clcbs(path)
    run = bs.simulate_fleet(fleet)
    assert run.all_at_goal, run.outcome_line()
    assert_clear(fleet, run)
    boxed = run.robots[8]
    legs = [e for e in boxed.events if e["kind"] == "leg"]
    assert legs[0]["reversing"] is True
    tr = boxed.trajectory
    first_leg = tr["t"] <= legs[1]["t"]
    # it backs first, its heading turning as it does, and the rectangle it sweeps keeps
    # d_safe from the discs and the border (shapely)
    assert tr["v"][first_leg].min() < 0.0 and tr["v"][first_leg].max() <= 0.0
    assert np.ptp(np.unwrap(tr["theta"][first_leg])) > 0.3
    d = fleet.to_dict()
    clear_of = walls(d)
    robot = fleet.member(8).robot
    for j in np.flatnonzero(first_leg):
        pose = (tr["x"][j], tr["y"][j], tr["theta"][j])
        gap = footprint_polygon(pose, robot).distance(clear_of)
        assert gap >= d["planner"]["d_safe"] - 1e-4, (tr["t"][j], gap)


def test_a_standoff_is_broken_by_planning_together_from_where_the_robots_stand() -> None:
    # a random fleet of four large robots and two movers whose robots deciding alone stand
    # in a standoff (a deadlock before standoffs were planned from, though planning the
    # fleet together from its starts solves it)
    fleet = random_fleet("sparse", 5030, 4, 1.6, 2)
    run = bs.simulate_fleet(fleet)
    assert run.all_at_goal, run.outcome_line()
    assert run.deadlock is None
    assert_clear(fleet, run)
    scheduled = [r for r in run.robots if any(e["kind"] == "schedule" for e in r.events)]
    assert len(scheduled) >= 2
    for r in scheduled:
        taken = next(e for e in r.events if e["kind"] == "schedule")
        # taken while standing, departing then or later
        k = int(np.searchsorted(r.trajectory["t"], taken["t"] - 1e-9))
        assert abs(r.trajectory["v"][k]) < 0.05 and taken["depart"] >= taken["t"]
        # one record a moment: the schedule goes on from the step it was taken in
        assert np.all(np.diff(r.trajectory["t"]) > 0.0)
        # it arrives about when it is due (it tracks its timetable)
        assert r.time_to_goal is not None
        assert abs(r.time_to_goal - taken["arrival"]) < 2.0, (r.time_to_goal, taken)
        # every leg of the schedule begins at rest
        for e in r.events:
            if e["kind"] == "leg" and e["t"] > taken["t"]:
                k = int(np.searchsorted(r.trajectory["t"], e["t"] - 1e-9))
                assert r.trajectory["v"][k] == 0.0


def test_robots_on_a_schedule_pass_in_its_order_and_keep_it() -> None:
    # a random fleet of eight large robots and two movers in which, braking for one
    # another's reach, robots on a schedule planned from a standoff lost it three times
    # (nose to nose, each stopped for the other) and ended in a deadlock; in the
    # schedule's order (docs/fleet.md) one standoff is broken and every robot with a way
    # arrives, one waiting where another is to pass first
    fleet = random_fleet("nonconvex", 5104, 8, 1.6, 2)
    run = bs.simulate_fleet(fleet)
    assert run.deadlock is None, run.deadlock
    verdict = judge_fleet_run(fleet, run)
    assert verdict.robots_moving == [] and verdict.robots_standing == []
    assert verdict.unflagged == [], verdict.unflagged
    scheduled = [r for r in run.robots if "schedule" in kinds_of(r)]
    assert len(scheduled) >= 2
    # one schedule each: planned once, never lost
    assert all(kinds_of(r).count("schedule") == 1 for r in scheduled)
    assert all(r.outcome == "reached_goal" for r in scheduled)
    holds = [e for r in scheduled for e in r.events if e.get("why") == "keeps_order"]
    assert holds, "no robot waited for another to pass first"


def test_random_fleets_deciding_alone_never_touch_while_moving() -> None:
    at_goal, with_path = 0, 0
    for kind, seed, n, scale, movers in RANDOM_FLEETS:
        fleet = random_fleet(kind, seed, n, scale, movers)
        run = bs.simulate_fleet(fleet)
        verdict = judge_fleet_run(fleet, run)
        where = (kind, seed, n, scale, run.outcome_line())
        # no two robots touch, and no contact with anything else goes unflagged
        assert verdict.robots_moving == [], (where, verdict.robots_moving)
        assert verdict.robots_standing == [], (where, verdict.robots_standing)
        assert verdict.unflagged == [], (where, verdict.unflagged)
        at_goal += sum(r.outcome == "reached_goal" for r in run.robots)
        # a robot without a path says so, and stands at its start for the whole run
        for r in run.robots:
            if r.outcome == "no_path":
                assert not r.global_plan.feasible and r.global_plan.reason, where
                assert len(r.trajectory["t"]) == 0
        with_path += sum(r.outcome != "no_path" for r in run.robots)
        # a deadlock says why planning together from where the robots stood broke none
        assert run.deadlock is None or run.deadlock["why"], where
    # a robot whose poses no forward path joins, even backing out of its start or into its
    # goal, stands at its start (no_path): of the others, 33 of 51 arrive today, the rest
    # in deadlocks that planning together from where the robots stood could not break (a
    # goal taken by a robot standing for good, robots that cannot pass one another;
    # docs/fleet.md measures the shares on many more fleets); the test asks for half
    assert at_goal >= 0.5 * with_path, (at_goal, with_path)


def test_the_cli_simulates_a_fleet_file(tmp_path: Path) -> None:
    file = tmp_path / "fleet.json"
    file.write_text(fleet_of(CROSSING).to_json())
    out = tmp_path / "run.json"
    done = subprocess.run(
        [sys.executable, "-m", "bumpsurf_rs", "simulate", str(file), "-o", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "fleet: 2 of 2 robots at their goals" in done.stdout
    saved = json.loads(out.read_text())
    assert saved["all_at_goal"] and len(saved["robots"]) == 2
    assert saved["robots"][1]["run"]["outcome"] == "reached_goal"
    # a saved single robot's plan is refused for a fleet file, naming the option
    plan = tmp_path / "plan.json"
    plan.write_text("{}")
    refused = subprocess.run(
        [sys.executable, "-m", "bumpsurf_rs", "simulate", str(file), "--plan", str(plan)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert refused.returncode == 2 and "--plan" in refused.stderr, refused.stderr
