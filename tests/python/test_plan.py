"""The global planner from Python, its output checked by shapely (tests/python/oracle.py)."""

from __future__ import annotations

import os
import re
import signal
import threading
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import pytest
from conftest import (
    OTHER_ROBOT,
    ROBOT,
    SCENARIOS,
    footprint_polygon,
    make_scenario,
    other_robot_scenario,
)
from oracle import assert_drivable_and_safe
from shapely.geometry import LineString, box


@pytest.mark.parametrize("name", ["paper_like", "narrow_gap", "crossing", "head_on"])
def test_example_scenarios_plan_feasibly(name: str) -> None:
    scenario = bs.Scenario.load(SCENARIOS / f"{name}.json")
    result = bs.plan(scenario)
    assert result.status == "exact", result.reason
    assert result.feasible
    assert result.max_curvature <= result.curvature_limit
    assert result.min_clearance >= result.d_safe
    assert result.control_points.shape == (scenario.planner["control_points"], 2)
    assert result.generations == scenario.planner["generations"]
    assert result.mode == "extended" and len(result.attempts) == 1
    # the GA's scores, then the polish's
    assert result.evaluations > scenario.planner["population"] * (result.generations + 1)
    assert len(result.history) == result.generations + 1
    assert_drivable_and_safe(scenario, result)


def test_paper_mode_is_one_run_with_k_fixed() -> None:
    scenario = bs.Scenario.load(SCENARIOS / "crossing.json").replace(
        {"planner": {"mode": "paper", "init": "random", "generations": 40}}
    )
    result = bs.plan(scenario)
    assert result.mode == "paper"
    assert result.control_points.shape == (8, 2)
    assert result.evaluations == 250 * 41
    assert result.attempts == [
        {
            "control_points": 8,
            "seed": scenario.planner["seed"],
            "generations": 40,
            "evaluations": 250 * 41,
            "status": result.status,
        }
    ]
    d = result.to_dict()
    assert d["mode"] == "paper" and d["attempts"] == result.attempts


def test_a_slalom_the_paper_mode_misses_gets_more_control_points() -> None:
    """Three staggered walls: 8 control points cannot bend often enough, so the paper's
    planner returns an honest `approximate`; the extended one runs again with 12 control
    points and finds a path the oracle accepts, the same with 1 and 2 threads."""
    base = bs.random_scenario("slalom", 4)
    paper = bs.plan(base.replace({"planner": {"mode": "paper"}}))
    assert paper.status == "approximate" and not paper.feasible
    assert paper.reason is not None and "no feasible path" in paper.reason
    one = bs.plan(base.replace({"planner": {"threads": 1}}))
    two = bs.plan(base.replace({"planner": {"threads": 2}}))
    assert one.status == "exact" and one.mode == "extended"
    ks = [a["control_points"] for a in one.attempts]
    assert ks[0] == 8 and ks == sorted(ks) and len(ks) >= 2, ks
    assert [a["status"] for a in one.attempts][:-1] == ["approximate"] * (len(ks) - 1)
    assert one.control_points.shape == (ks[-1], 2)
    assert len(one.history) == one.generations + len(ks)
    assert_drivable_and_safe(base, one)
    assert np.array_equal(one.control_points, two.control_points)
    assert np.array_equal(one.history, two.history)
    assert one.evaluations == two.evaluations


def test_the_extended_planner_is_honest_when_nothing_fits() -> None:
    """A walled-in goal: every run fails, up to max_control_points, and the result says
    so."""
    walls = [
        [[8.4, 2.2], [9.9, 2.2], [9.9, 2.4], [8.4, 2.4]],
        [[8.4, 3.6], [9.9, 3.6], [9.9, 3.8], [8.4, 3.8]],
        [[8.4, 2.2], [8.6, 2.2], [8.6, 3.8], [8.4, 3.8]],
        [[9.7, 2.2], [9.9, 2.2], [9.9, 3.8], [9.7, 3.8]],
    ]
    s = make_scenario(
        walls,
        world=(0, 0, 10, 6),
        start=(0.8, 3.0, 0.0),
        goal=(9.2, 3.0, 0.0),
        planner={"generations": 20, "population": 40, "max_control_points": 12},
    )
    result = bs.plan(s)
    assert result.status == "approximate" and not result.feasible
    assert [a["control_points"] for a in result.attempts] == [8, 12]
    assert (
        result.reason is not None and "after 2 GA runs with 8 to 12 control points" in result.reason
    )


