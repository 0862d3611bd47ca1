"""The scenario format from Python: loading, defaults, round trips and typed errors."""

from __future__ import annotations

import json
import math
from typing import Any

import bumpsurf_rs as bs
import pytest
from conftest import SCENARIOS, scenario_dict


@pytest.mark.parametrize("name", ["paper_like", "crossing", "head_on", "narrow_gap"])
def test_example_files_load_and_round_trip(name: str) -> None:
    s = bs.Scenario.load(SCENARIOS / f"{name}.json")
    assert s.name == name
    assert bs.Scenario.from_json(s.to_json()) == s
    assert bs.Scenario.from_dict(s.to_dict()) == s


def test_defaults_are_filled_in() -> None:
    s = bs.Scenario.from_dict(scenario_dict([]))
    assert s.planner["population"] == 250
    assert s.planner["generations"] == 500
    assert s.planner["crossover_rate"] == 0.75
    assert s.planner["mutation_rate"] == 0.004
    assert s.planner["control_points"] == 8
    assert s.robot["speed"] == 1.0
    assert s.decision["ttc_warning"] == 10.0 and s.decision["ttc_critical"] == 1.0
    assert s.sim["dt"] == 0.05
    assert s.moving_obstacles == []


def bad(path: str, value: Any) -> dict[str, Any]:
    d = scenario_dict([[[4, 4], [5, 4], [5, 5], [4, 5]]])
    keys = path.split(".")
    target = d
    for k in keys[:-1]:
        target = target.setdefault(k, {})
    target[keys[-1]] = value
    return d


@pytest.mark.parametrize(
    ("path", "value", "expected"),
    [
        ("robot.width", -1, "robot.width: must be > 0, got -1"),
        ("robot.max_steer", 2.0, "robot.max_steer"),
        ("planner.threads", 0, "planner.threads: must be >= 1, got 0"),
        ("planner.population", 1, "planner.population"),
        ("planner.crossover_rate", 1.5, "planner.crossover_rate"),
        ("planner.control_points", 2, "planner.control_points"),
        ("planner.grid", 100000, "planner.grid"),
        ("robot.speed", -0.5, "robot.speed"),
        ("world.xmax", -1, "world.xmax"),
        ("start.x", 42.0, "start.x"),
        ("robot.colour", "red", "robot.colour"),
        ("robot.width", "wide", "robot.width"),
        ("planner.d_safe", -0.1, "planner.d_safe"),
    ],
)
def test_bad_fields_name_the_path_and_value(path: str, value: Any, expected: str) -> None:
    with pytest.raises(bs.ScenarioError) as info:
        bs.Scenario.from_dict(bad(path, value))
    assert str(info.value).startswith(expected), str(info.value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, bs.BumpsurfError)


def test_nan_is_rejected_with_its_path() -> None:
    with pytest.raises(bs.ScenarioError, match=r"^robot\.length: must be a finite number, got NaN"):
        bs.Scenario.from_dict(bad("robot.length", math.nan))


def test_missing_key_is_named() -> None:
    d = scenario_dict([])
    del d["goal"]
    with pytest.raises(bs.ScenarioError, match="goal"):
        bs.Scenario.from_dict(d)


def test_self_intersecting_polygon_is_rejected() -> None:
    bowtie = [[4, 4], [5, 5], [5, 4], [4, 5]]
    with pytest.raises(bs.ScenarioError, match=r"static_obstacles\[0\]\.polygon"):
        bs.Scenario.from_dict(scenario_dict([bowtie]))


def test_start_touching_an_obstacle_is_rejected() -> None:
    with pytest.raises(bs.ScenarioError, match=r"^start"):
        bs.Scenario.from_dict(scenario_dict([[[0.4, 0.2], [1.5, 0.2], [1.5, 1.5], [0.4, 1.5]]]))


def test_goal_closer_than_d_safe_is_rejected() -> None:
    # the goal's rectangle ends at x = 9.425; a block from 9.45 is 0.025 < d_safe = 0.05 away
    d = scenario_dict([[[9.45, 9.0], [9.9, 9.0], [9.9, 9.9], [9.45, 9.9]]], goal=(9.0, 9.5, 0.0))
    with pytest.raises(bs.ScenarioError, match=r"^goal"):
        bs.Scenario.from_dict(d)


def test_missing_file_is_a_file_error(tmp_path: Any) -> None:
    with pytest.raises(bs.FileError):
        bs.Scenario.load(tmp_path / "nope.json")


def test_replace_merges_and_validates() -> None:
    s = bs.Scenario.load(SCENARIOS / "paper_like.json")
    t = s.replace({"planner": {"seed": 7}})
    assert t.planner["seed"] == 7 and t.planner["population"] == s.planner["population"]
    with pytest.raises(bs.ScenarioError, match="planner.seed"):
        s.replace({"planner": {"seed": -1}})


def test_schema_describes_every_top_level_key() -> None:
    schema = bs.scenario_schema()
    keys = set(schema["properties"])
    assert {
        "world",
        "robot",
        "start",
        "goal",
        "static_obstacles",
        "moving_obstacles",
        "planner",
    } <= keys
    assert set(schema["required"]) == {"world", "robot", "start", "goal"}
    json.dumps(schema)
