"""The dynamic phase: decisions and outcomes, every trajectory checked for collisions by
shapely against obstacle positions recomputed here from the scenario file."""

from __future__ import annotations

import math
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import pytest
from bumpsurf_rs.study.contacts import footprint_polygon, mover_polygon, shapely_collisions
from conftest import SCENARIOS, other_robot_scenario
from continuous_oracle import assert_feasible_everywhere
from shapely.geometry import LineString


def kinds(result: bs.SimResult) -> list[str]:
    return [e["kind"] for e in result.events]


def test_crossing_accelerates_and_arrives() -> None:
    s = bs.Scenario.load(SCENARIOS / "crossing.json")
    r = bs.simulate(s)
    assert "detected" in kinds(r) and "accelerate" in kinds(r)
    assert r.reached_goal and not r.collided and r.outcome == "reached_goal"
    assert shapely_collisions(s, r) == []
    assert r.trajectory["v"].max() > s.robot["speed"] + 0.1  # it did speed up
    assert r.trajectory["v"][-1] == pytest.approx(s.robot["speed"])  # and came back


def test_head_on_detours_and_arrives() -> None:
    s = bs.Scenario.load(SCENARIOS / "head_on.json")
    r = bs.simulate(s)
    assert "replan" in kinds(r)
    assert len(r.local_paths) == 1
    detour = r.local_paths[0]
    assert (
        detour["feasible"] and len(detour["control_points"]) == s.decision["detour_control_points"]
    )
    # feasible on the whole curve, among the static world's obstacles at least
    assert_feasible_everywhere(s, np.array(detour["control_points"]))
    assert r.reached_goal and not r.collided
    assert r.max_path_deviation > 0.3  # it left the path
    assert shapely_collisions(s, r) == []


def crossing_scenario(obstacles: list[dict[str, float]], sensor_range: float = 6.0) -> bs.Scenario:
    base = bs.Scenario.load(SCENARIOS / "crossing.json").to_dict()
    base["moving_obstacles"] = obstacles
    base["robot"]["sensor_range"] = sensor_range
    base["planner"]["generations"] = 30
    return bs.Scenario.from_dict(base)


def test_obstacle_first_makes_the_robot_decelerate() -> None:
    # The robot's centre reaches x = 6 at t = 4.825; this obstacle's centre reaches y = 5
    # at about 3.3 s: the obstacle is first, in the warning band.
    s = crossing_scenario(
        [{"x": 6.0, "y": 5.0 - 0.175 - 1.4 * 3.3, "theta": math.pi / 2, "speed": 1.4}]
    )
    r = bs.simulate(s)
    assert "decelerate" in kinds(r)
    assert r.reached_goal and not r.collided
    assert shapely_collisions(s, r) == []
    assert r.trajectory["v"].min() < s.robot["speed"] - 0.1


def test_simultaneous_arrival_makes_the_robot_brake() -> None:
    # both centres reach (6, 5) at t = 4.825: TTC ~ 0, seen late (sensor range 2.5)
    s = crossing_scenario(
        [{"x": 6.0, "y": 5.0 - 0.175 - 1.4 * 4.825, "theta": math.pi / 2, "speed": 1.4}],
        sensor_range=2.5,
    )
    r = bs.simulate(s)
    assert "emergency_brake" in kinds(r)
    assert r.reached_goal and not r.collided
    assert shapely_collisions(s, r) == []
    assert r.trajectory["v"].min() == 0.0


def test_two_obstacles_at_once_the_most_restrictive_wins() -> None:
    robot_first = {"x": 6.0, "y": 5.0 - 0.175 - 1.4 * 7.5, "theta": math.pi / 2, "speed": 1.4}
    obstacle_first = {"x": 7.5, "y": 5.0 + 0.175 + 1.4 * 4.0, "theta": -math.pi / 2, "speed": 1.4}
    s = crossing_scenario([robot_first, obstacle_first], sensor_range=8.0)
    r = bs.simulate(s)
    seen = {e["obstacle"] for e in r.events if e["kind"] == "assessed"}
    assert seen == {0, 1}
    a0, a1 = r.assessments
    both = np.intersect1d(a0["t"][a0["probability"] > 0], a1["t"][a1["probability"] > 0])
    assert both.size > 0  # both were risky at the same time
    assert "decelerate" in kinds(r)
    assert r.reached_goal and not r.collided
    assert shapely_collisions(s, r) == []