@pytest.mark.parametrize(
    ("planner", "message"),
    [
        (
            {"max_control_points": 6},
            "planner.max_control_points: must be >= planner.control_points = 8, got 6",
        ),
        ({"max_control_points": 300}, "planner.max_control_points: must be <= 256, got 300"),
        ({"mode": "fast"}, "planner.mode: unknown variant `fast`"),
    ],
)
def test_extended_planner_settings_are_validated(planner: dict[str, Any], message: str) -> None:
    base = bs.Scenario.load(SCENARIOS / "crossing.json").to_dict()
    base["planner"].update(planner)
    with pytest.raises(bs.ScenarioError, match=re.escape(message)):
        bs.Scenario.from_dict(base)


def test_narrow_gap_path_goes_around_the_gap() -> None:
    scenario = bs.Scenario.load(SCENARIOS / "narrow_gap.json")
    result = bs.plan(scenario)
    gap = box(4.5, 2.8, 5.5, 3.2)
    assert not LineString(result.poses[:, :2]).intersects(gap)


def test_paper_configuration_with_random_init_runs_all_generations() -> None:
    scenario = bs.Scenario.load(SCENARIOS / "paper_like.json").replace(
        {"planner": {"init": "random"}}
    )
    result = bs.plan(scenario)
    assert result.generations == 500
    if result.feasible:
        assert_drivable_and_safe(scenario, result)
    else:
        assert result.status == "approximate" and result.reason


def test_result_serialises_with_every_field() -> None:
    s = bs.Scenario.load(SCENARIOS / "crossing.json").replace({"planner": {"generations": 10}})
    result = bs.plan(s)
    d = result.to_dict()
    for key in [
        "status",
        "feasible",
        "length",
        "surface_length",
        "control_points",
        "poses",
        "curvature",
        "clearance",
        "max_curvature",
        "max_curvature_discrete",
        "min_clearance",
        "history",
        "generations",
        "evaluations",
        "elapsed_s",
        "seed",
        "violations",
    ]:
        assert key in d, key
    assert d["poses"] == result.poses.tolist()
    assert bs.plan(s).to_dict()["control_points"] == d["control_points"]


def test_same_seed_same_path_with_one_or_two_threads() -> None:
    s = bs.Scenario.load(SCENARIOS / "paper_like.json").replace({"planner": {"generations": 30}})
    one = bs.plan(s.replace({"planner": {"threads": 1}}))
    two = bs.plan(s.replace({"planner": {"threads": 2}}))
    assert np.array_equal(one.control_points, two.control_points)
    assert np.array_equal(one.history, two.history)


def test_islands_give_the_same_path_with_one_or_two_threads_and_a_feasible_one() -> None:
    s = bs.Scenario.load(SCENARIOS / "paper_like.json").replace(
        {"planner": {"generations": 60, "islands": 4, "migration_interval": 7}}
    )
    one = bs.plan(s.replace({"planner": {"threads": 1}}))
    two = bs.plan(s.replace({"planner": {"threads": 2}}))
    assert np.array_equal(one.control_points, two.control_points)
    assert np.array_equal(one.history, two.history)
    assert one.feasible
    # a search of its own: not the single population's path
    single = bs.plan(s.replace({"planner": {"threads": 2, "islands": 1}}))
    assert not np.array_equal(single.history, one.history)


@pytest.mark.parametrize(
    ("planner", "field"),
    [
        ({"islands": 0}, "planner.islands"),
        ({"islands": 200, "population": 250, "elitism": 2}, "planner.islands"),
        ({"islands": 5, "population": 20, "migrants": 4}, "planner.migrants"),
        ({"migration_interval": 0}, "planner.migration_interval"),
    ],
)
def test_island_settings_out_of_range_are_refused_by_name(
    planner: dict[str, int], field: str
) -> None:
    s = bs.Scenario.load(SCENARIOS / "paper_like.json")
    with pytest.raises(bs.ScenarioError, match=field.replace(".", r"\.")):
        s.replace({"planner": planner})


