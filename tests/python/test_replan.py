"""A new global path around what stands in the way (docs/method.md §4.4, "No deadlock").

A world with two passages round an island, one closed by a parked car: the robot that
planned through it plans again, through the other, and arrives; with the other passage
walled up too it waits behind the car and says why, no path invented. Contacts are
judged by shapely on the trajectory, the car's rectangle recomputed from the scenario.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import pytest
from bumpsurf_rs.study.contacts import shapely_collisions
from bumpsurf_rs.study.encounters import add_movers, random_world
from bumpsurf_rs.study.spec import load_spec
from conftest import scenario_dict
from oracle import assert_drivable_and_safe

SAFETY_STUDY = Path(__file__).resolve().parents[2] / "studies" / "safety.toml"

#: the island between the two passages (1 wide, below y = 1 and above y = 4)
ISLAND = [[4.0, 1.0], [8.0, 1.0], [8.0, 4.0], [4.0, 4.0]]


def _world(*walls: list[list[float]], seed: int = 1) -> dict[str, Any]:
    return scenario_dict(
        [ISLAND, *walls],
        world=(0.0, 0.0, 12.0, 5.0),
        start=(1.0, 2.5, 0.0),
        goal=(11.0, 2.5, 0.0),
        planner={"seed": seed},
    )


def _car_across(y_low: float) -> dict[str, Any]:
    """A parked car (1.15 × 0.4) across a passage at x = 6, from ``y_low`` up: it leaves
    no gap the robot fits through."""
    return {
        "x": 6.0,
        "y": y_low,
        "theta": math.pi / 2,
        "speed": 0.0,
        "length": 1.15,
        "width": 0.4,
        "rear_overhang": 0.0,
    }


def _through_upper(poses: Any) -> bool:
    ys = [p[1] for p in poses if 5.5 < p[0] < 6.5]
    return sum(ys) / len(ys) > 2.5


def _replans(run: bs.SimResult, what: str) -> list[dict[str, Any]]:
    """The ``replan`` events of one sort: ``detour``, ``global_path`` or ``no_global_path``."""
    return [dict(e) for e in run.events if e["kind"] == "replan" and e["what"] == what]


def test_a_car_parked_across_the_planned_passage_is_passed_by_the_other() -> None:
    for seed in (1, 2, 3):
        d = _world(seed=seed)
        plan = bs.plan(bs.Scenario.from_dict(d))
        assert plan.feasible
        upper = _through_upper(plan.to_dict()["poses"])
        d["moving_obstacles"] = [_car_across(3.95 if upper else -0.1)]
        scenario = bs.Scenario.from_dict(d)
        run = bs.simulate(scenario, plan=plan)
        replans = _replans(run, "global_path")
        assert replans and replans[0]["around"] == [0], run.events
        assert run.reached_goal, (seed, run.outcome, replans)
        tr = run.trajectory
        driven = list(zip(tr["x"], tr["y"], strict=True))
        assert _through_upper(driven) != upper, seed
        assert shapely_collisions(scenario, run) == []


@pytest.mark.parametrize(
    ("planner", "t_max"),
    [
        # a smaller search: each replan that finds nothing is a tenth of the default's work
        pytest.param({"generations": 100, "population": 100, "max_control_points": 12}, 8.0),
        pytest.param({}, 20.0, id="default-planner", marks=pytest.mark.long),
    ],
)
def test_with_no_other_way_the_robot_waits_behind_the_car_and_says_why(
    planner: dict[str, Any], t_max: float
) -> None:
    d = _world()
    plan = bs.plan(bs.Scenario.from_dict(d))
    upper = _through_upper(plan.to_dict()["poses"])
    # wall up the passage the path does not take: the car then closes the only way
    wall = [[5.5, 4.0], [6.5, 4.0], [6.5, 5.0], [5.5, 5.0]]
    if not upper:
        wall = [[5.5, 0.0], [6.5, 0.0], [6.5, 1.0], [5.5, 1.0]]
    d = _world(wall)
    d["planner"].update(planner)
    plan = bs.plan(bs.Scenario.from_dict(d))
    assert plan.feasible and _through_upper(plan.to_dict()["poses"]) == (not upper)
    d["moving_obstacles"] = [_car_across(-0.1 if upper else 3.95)]
    d["sim"] = {"t_max": t_max}
    scenario = bs.Scenario.from_dict(d)
    run = bs.simulate(scenario, plan=plan)
    assert run.outcome == "timeout" and not run.reached_goal
    assert any(e["around"] == [0] for e in _replans(run, "no_global_path")), run.events
    assert shapely_collisions(scenario, run) == []
    # it stands short of the car, in the passage's mouth
    assert max(run.trajectory["x"]) < 6.0


def test_a_robot_that_pulled_over_short_of_a_parked_car_looks_again_and_arrives() -> None:
    """Trial 8356 of the safety study: a mover from behind gone, a car parked ahead in a
    15 x 5 world. The robot pulls over short of the car and stands; that escape is let
    go once it has stood a while, and the robot plans a new global path round the car.
    (It used to stand there until ``t_max``: the pull-over was kept until the robot got
    past the point it stopped at, which it never did.)"""
    spec = load_spec(SAFETY_STUDY)
    trial = spec.trial(8356)
    base = random_world(
        trial.world_kind, trial.world_seed, spec.worlds.static_count, spec.changes(trial.grid_index)
    )
    plan = bs.plan(base)
    scenario, kinds = add_movers(base, plan, trial.trial_seed, spec.movers.count, spec.movers.kinds)
    assert "stationary" in kinds
    run = bs.simulate(scenario, plan=plan)
    escapes = [e for e in run.events if e["kind"] == "escape"]
    pulled_over = [
        e["t"]
        for e in escapes
        if e["policy"] == "pull_over" and e["manoeuvre"] in ("on_route", "shift")
    ]
    assert pulled_over, escapes
    replanned_after = [e for e in _replans(run, "global_path") if e["t"] > pulled_over[-1]]
    assert replanned_after, run.events
    assert run.reached_goal, run.outcome
    assert shapely_collisions(scenario, run) == []


STUCK = sorted((Path(__file__).resolve().parents[1] / "data" / "stuck").glob("*.json"))


def test_from_where_robots_stood_stuck_the_planner_turns_round_and_finds_a_way() -> None:
    """Poses at which robots of the safety study stood behind a parked car, facing it, and
    found no new global path: the heading points away from every grid route round the
    car. The planner's later runs, seeded with a route that leaves along the heading
    (docs/method.md §6), find a path, which shapely and the continuous check confirm."""
    assert len(STUCK) == 3
    for path in STUCK:
        scenario = bs.Scenario.from_json(path.read_text())
        result = bs.plan(scenario)
        assert result.feasible, (path.name, result.reason)
        assert len(result.attempts) > 1, path.name  # the first run, unseeded by it, fails
        assert_drivable_and_safe(scenario, result)