def test_result_has_the_documented_columns_and_json() -> None:
    s = bs.Scenario.load(SCENARIOS / "crossing.json")
    r = bs.simulate(s)
    assert set(r.trajectory) == {"t", "x", "y", "theta", "v", "steer"}
    assert set(r.obstacles[0]) == {"t", "x", "y", "theta"}
    d = r.to_dict()
    assert set(d["trajectory"]) == {"t", "x", "y", "theta", "v", "steer"}
    for key in [
        "reached_goal",
        "collided",
        "time_to_goal",
        "min_separation",
        "max_path_deviation",
        "events",
        "obstacles",
        "global_path",
        "local_paths",
    ]:
        assert key in d, key
    for e in d["events"]:
        assert {"t", "obstacle", "kind", "ttc", "probability", "detail"} <= set(e)
    again = bs.simulate(s, plan=r.global_plan)
    assert again.to_dict()["trajectory"] == d["trajectory"]


@pytest.mark.parametrize(
    ("worlds", "least_runs"),
    [pytest.param(4, 50, id="quick"), pytest.param(16, 200, id="full", marks=pytest.mark.long)],
)
def test_monte_carlo_batch_has_no_collision(worlds: int, least_runs: int) -> None:
    """At least 200 random encounters at full size, 50 in the quick run's 4 worlds
    (crossing at random angles and arrival offsets, head-on, overtaking) on planned paths
    in random sparse worlds: no collision, by the shapely check. Head-on placements need a
    straight stretch of path with room for a detour; on paths that have none the generator
    refuses (ArgumentError), which keeps the batch to avoidable scenarios (docs/method.md
    §4.2)."""
    runs = refused = 0
    outcomes: dict[str, int] = {}
    for world_seed in range(worlds):
        # the default (extended) planner's paths, with the study's smaller GA
        base = bs.random_scenario("sparse", world_seed, static_count=2).replace(
            {
                "planner": {"population": 80, "generations": 60},
                "robot": {"sensor_range": 7.0},
            }
        )
        plan = bs.plan(base)
        assert plan.feasible, plan.reason
        assert_feasible_everywhere(base, plan.control_points)
        for k in range(21):
            kind = ("crossing", "head_on", "overtaking")[k % 3]
            try:
                s = bs.place_mover(base, plan, kind, seed=1000 * world_seed + k)
            except bs.ArgumentError:
                refused += 1
                continue
            r = bs.simulate(s, plan=plan)
            hits = shapely_collisions(s, r)
            assert hits == [] and not r.collided, (world_seed, k, kind, hits[:3], r.events)
            outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
            runs += 1
    assert runs >= least_runs, (runs, refused)
    assert outcomes.get("reached_goal", 0) >= 0.95 * runs, outcomes


def where_line_meets(path: LineString, m: dict[str, Any]) -> tuple[float, float, float]:
    """Where a mover's line first meets the path (shapely): the path's arc length there,
    the path's heading there, and the mover's distance to it."""
    far = (m["x"] + 60 * math.cos(m["theta"]), m["y"] + 60 * math.sin(m["theta"]))
    meet = path.intersection(LineString([(m["x"], m["y"]), far]))
    first = min(getattr(meet, "geoms", [meet]), key=lambda p: path.project(p))
    arc = path.project(first)
    ahead = path.interpolate(arc + 0.05)
    heading = math.atan2(ahead.y - first.y, ahead.x - first.x)
    return arc, heading, math.hypot(first.x - m["x"], first.y - m["y"])