def test_walled_in_goal_is_not_feasible() -> None:
    walls = [
        [[8.4, 2.2], [9.9, 2.2], [9.9, 2.4], [8.4, 2.4]],
        [[8.4, 3.6], [9.9, 3.6], [9.9, 3.8], [8.4, 3.8]],
        [[8.4, 2.2], [8.6, 2.2], [8.6, 3.8], [8.4, 3.8]],
        [[9.7, 2.2], [9.9, 2.2], [9.9, 3.8], [9.7, 3.8]],
    ]
    s = make_scenario(
        walls,
        world=(0, 0, 10, 6),
        start=(0.8, 3.0, 0.0),
        goal=(9.2, 3.0, 0.0),
        planner={"generations": 40},
    )
    result = bs.plan(s)
    assert result.status == "approximate"
    assert not result.feasible
    curvature_excess, shortfall, samples = result.violations
    assert shortfall > 0 and samples > 0
    assert result.reason is not None and "no feasible path" in result.reason


def test_progress_callback_sees_every_generation_and_can_stop_the_plan() -> None:
    s = bs.Scenario.load(SCENARIOS / "crossing.json").replace({"planner": {"generations": 15}})
    seen: list[tuple[int, float, int]] = []
    bs.plan(s, progress=lambda g, f, n: seen.append((g, f, n)))
    assert [g for g, _, _ in seen] == list(range(16))

    class Stop(Exception):
        pass

    def stop_at_3(g: int, f: float, n: int) -> None:
        if g == 3:
            raise Stop

    with pytest.raises(Stop):
        bs.plan(s, progress=stop_at_3)


def test_ctrl_c_interrupts_a_long_plan() -> None:
    s = bs.Scenario.load(SCENARIOS / "paper_like.json").replace(
        {"planner": {"generations": 100000, "time_limit": 60.0}}
    )
    # a shell without job control starts background jobs with SIGINT ignored: install
    # Python's own handler, as an interactive session has it
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        # 100,000 generations would take many minutes: returning at all means it was heard
        with pytest.raises(KeyboardInterrupt):
            bs.plan(s)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)


def test_time_limit_returns_the_best_so_far() -> None:
    """A feasible best is exact, with a warning that the limit ended the search."""
    s = bs.Scenario.load(SCENARIOS / "paper_like.json").replace(
        {"planner": {"generations": 100000, "time_limit": 0.3}}
    )
    result = bs.plan(s)
    # the limit, not the generation count, ended the search (100,000 take minutes); how
    # soon after the limit it returns is a benchmark's question, not a test's
    assert 0 < result.generations < 100000
    assert result.status == ("exact" if result.feasible else "timeout")
    if result.feasible:
        assert any("time_limit" in w for w in result.warnings)
        assert_drivable_and_safe(s, result)


def test_time_limit_without_a_feasible_path_is_timeout() -> None:
    """A walled-in goal never gets a feasible path: the limit ends it as `timeout`, also in a
    large, cluttered world whose every generation costs more."""
    walls = [
        [[7.0, 7.0], [10.0, 7.0], [10.0, 7.2], [7.0, 7.2]],
        [[7.0, 7.2], [7.2, 7.2], [7.2, 10.0], [7.0, 10.0]],
    ]
    for scale, extra in [(1.0, 0), (8.0, 300)]:
        rng = np.random.default_rng(3)
        obstacles = [[[x * scale for x in p] for p in wall] for wall in walls]
        while len(obstacles) < len(walls) + extra:
            c = rng.uniform(5, 65, size=2)
            if np.linalg.norm(c - [0.7 * scale, 0.7 * scale]) < 3 or c.max() > 54:
                continue
            r = 0.3
            obstacles.append(
                [
                    [c[0] - r, c[1] - r],
                    [c[0] + r, c[1] - r],
                    [c[0] + r, c[1] + r],
                    [c[0] - r, c[1] + r],
                ]
            )
        s = make_scenario(obstacles).replace(
            {
                "world": {"xmin": 0, "ymin": 0, "xmax": 10 * scale, "ymax": 10 * scale},
                "start": {"x": 0.7 * scale, "y": 0.7 * scale, "theta": 0.0},
                "goal": {"x": 8.5 * scale, "y": 8.5 * scale, "theta": 0.0},
                "planner": {"generations": 100000, "time_limit": 0.5, "d_safe": 0.05},
            }
        )
        result = bs.plan(s)
        assert result.status == "timeout" and not result.feasible, (scale, result.status)
        assert result.reason is not None and "time limit" in result.reason
        assert result.generations < 100000, (scale, result.generations)


