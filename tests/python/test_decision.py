"""The decision algorithm from Python: hand-computed cases, the batch form, and a
brute-force sweep with shapely as the oracle of "no risk"."""

from __future__ import annotations

import math

import bumpsurf_rs as bs
import numpy as np
import pytest
from bumpsurf_rs.study.escapes import mover_polygons
from conftest import SCENARIOS


@pytest.fixture
def scenario() -> bs.Scenario:
    return bs.Scenario.load(SCENARIOS / "crossing.json")


def test_perpendicular_crossing_robot_first(scenario: bs.Scenario) -> None:
    # robot at the origin heading +x at 1; obstacle at (6, -10) heading +y at 1.4: the
    # robot's centre reaches x = 6 after (6 - 0.175) / 1 = 5.825 s, the obstacle's
    # centre reaches y = 0 after (10 - 0.175) / 1.4 = 7.0179 s: TTC 1.1929, P = 0.9786
    a = bs.assess(scenario, (0.0, 0.0, 0.0, 1.0), (6.0, -10.0, math.pi / 2, 1.4))
    assert a.encounter == "crossing" and a.action == "accelerate"
    assert a.ct_robot == pytest.approx(5.825) and a.ct_obstacle == pytest.approx(9.825 / 1.4)
    assert a.ttc == pytest.approx(9.825 / 1.4 - 5.825)
    assert a.probability == pytest.approx((10 - a.ttc) / 9)
    area = a.collision_area
    assert area is not None and area.shape == (4, 2)
    np.testing.assert_allclose(np.sort(area[:, 0]), [5.775, 5.775, 6.225, 6.225], atol=1e-12)


def test_obstacle_first_decelerates_and_head_on_replans(scenario: bs.Scenario) -> None:
    a = bs.assess(scenario, (0.0, 0.0, 0.0, 1.0), (6.0, -5.0, math.pi / 2, 1.4))
    assert a.action == "decelerate" and a.ct_obstacle < a.ct_robot
    h = bs.assess(scenario, (0.0, 0.0, 0.0, 1.0), (10.0, 0.0, math.pi, 1.4))
    assert h.encounter == "head_on" and h.action == "replan"
    s = bs.assess(scenario, (0.0, 0.0, 0.0, 1.0), (-3.0, 5.0, math.pi, 1.4))
    assert s.encounter == "separating" and s.action == "none" and s.probability == 0.0


def test_assess_many_matches_assess(scenario: bs.Scenario, rng: np.random.Generator) -> None:
    robot = (0.0, 0.0, 0.3, 1.0)
    obstacles = np.c_[
        rng.uniform(-8, 8, (100, 2)), rng.uniform(-np.pi, np.pi, 100), rng.uniform(0, 2, 100)
    ]
    many = bs.assess_many(scenario, robot, obstacles)
    for i, o in enumerate(obstacles):
        one = bs.assess(scenario, robot, tuple(o))
        assert many["action"][i] == one.action
        assert many["ttc"][i] == one.ttc or (np.isinf(many["ttc"][i]) and np.isinf(one.ttc))
        assert many["probability"][i] == one.probability


def test_every_overlap_the_sweep_finds_is_a_risk(
    scenario: bs.Scenario, rng: np.random.Generator
) -> None:
    """Move both rectangles (grown by the safety margin) in 0.05 s steps over the warning
    horizon with shapely, for 600 random pairs of robot and obstacle; wherever they
    overlap, the assessment must not say no risk."""
    shapely = pytest.importorskip("shapely")
    robot_dict = dict(scenario.robot)
    margin = scenario.decision["safety_margin"]
    steps = np.arange(0.0, scenario.decision["ttc_warning"], 0.05)
    overlaps = 0
    for _ in range(600):
        r = (0.0, 0.0, float(rng.uniform(-np.pi, np.pi)), float(rng.uniform(0.2, 2.0)))
        o = (
            *rng.uniform(-8, 8, 2),
            float(rng.uniform(-np.pi, np.pi)),
            float(rng.uniform(0.2, 2.0)),
        )
        robot_m = {"x": r[0], "y": r[1], "theta": r[2], "speed": r[3]}
        obstacle_m = {"x": o[0], "y": o[1], "theta": o[2], "speed": o[3]}
        # every step's pair of rectangles at once (shapely's array functions)
        grown = [
            shapely.buffer(mover_polygons(m, robot_dict, steps), margin, join_style="mitre")
            for m in (robot_m, obstacle_m)
        ]
        if shapely.intersects(*grown).any():
            overlaps += 1
            a = bs.assess(scenario, r, (float(o[0]), float(o[1]), o[2], o[3]))
            assert a.probability > 0 and a.action != "none", (r, o, a)
    assert overlaps > 20


def test_path_aware_mode_detours_head_on() -> None:
    s = bs.Scenario.load(SCENARIOS / "head_on.json").replace({"decision": {"mode": "path_aware"}})
    r = bs.simulate(s)
    assert "replan" in [e["kind"] for e in r.events]
    assert r.reached_goal and not r.collided