def test_paper_experiment_accelerates_for_the_crossing_then_detours_head_on() -> None:
    s, global_plan = bs.paper_experiment()
    crossing, head_on = (dict(m) for m in s.moving_obstacles)
    assert crossing["speed"] == head_on["speed"] == 1.4 and s.robot["speed"] == 1.0
    # shapely: the first mover's line meets the planned path at right angles, and the
    # robot, at cruise speed, gets there more than a second before the mover does
    s_robot, heading, reach = where_line_meets(LineString(global_plan.poses[:, :2]), crossing)
    assert abs(math.cos(heading - crossing["theta"])) < 0.1
    assert reach / 1.4 - s_robot / 1.0 > 1.0

    r = bs.simulate(s, global_plan)
    assessed = [e for e in r.events if e["kind"] == "assessed"]
    first_on = {i: next(e for e in assessed if e["obstacle"] == i) for i in (0, 1)}
    assert (first_on[0]["encounter"], first_on[0]["action"]) == ("crossing", "accelerate")
    assert (first_on[1]["encounter"], first_on[1]["action"]) == ("head_on", "replan")
    assert r.trajectory["v"].max() > 1.1  # it sped up
    assert [lp["obstacle"] for lp in r.local_paths] == [1]
    assert len(r.local_paths[0]["control_points"]) == 5
    assert r.reached_goal and not r.collided
    assert shapely_collisions(s, r) == []


def test_resuming_waits_until_cruise_speed_is_safe() -> None:
    # paper_like.json's crossing mover keeps level with the robot for a while: the robot
    # slows down once and holds that speed, rather than braking and resuming every step
    s = bs.Scenario.load(SCENARIOS / "paper_like.json")
    r = bs.simulate(s)
    robot_resumes = [e for e in r.events if e["kind"] == "resume" and e["obstacle"] is None]
    assert 1 <= len(robot_resumes) <= 3
    assert "hold" in kinds(r)
    assert r.reached_goal and shapely_collisions(s, r) == []


def test_a_crossing_can_be_placed_at_a_chosen_place_angle_and_offset() -> None:
    s = bs.Scenario.load(SCENARIOS / "narrow_gap.json").replace(
        {"moving_obstacles": [], "planner": {"population": 80, "generations": 60}}
    )
    plan = bs.plan(s)
    assert plan.feasible
    assert_feasible_everywhere(s, plan.control_points)
    placed = bs.place_mover(s, plan, "crossing", seed=5, at=0.5, angle=math.pi / 3, offset=2.0)
    m = dict(placed.moving_obstacles[-1])
    path = LineString(plan.poses[:, :2])
    arc, heading, reach = where_line_meets(path, m)
    assert arc == pytest.approx(0.5 * path.length, abs=0.15)  # where asked (samples apart)
    assert math.remainder(m["theta"] - heading, math.tau) == pytest.approx(math.pi / 3, abs=0.05)
    assert reach / m["speed"] - arc / s.robot["speed"] == pytest.approx(2.0, abs=0.15)
    with pytest.raises(bs.ArgumentError, match="at: must be in"):
        bs.place_mover(s, plan, "crossing", seed=5, at=1.5)


def test_random_scenario_with_movers_is_seeded_and_every_mover_meets_the_path() -> None:
    a = bs.random_scenario("sparse", 3, static_count=3, moving=3)
    assert a == bs.random_scenario("sparse", 3, static_count=3, moving=3)
    assert a != bs.random_scenario("sparse", 4, static_count=3, moving=3)
    assert len(a.moving_obstacles) == 3 and len(a.static_obstacles) == 3
    static = a.replace({"moving_obstacles": []})
    path = LineString(bs.plan(static).poses[:, :2])
    for m in a.moving_obstacles:
        # each mover's line passes within a robot length of the planned path (shapely)
        far = (m["x"] + 60 * math.cos(m["theta"]), m["y"] + 60 * math.sin(m["theta"]))
        assert LineString([(m["x"], m["y"]), far]).distance(path) < s_len(a)
        assert m["speed"] >= 1.4
    r = bs.simulate(a)
    assert not r.collided and shapely_collisions(a, r) == []
    with pytest.raises(bs.ArgumentError, match="kind: must be one of"):
        bs.random_scenario("maze", 1, moving=1)


def s_len(s: bs.Scenario) -> float:
    return float(s.robot["length"])