def test_evaluate_path_scores_an_external_path() -> None:
    s = bs.Scenario.load(SCENARIOS / "narrow_gap.json")
    straight = np.linspace([0.8, 3.0], [9.2, 3.0], 6)
    through = bs.evaluate_path(s, straight)
    assert not through.feasible
    curvature_excess, shortfall, samples = through.violations
    assert curvature_excess == 0 and samples > 0
    assert through.length == pytest.approx(8.4, rel=1e-12)
    planned = bs.plan(s)
    again = bs.evaluate_path(s, planned.control_points)
    assert again.feasible
    assert again.length == planned.length and again.min_clearance == planned.min_clearance
    with pytest.raises(bs.ArgumentError, match="control_points"):
        bs.evaluate_path(s, np.zeros((2, 2)))


def test_evaluate_path_refuses_a_path_that_misses_the_start_or_goal_pose() -> None:
    s = bs.Scenario.load(SCENARIOS / "narrow_gap.json")
    straight = np.linspace([0.8, 3.0], [9.2, 3.0], 6)  # start and goal poses, heading 0
    short = straight.copy()
    short[-1] = [8.9, 3.0]
    with pytest.raises(bs.ArgumentError, match=r"control_points\[-1\]: must be the goal"):
        bs.evaluate_path(s, short)
    askew = straight.copy()
    askew[1] = [2.0, 3.5]  # leaves the start at an angle to its heading
    with pytest.raises(bs.ArgumentError, match=r"control_points\[0\]: its end leg"):
        bs.evaluate_path(s, askew)


@pytest.mark.parametrize(
    ("seeds", "least_feasible"),
    [
        pytest.param(2, 11, id="quick"),
        pytest.param(10, 59, id="full", marks=pytest.mark.long),
    ],
)
def test_random_batch_feasible_rate(seeds: int, least_feasible: int) -> None:
    """Random worlds of every kind (slalom included), 10 of each at full size, with the
    default planner and its default settings: at least 98% are feasible (59 of 60; all but
    one of the quick run's 12), every feasible path passes the shapely oracle, and every
    other one says why."""
    kinds = bs.random_kinds()
    feasible = 0
    failures: list[Any] = []
    for seed in range(seeds):
        for kind in kinds:
            s = bs.random_scenario(kind, 100 + seed)
            result = bs.plan(s)
            assert result.mode == "extended"
            if result.feasible:
                assert result.status == "exact"
                assert_drivable_and_safe(s, result)
                feasible += 1
            else:
                assert result.status != "exact" and result.reason
                failures.append((kind, seed, result.status))
    assert feasible >= least_feasible, failures


def test_a_robot_of_another_shape_is_planned_for_its_own_size() -> None:
    """A 0.9 x 0.4 robot with a rear overhang of 0.2: the planned path passes the oracle
    for that robot, and the clearance the core reports at every sample is that
    rectangle's (shapely), not the usual robot's."""
    from shapely.geometry import Polygon, box

    s = other_robot_scenario()
    assert bs.World(s).virtual_obstacles == []
    result = bs.plan(s)
    assert result.feasible, result.summary()
    assert_drivable_and_safe(s, result)
    obstacles = [Polygon(o["polygon"]) for o in s.static_obstacles]
    border = box(0, 0, 10, 10).exterior

    def clearance(pose: np.ndarray, robot: dict[str, float]) -> float:
        fp = footprint_polygon(pose, robot)
        return min([border.distance(fp)] + [fp.distance(o) for o in obstacles])

    own = np.array([clearance(p, OTHER_ROBOT) for p in result.poses])
    usual = np.array([clearance(p, ROBOT) for p in result.poses])
    np.testing.assert_allclose(result.clearance, own, atol=1e-9)
    assert np.abs(result.clearance - usual).max() > 0.1  # the sizes do matter here


def test_the_paper_experiment_uses_and_names_the_paper_mode() -> None:
    scenario, plan = bs.paper_experiment()
    assert plan.mode == "paper" and len(plan.attempts) == 1
    assert plan.control_points.shape == (8, 2)
    assert scenario.planner["mode"] == "paper"
    description = scenario.to_dict()["description"]
    assert 'planner.mode = "paper"' in description and "8 control points fixed" in description
    assert "the paper's planner" in plan.summary()