def test_another_robot_and_a_mover_of_its_own_size_are_checked_at_their_sizes() -> None:
    """A 0.9 x 0.4 robot and a 0.6 x 0.3 crossing mover: the run has no contact by shapely
    with both rectangles built from the scenario, and the separation the core reports is
    the one shapely measures between them."""
    s = other_robot_scenario()
    plan = bs.plan(s)
    placed = bs.place_mover(s, plan, "crossing", seed=3).to_dict()
    placed["moving_obstacles"][0].update({"length": 0.6, "width": 0.3, "rear_overhang": 0.1})
    s = bs.Scenario.from_dict(placed)
    r = bs.simulate(s, plan)
    assert r.reached_goal and not r.collided
    assert shapely_collisions(s, r) == []
    tr, mover, robot = r.trajectory, dict(s.moving_obstacles[0]), dict(s.robot)
    gaps = []
    for t, x, y, th in zip(tr["t"], tr["x"], tr["y"], tr["theta"], strict=True):
        poly = mover_polygon(mover, robot, float(t))
        if poly is not None:
            gaps.append(footprint_polygon(np.array([x, y, th]), robot).distance(poly))
    assert r.min_separation == pytest.approx(min(gaps), abs=1e-9)


def _head_on_beside(offset: float) -> tuple[bs.Scenario, bs.SimResult]:
    """The head-on scenario with the mover's lane ``offset`` beside the straight path."""
    d = bs.Scenario.load(SCENARIOS / "head_on.json").to_dict()
    d["moving_obstacles"][0]["y"] += offset
    scenario = bs.Scenario.from_dict(d)
    return scenario, bs.simulate(scenario)


def _closest_approach(scenario: bs.Scenario, run: bs.SimResult) -> float:
    """The smallest distance between the robot's and the mover's rectangles (shapely)."""
    d = scenario.to_dict()
    tr = run.trajectory
    gaps = []
    for t, x, y, th in zip(tr["t"], tr["x"], tr["y"], tr["theta"], strict=True):
        mover = mover_polygon(d["moving_obstacles"][0], d["robot"], float(t))
        if mover is not None:
            gaps.append(footprint_polygon((x, y, th), d["robot"]).distance(mover))
    return min(gaps)


def test_a_head_on_mover_on_a_lane_beside_the_route_is_passed_on_the_route() -> None:
    # 0.4 beside: the paper's rule calls it head-on and asks for a detour, but the route
    # at cruise speed keeps the safety margin (0.1) from it: no detour is planned
    scenario, run = _head_on_beside(0.4)
    assert any(e.get("why") == "route_suffices" and e.get("speed") == 1.0 for e in run.events), (
        run.events
    )
    assert "replan" not in kinds(run) and run.local_paths == []
    assert run.reached_goal and shapely_collisions(scenario, run) == []
    assert _closest_approach(scenario, run) >= scenario.decision["safety_margin"]
    # 0.3 beside, the route would pass within the margin: the robot detours
    scenario, run = _head_on_beside(0.3)
    assert "replan" in kinds(run) and len(run.local_paths) == 1
    assert run.reached_goal and shapely_collisions(scenario, run) == []
    assert _closest_approach(scenario, run) >= scenario.decision["safety_margin"]


def test_the_motion_oracle_finds_a_jump_and_a_turn_on_the_spot() -> None:
    """The oracle every run is checked by (``motion_oracle.py``, from the poses alone):
    a pose 0.43 away after 0.05 s at ``max_speed`` 2 is a jump, a heading turned by 0.2
    over 0.01 a turn sharper than the steering allows, a straight drive at 1 neither."""
    from motion_oracle import assert_drivable_motion

    robot = dict(bs.Scenario.load(SCENARIOS / "crossing.json").robot)
    t = np.arange(5) * 0.05
    straight = {"t": t, "x": t * 1.0, "y": np.zeros(5), "theta": np.zeros(5)}
    assert_drivable_motion(robot, straight)
    jump = dict(straight, y=np.array([0.0, 0.0, 0.43, 0.43, 0.43]))
    with pytest.raises(AssertionError, match="faster than max_speed"):
        assert_drivable_motion(robot, jump)
    turn = dict(straight, x=t * 0.2, theta=np.array([0.0, 0.0, 0.2, 0.2, 0.2]))
    with pytest.raises(AssertionError, match="sharper than the steering limit"):
        assert_drivable_motion(robot, turn)
